"""The shoulders: the measured arm swing of the coefficient file (default) or the paper's proposal.

Two rules (``shoulder=`` of `plan_trajectory`, `SHOULDER_RULES`):

- ``"data"`` (default): the arm model the coefficient file fits to measured arms (Schreiber 2019
  walking, Hamner 2013 running; `gaitdata.parameters.ARM_PARAMETERS`)::

      arm_left(t)  = a(v) offset(v) + gain(v) x hip_right(phase - lag(v) / 100)
      arm_right(t) = a(v) offset(v) + gain(v) x hip_left(phase - lag(v) / 100)

  with the planner's own hip (thigh to the vertical), so the arm follows the hip's standing
  rule and walk -> run blend: offset, gain and lag are taken on the plan's speed grid as the
  control points are (held and bridged below a gait's floor, mixed by the run weight) and
  interpolated per sample; ``a(v)`` is the standing amplitude (0 at rest, 1 from the lowest
  walking speed up: the offset fades out as the hip's swing does, so that the standing arm
  hangs at 0 deg). ``shoulder_factor`` scales the swing about the arm's cycle mean at the
  speed (``centre + factor (arm - centre)``), not about 0.
- ``"paper"``: Yi et al. 2013, Section 4 ("the same hip joint trajectory data ... on the
  opposite shoulder"): ``shoulder_left = factor x hip_right``, ``shoulder_right = factor x hip_left``.

A model set without arm parameters (the published ``yi2013`` set) falls back to the paper's
rule, and the plan's notes say so (`fallback_note`).
"""

from __future__ import annotations

import numpy as np

from .._checks import check_choice
from ..parameters import ARM_PARAMETERS
from .grid import lerp
from .layout import Interpolant

__all__ = ["SHOULDER_RULES", "SHOULDER_RULE_TEXT", "check_shoulder", "arm_values", "blend_arm", "fallback_note",
           "ArmSwing"]

SHOULDER_RULES = ("data", "paper")
#: Where a plan keeps its arm centre tables once made (`ArmSwing._centre_tables`).
_CENTRES_ATTRIBUTE = "_arm_centre_tables"
#: What each rule makes of the shoulders (the plan records it as ``shoulder_rule``).
SHOULDER_RULE_TEXT = {
    "data": ("measured arm swing of the coefficient file: shoulder_left = a(v) shoulder_offset_deg + "
             "shoulder_gain_ratio x hip_right(phase - shoulder_lag_pct / 100) (right: from hip_left), a = the "
             "standing amplitude; shoulder_factor scales the swing about the arm's cycle mean"),
    "paper": ("the paper's proposal (Yi et al. 2013, Section 4): shoulder_left = shoulder_factor x hip_right, "
              "shoulder_right = shoulder_factor x hip_left"),
}


def check_shoulder(value) -> str:
    """A shoulder rule of `SHOULDER_RULES` (``"data"`` or ``"paper"``), else `InputValueError`."""
    return check_choice("shoulder rule", value, SHOULDER_RULES)


def arm_values(params) -> dict | None:
    """`ARM_PARAMETERS` of a `GaitParameters` (or mapping) as float arrays; None if any is missing."""
    if not all(name in params for name in ARM_PARAMETERS):
        return None
    return {name: np.asarray(params[name], dtype=float) for name in ARM_PARAMETERS}


def blend_arm(arms: dict, run_weight: np.ndarray) -> tuple[dict, dict]:
    """The plan's arm tables from each gait's (gait -> name -> (G,), or None without arm parameters).

    Returns the blended tables (name -> (G,), ``(1 - w) walk + w run``) and, for two gaits, each
    gait's own (gait -> name -> (G,)); ``({}, {})`` when a gait has no arm parameters.
    """
    if any(arm is None for arm in arms.values()):
        return {}, {}
    if len(arms) == 1:
        return dict(next(iter(arms.values()))), {}
    walk, run = arms["walk"], arms["run"]
    blended = {name: (1.0 - run_weight) * walk[name] + run_weight * run[name] for name in ARM_PARAMETERS}
    return blended, {g: dict(values) for g, values in arms.items()}


def fallback_note(info: dict) -> str:
    """The note of a plan asked for the measured arm on a model set that has none."""
    return (f"shoulder: the {info['model_set']} {info['population']} model has no measured arm swing "
            f"({', '.join(ARM_PARAMETERS)}); the shoulders follow the paper's proposal instead, shoulder = "
            "shoulder_factor x opposite hip (Yi et al. 2013)")


class ArmSwing:
    """The data rule's per-sample arm values of a plan, and the shoulders made from the lagged hips.

    Parameters
    ----------
    plan : SpeedPlan
        With arm tables (``plan.arm`` not empty).
    factor : float
        Shoulder factor (checked by the caller).
    hip_cycle_mean : callable
        ``hip_cycle_mean(located)``: the hip's cycle mean (deg) at one speed (a constant-speed
        `SpeedIndex`), as the planner evaluates the hip there.
    node_cycle_means : callable
        ``node_cycle_means(gait)``: the hip's cycle mean before the standing amplitude (deg) at
        every grid node, (G,), of that gait (None: the plan's blended hip).
    """

    def __init__(self, plan, factor: float, hip_cycle_mean, node_cycle_means):
        self.plan, self.factor = plan, factor
        self._hip_cycle_mean, self._node_cycle_means = hip_cycle_mean, node_cycle_means
        grid, breaks = plan.grid_mps, plan.break_nodes
        self._values = plan.gait_arm or {None: plan.arm}
        self._tables = {g: {name: _table(values[name], grid, breaks) for name in ARM_PARAMETERS}
                        for g, values in self._values.items()}
        self._defect = None

    # -- one speed -----------------------------------------------------------------------------
    def constant(self, located) -> dict:
        """Amplitude-scaled offset (deg), gain and lag (cycles) at a constant-speed chunk's speed (floats).

        With a shoulder factor other than 1 also ``centre``, the arm's exact cycle mean there (deg).
        """
        index, weight = located.index, located.weight
        values = {name: float(lerp(self.plan.arm[name], index, weight)) for name in ARM_PARAMETERS}
        amplitude = float(lerp(self.plan.amplitude, index, weight))
        out = {"offset": amplitude * values["shoulder_offset_deg"], "gain": values["shoulder_gain_ratio"],
               "lag": 0.01 * values["shoulder_lag_pct"]}
        if self.factor != 1.0:
            out["centre"] = out["offset"] + out["gain"] * self._hip_cycle_mean(located)
        return out

    # -- a changing speed ----------------------------------------------------------------------
    def varying(self, index, weight, run_weight, amplitude, work) -> dict:
        """The same per sample (arrays) at grid intervals ``index`` and fractions ``weight``.

        ``run_weight`` mixes the two gaits' values as the hip's are mixed (a float or (n,));
        ``amplitude`` is the samples' standing amplitude ((n,), or None where it is 1 throughout).
        The ``centre`` is each gait's arm cycle mean on the grid, mixed by the samples' run weight
        (so that it follows a walk -> run crossing as the arm does; inside the band, at a
        constant speed, about the blended arm's mean).
        """
        n = index.size
        scratch = work.floats("arm_scratch", n)
        names = ARM_PARAMETERS + (("centre",) if self.factor != 1.0 else ())
        if "centre" in names:
            self._centre_tables()
        values = {name: self._mixed(name, index, weight, run_weight, work.floats(f"arm_{name}", n), scratch, work)
                  for name in names}
        if "centre" in values and self._defect is not None:
            values["centre"] += _at(self._defect, index, weight, work.floats("arm_defect", n), scratch)
        if amplitude is not None:
            values["shoulder_offset_deg"] *= amplitude
            if "centre" in values:
                values["centre"] *= amplitude
        values["shoulder_lag_pct"] *= 0.01
        out = {"offset": values["shoulder_offset_deg"], "gain": values["shoulder_gain_ratio"],
               "lag": values["shoulder_lag_pct"]}
        if "centre" in values:
            out["centre"] = values["centre"]
        return out

    def _mixed(self, name, index, weight, run_weight, out, scratch, work) -> np.ndarray:
        """One value at the samples: the plan's, or walking's and running's mixed by the run weight."""
        if None in self._tables:
            return _at(self._tables[None][name], index, weight, out, scratch)
        _at(self._tables["walk"][name], index, weight, out, scratch)
        run = _at(self._tables["run"][name], index, weight, work.floats("arm_run", out.size), scratch)
        run -= out
        run *= run_weight
        out += run
        return out

    def _centre_tables(self) -> None:
        """The arm's cycle mean before the standing amplitude on the grid (deg), cubic in speed.

        Made when first needed (a shoulder factor other than 1): one cycle mean per grid node and
        gait. Two gaits: each gait's mean, mixed by the samples' run weight, plus the ``defect``
        that makes the mix the blended arm's own mean where the run weight is the speed's (the
        walk -> run band at a constant speed; 0 outside the band).
        """
        if "centre" in next(iter(self._tables.values())):
            return
        # The centres depend on the plan alone (not on the factor or the samples), and one cycle mean
        # per grid node is most of an evaluation's cost: a table build evaluates one plan a dozen
        # times (its refinement rounds), so they are made once per plan and kept on it.
        made = vars(self.plan).get(_CENTRES_ATTRIBUTE)
        if made is None:
            made = self._make_centre_tables()
            vars(self.plan)[_CENTRES_ATTRIBUTE] = made
        own, self._defect = made
        for gait, table in own.items():
            self._tables[gait]["centre"] = table

    def _make_centre_tables(self) -> tuple[dict, Interpolant | float | None]:
        """Each gait's centre table (gait -> interpolant) and the two-gait ``defect`` (None for one gait)."""
        plan = self.plan

        def centre(values, gait):
            return values["shoulder_offset_deg"] + values["shoulder_gain_ratio"] * self._node_cycle_means(gait)

        own = {gait: centre(values, gait) for gait, values in self._values.items()}
        defect = None
        if None not in own:
            w = plan.run_weight
            defect = _table(centre(plan.arm, None) - ((1.0 - w) * own["walk"] + w * own["run"]),
                            plan.grid_mps, plan.break_nodes)
        return {gait: _table(values, plan.grid_mps, plan.break_nodes) for gait, values in own.items()}, defect

    # -- the shoulders -------------------------------------------------------------------------
    def finish(self, values: dict, left: np.ndarray, right: np.ndarray) -> None:
        """Turn the lagged opposite hips in the shoulder rows ``left``, ``right`` into the shoulders."""
        for row in (left, right):
            row *= values["gain"]
            row += values["offset"]
            if self.factor != 1.0:
                row -= values["centre"]
                row *= self.factor
                row += values["centre"]


def _table(values: np.ndarray, grid: np.ndarray, breaks) -> Interpolant | float:
    """A value on the grid as its `Interpolant` (cubic in speed), or a float where it is the same at every node.

    The measured arm's offset and lag (and the walking gain) do not change with speed: a constant
    needs no per-sample interpolation (the same numbers, without the look-ups).
    """
    values = np.asarray(values, dtype=float)
    if values.size and (values == values[0]).all():
        return float(values[0])
    return Interpolant.of(values, grid, breaks)


def _at(table, index, weight, out: np.ndarray, scratch: np.ndarray) -> np.ndarray:
    """`Interpolant.at`, or ``out`` filled with a constant `_table`."""
    if isinstance(table, float):
        out.fill(table)
        return out
    return table.at(index, weight, out, scratch)
