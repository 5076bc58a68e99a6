"""`GaitModel`: gait parameters at a speed, read from the coefficient JSON.

>>> from gaitdata import GaitModel
>>> model = GaitModel.load()                       # the packaged coefficient file
>>> p = model.params(1.39, population="adult")     # 5 km/h, refit model set
>>> round(p["step_length_m"] * p["step_frequency_steps_per_s"], 1)   # steady gait: about the speed, m/s
1.4
>>> p.units["step_length_m"], p.units["knee_swing_flexion_pct"]
('m', '%cycle')
>>> model.params([0.8, 1.2], population="child", height_cm=115).gait.tolist()
['walk', 'walk']

Body size. Every model set has a reference leg length per population and gait; a caller may
give another (``leg_length_m`` or ``height_cm``), and the parameters are scaled by dynamic
similarity (Hof 1996, `gaitdata.scaling`): the speed is made dimensionless with the caller's
leg length, lengths scale with L, frequencies with sqrt(g / L), angles and % cycle not at all.

Missing parameters. The refit set fits what the data support; a parameter it lacks is taken
from the published ``yi2013`` set and reported as such in ``GaitParameters.provenance``
(``"yi2013 (published; not refitted)"``), never silently.

Walk -> run. With ``gait="auto"`` the trajectory planner blends walking into running over a
narrow band of speeds just below the top of walking (`transition_band_mps`). A speed inside the
band gets the values of that blend (``gait`` ``"walk+run"``, ``run_weight`` the blend weight),
taken from the planner itself, so that what `params` prints at a speed is the motion planned there.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from . import document as _document
from ._checks import check_choice, check_in_range, check_speeds
from .errors import InputValueError
from .extrapolation import (
    MAX_EXTRAPOLATION_FACTOR,
    check_domain,
    check_physical,
    outside_own_data,
    physical_extrapolation_mps,
)
from .parameters import DERIVED_UNITS, GAIT_CHOICES, GAITS, POPULATIONS, derived_values
from .results import GaitParameters, IntervalSource
from .scaling import G_MPS2, Polynomials

if TYPE_CHECKING:  # pathlib is imported only when a path is given (start-up)
    from pathlib import Path

__all__ = ["GaitModel", "GaitParameters", "HEIGHT_RANGE_CM", "LEG_LENGTH_RANGE_M", "MAX_EXTRAPOLATION_FACTOR",
           "TRANSITION_BAND_HAT", "BLEND_GAIT"]

#: Plausible body sizes: sanity bounds chosen by gaitdata (not from a source), wide enough for
#: any child or adult mannequin; outside them a value is far more likely a unit mistake
#: (metres for centimetres) than a body.
HEIGHT_RANGE_CM = (50.0, 250.0)
LEG_LENGTH_RANGE_M = (0.25, 1.35)
#: Width of the walk -> run blend, in dimensionless speed v / sqrt(g L), ending at the top of walking
#: (gaitdata's choice: about 0.15 m/s for the adult).
TRANSITION_BAND_HAT = 0.05
#: ``GaitParameters.gait`` of a speed inside the walk -> run band (``run_weight`` says how much runs).
BLEND_GAIT = "walk+run"


class _Compiled(NamedTuple):
    """What evaluating one gait block needs, taken out of the document once.

    (A named tuple, not a dataclass: a dataclass costs about a millisecond of start-up to build.)

    ``domain_mps`` is the block's speed domain at the reference leg length; ``narrower`` lists the
    parameters whose own data cover less, as ``(name, low, high)`` in m/s at that leg length.
    """

    names: tuple
    polynomials: Polynomials
    units: dict
    provenance: dict
    domain_mps: tuple
    narrower: tuple
    reference_leg_length_m: float


def _narrower_domains(block_domain, names, domains) -> tuple:
    """``(name, low, high)`` of every parameter whose own data domain is narrower than the block's."""
    lo, hi = (float(v) for v in block_domain)
    return tuple((name, d[0], d[1]) for name, d in zip(names, domains)
                 if d is not None and (d[0] > lo * (1 + 1e-9) or d[1] < hi * (1 - 1e-9)))


class GaitModel:
    """Gait parameters as functions of speed, from a checked coefficient document.

    Parameters
    ----------
    document : dict
        A coefficient document (`gaitdata.document`); it is checked first.
    path : Path, optional
        Where it was read from (for messages).
    """

    def __init__(self, document: dict, *, path: Path | None = None, allow_unreleased_values: bool = False,
                 _checked: bool = False):
        if not _checked:
            _document.validate(document, path=path or "<document>", allow_unreleased_values=allow_unreleased_values)
        self.document = document
        self.path = path
        #: Why the values are not a known release's (only with ``allow_unreleased_values=True``), else None;
        #: every output of this model must show it.
        self.values_note = _document.unreleased_values_note(document) if allow_unreleased_values else None
        self._compiled: dict = {}
        self._lengths: dict = {}

    @classmethod
    def load(cls, path: Path | str | None = None, *, allow_unreleased_values: bool = False) -> "GaitModel":
        """Read and check a coefficient file (default: the one shipped with the package).

        Parameters
        ----------
        path : str or Path, optional
            The coefficient JSON.
        allow_unreleased_values : bool
            Load a file whose values are not those of the release it names (a local refit, an
            edited file); `values_note` then says so and every output shows it.
        """
        document = _document.read(path, allow_unreleased_values=allow_unreleased_values)
        if path:
            from pathlib import Path

            path = Path(path)
        return cls(document, path=path or None, allow_unreleased_values=allow_unreleased_values,
                   _checked=True)

    # -- introspection -------------------------------------------------------------------
    @property
    def model_sets(self) -> tuple[str, ...]:
        """Names of the model sets in the file (``refit``, ``yi2013``)."""
        return tuple(sorted(self.document["models"]))

    @property
    def values_version(self) -> str:
        """Version of the numbers in the file."""
        return self.document["values_version"]

    @property
    def content_sha256(self) -> str:
        """The file's content hash."""
        return self.document["content_sha256"]

    def _block(self, model_set: str, population: str, gait: str) -> dict | None:
        return self.document["models"][model_set]["populations"].get(population, {}).get(gait)

    def check_options(self, *, population: str = "adult", gait: str = "auto", model_set: str = "refit") -> None:
        """Refuse an unknown population, gait or model set with a message listing the valid ones."""
        check_choice("population", population, POPULATIONS)
        check_choice("gait", gait, GAIT_CHOICES)
        check_choice("model", model_set, self.model_sets)

    def gaits(self, *, population: str = "adult", model_set: str = "refit",
              model: str | None = None) -> tuple[str, ...]:
        """Gaits the model set covers for a population (``model`` is the old name of ``model_set``)."""
        model_set = model or model_set
        return tuple(g for g in GAITS if self._block(model_set, population, g) is not None)

    def leg_length_m(self, *, population: str = "adult", model_set: str = "refit", gait: str = "walk",
                     height_cm: float | None = None, leg_length_m: float | None = None,
                     model: str | None = None) -> float:
        """Leg length used for scaling, m: given, from height by the file's ratio, or the reference.

        Parameters
        ----------
        population, model_set, gait : str
            Which gait block's reference leg length applies when no size is given.
        height_cm : float, optional
            Body height, cm (`HEIGHT_RANGE_CM`); leg length = ratio x height.
        leg_length_m : float, optional
            Leg length, m (`LEG_LENGTH_RANGE_M`).
        """
        model_set = model or model_set
        if height_cm is not None and leg_length_m is not None:
            raise InputValueError("give either height_cm or leg_length_m, not both")
        if leg_length_m is not None:
            return check_in_range(leg_length_m, "leg length", "m", LEG_LENGTH_RANGE_M, what="a plausible body size")
        block = self._block(model_set, population, gait) or next(
            self._block(model_set, population, g) for g in self.gaits(population=population, model_set=model_set)
        )
        if height_cm is not None:
            height = check_in_range(height_cm, "height", "cm", HEIGHT_RANGE_CM, what="a plausible body size")
            return height / 100.0 * self.leg_length_ratio(block, model_set, height)
        return float(block["reference_leg_length_m"])

    def leg_length_ratio(self, block: dict, model_set: str, height_cm: float) -> float:
        """Leg length / height for a body of ``height_cm``: the gait block's own ratio, else the model set's.

        A block may give the ratio by stature (``by_stature_cm``: pairs of height in cm and ratio, e.g.
        children's proportions changing with growth); it is interpolated linearly and held beyond its ends.
        """
        ratio = block.get("leg_length_to_height_ratio") or self.document["models"][model_set].get(
            "leg_length_to_height_ratio")
        if ratio is None:
            raise InputValueError(f"model set {model_set!r} has no leg-length-to-height ratio")
        table = ratio.get("by_stature_cm")
        if table:
            heights, ratios = zip(*table)
            return float(np.interp(height_cm, heights, ratios))
        return float(ratio["ratio"])

    def speed_domain_mps(self, *, population: str = "adult", gait: str = "walk", model_set: str = "refit",
                         leg_length_m: float | None = None, model: str | None = None) -> tuple[float, float]:
        """Speed domain (m/s) of a gait model for a leg length (default: the reference)."""
        model_set = model or model_set
        if self._block(model_set, population, gait) is None:
            raise InputValueError(
                f"model set {model_set!r} has no {population} {gait} model; it has "
                f"{', '.join(self.gaits(population=population, model_set=model_set)) or 'none'}"
            )
        compiled = self._compile(model_set, population, gait)
        lo, hi = compiled.domain_mps
        if leg_length_m is None:
            return lo, hi
        factor = math.sqrt(leg_length_m / compiled.reference_leg_length_m)
        return lo * factor, hi * factor

    def transition_band_mps(self, *, population: str = "adult", model_set: str = "refit",
                            leg_length_m: float | None = None, model: str | None = None) -> tuple[float, float] | None:
        """The walk -> run blend band of ``gait="auto"`` (m/s) for a leg length, or None with one gait.

        ``[v_wr - TRANSITION_BAND_HAT sqrt(g L), v_wr]`` with ``v_wr`` the top of the walking domain
        (not below its bottom): the planner blends the two gaits' control points, shapes and stride
        frequency over it with weight ``6 x^5 - 15 x^4 + 10 x^3``, and `params` gives that blend there.
        """
        model_set = model or model_set
        if len(self.gaits(population=population, model_set=model_set)) != 2:
            return None
        leg = leg_length_m if leg_length_m is not None else self.leg_length_m(
            population=population, model_set=model_set, gait="walk")
        walk_lo, walk_hi = self.speed_domain_mps(population=population, gait="walk", model_set=model_set,
                                                 leg_length_m=leg)
        width = TRANSITION_BAND_HAT * math.sqrt(G_MPS2 * leg)
        return (max(walk_hi - width, walk_lo), walk_hi)

    # -- evaluation ----------------------------------------------------------------------
    def params(self, speed_mps, *, population: str = "adult", gait: str = "auto", model_set: str = "refit",
               height_cm: float | None = None, leg_length_m: float | None = None, extrapolate: bool = False,
               model: str | None = None, warn_for=None, blend: bool = True) -> GaitParameters:
        """Gait parameters at one speed or an array of speeds.

        Parameters
        ----------
        speed_mps : float or array_like
            Walking or running speed, m/s, > 0 (a number or a 1-d sequence).
        population : {"adult", "child"}
        gait : {"auto", "walk", "run"}
            ``"auto"`` walks at speeds inside the walking domain and runs above it (see
            `choose_gait`); inside the walk -> run band (`transition_band_mps`) it gives the
            planner's blend of the two (``gait`` ``"walk+run"``, ``run_weight``).
        model_set : {"refit", "yi2013"}
            ``"refit"`` (default): this package's fits; ``"yi2013"``: the paper as published.
            ``model`` is the old name of this option.
        height_cm, leg_length_m : float, optional
            Body size; parameters are scaled by dynamic similarity. Default: the model's
            reference leg length.
        extrapolate : bool
            Outside the data's speed domain, raise `SpeedDomainError` (default) or, if True,
            evaluate anyway with an `ExtrapolationWarning`.
        warn_for : collection of str, optional
            The parameters a caller uses: a speed outside the data of another parameter is flagged
            (``outside_data``, ``provenance``) but not warned about. Default: every parameter.
        blend : bool
            With ``gait="auto"``, the planner's walk -> run blend inside its band (default); False:
            the gait `choose_gait` picks, unblended (what the planner itself reads).

        Returns
        -------
        GaitParameters
        """
        model_set = model or model_set
        self.check_options(population=population, gait=gait, model_set=model_set)
        speeds = check_speeds(speed_mps)
        lengths = self._leg_lengths(population, gait, model_set, height_cm, leg_length_m)
        warn_for = None if warn_for is None else frozenset(warn_for)
        band = self._band(population, gait, model_set, lengths) if blend else None
        if speeds.ndim == 0:
            speed = float(speeds)
            if band is not None and band[0] < speed < band[1]:
                return self._blended(np.array([speed]), population, model_set, lengths, band, scalar=True)
            return self._params_scalar(speed, population, gait, model_set, lengths, extrapolate, warn_for)
        result = self._params_array(speeds, population, gait, model_set, lengths, extrapolate, warn_for)
        if band is not None:
            inside = (result.speed_mps > band[0]) & (result.speed_mps < band[1])
            if inside.any():
                return self._with_blend(result, inside, population, model_set, lengths, band)
        return result

    def _band(self, population, gait, model_set, lengths) -> tuple | None:
        """The walk -> run band (m/s) where ``gait="auto"`` blends, or None (an explicit gait; one gait)."""
        if gait != "auto" or len(lengths) != 2 or not math.isclose(lengths["walk"], lengths["run"]):
            return None
        return self.transition_band_mps(population=population, model_set=model_set, leg_length_m=lengths["walk"])

    def _blended(self, speeds: np.ndarray, population, model_set, lengths, band, *, scalar: bool) -> GaitParameters:
        """The planner's walk -> run blend at speeds inside the band (`gaitdata.trajectory.blend_parameters`)."""
        from .trajectory.blend import blend_parameters  # the planner builds on this module

        walk = self._params_array(speeds, population, "walk", model_set, lengths, False, None)
        # Below the running domain the planner holds running at its bottom: so does this.
        run_lo, _ = self.speed_domain_mps(population=population, gait="run", model_set=model_set,
                                          leg_length_m=lengths["run"])
        run = self._params_array(np.maximum(speeds, run_lo), population, "run", model_set, lengths, False, None)
        return blend_parameters(self, walk, run, population=population, model_set=model_set,
                                leg_length_m=lengths["walk"], scalar=scalar)

    def _with_blend(self, result: GaitParameters, inside, population, model_set, lengths, band) -> GaitParameters:
        """``result`` with the speeds inside the band replaced by the blend (`_blended`)."""
        from .trajectory.blend import merge_blend

        blend = self._blended(result.speed_mps[inside], population, model_set, lengths, band, scalar=False)
        return merge_blend(result, blend, inside)

    def _leg_lengths(self, population, gait, model_set, height_cm, leg_length_m) -> dict:
        """Leg length per available gait (cached for the reference body)."""
        key = (population, gait, model_set)
        if height_cm is None and leg_length_m is None and key in self._lengths:
            return self._lengths[key]
        available = self._available(population, gait, model_set)
        lengths = {g: self.leg_length_m(population=population, model_set=model_set, gait=g,
                                        height_cm=height_cm, leg_length_m=leg_length_m) for g in available}
        if height_cm is None and leg_length_m is None:
            self._lengths[key] = lengths
        return lengths

    def _available(self, population: str, gait: str, model_set: str) -> tuple[str, ...]:
        available = self.gaits(population=population, model_set=model_set)
        if not available:
            covered = [f"{pop} ({', '.join(self.gaits(population=pop, model_set=model_set))})"
                       for pop in POPULATIONS if self.gaits(population=pop, model_set=model_set)]
            others = [m for m in self.model_sets if m != model_set and self.gaits(population=population, model_set=m)]
            raise InputValueError(
                f"model set {model_set!r} has no {population} model; it covers {', '.join(covered)}"
                + (f"; {population} models are in: {', '.join(others)}" if others else "")
            )
        if gait != "auto" and gait not in available:
            raise InputValueError(
                f"model set {model_set!r} has no {population} {gait} model; it has {', '.join(available)}"
            )
        return available

    # the speeds outside a model's data (`gaitdata.extrapolation`), as methods
    _check_domain = check_domain
    _check_physical = check_physical
    _physical_extrapolation_mps = physical_extrapolation_mps
    _outside_own_data = staticmethod(outside_own_data)

    def _compile(self, model_set: str, population: str, gait: str) -> _Compiled:
        key = (model_set, population, gait)
        compiled = self._compiled.get(key)
        if compiled is None:
            names, specs, references, units, provenance = [], [], [], {}, {}
            for name, spec, origin in self._parameters(model_set, population, gait):
                block = self._block(origin, population, gait) or self._block(model_set, population, gait)
                names.append(name)
                specs.append(spec)
                references.append(float(block["reference_leg_length_m"]))
                units[name] = spec["unit"]
                provenance[name] = self._provenance(model_set, origin, population, gait, spec)
            block = self._block(model_set, population, gait)
            polynomials = Polynomials(specs, references)
            reference = float(block["reference_leg_length_m"])
            domain = tuple(float(v) for v in block["speed_domain_mps"])
            narrower = _narrower_domains(domain, names, polynomials.domains_mps(reference))
            compiled = _Compiled(tuple(names), polynomials, units, provenance, domain, narrower, reference)
            self._compiled[key] = compiled
        return compiled

    def _params_scalar(self, speed, population, gait, model_set, lengths, extrapolate, warn_for) -> GaitParameters:
        if gait == "auto":
            gait = "walk" if "walk" in lengths else "run"
            if len(lengths) == 2:
                walk = self._compile(model_set, population, "walk")
                walk_hi = walk.domain_mps[1] * math.sqrt(lengths["walk"] / walk.reference_leg_length_m)
                gait = "walk" if speed <= walk_hi * (1 + 1e-12) else "run"
        leg = lengths[gait]
        compiled = self._compile(model_set, population, gait)
        factor = math.sqrt(leg / compiled.reference_leg_length_m)
        lo, hi = compiled.domain_mps
        extrapolated = not lo * factor * (1 - 1e-12) <= speed <= hi * factor * (1 + 1e-12)
        if extrapolated:
            self._check_domain(speed, gait, population, model_set, leg, extrapolate)
        values = dict(zip(compiled.names, compiled.polynomials.evaluate(speed, leg)))
        if extrapolated:
            self._check_physical(values, speed, gait, population, model_set, leg)
        units, provenance = dict(compiled.units), dict(compiled.provenance)
        outside = {}
        if compiled.narrower:
            outside, beyond = self._outside_own_data(compiled, speed, factor, provenance, gait, warn_for)
            extrapolated = extrapolated or bool(beyond)
        self._add_derived(values, units, provenance, model_set)
        intervals = (IntervalSource(compiled.names, compiled.polynomials, speed, leg),)
        return GaitParameters(values, speed, gait, population, model_set, leg, units, provenance, extrapolated,
                              intervals, outside)

    def _params_array(self, speeds, population, gait, model_set, lengths, extrapolate, warn_for) -> GaitParameters:
        flat = np.atleast_1d(speeds)
        chosen = self.choose_gait(flat, population=population, model_set=model_set, leg_lengths=lengths) \
            if gait == "auto" else np.full(flat.shape, gait)
        extrapolated = np.zeros(flat.shape, dtype=bool)
        intervals, outside = [], {}
        values: dict[str, np.ndarray] = {}
        units: dict[str, str] = {}
        provenance: dict[str, str] = {}
        for g in GAITS:
            mask = chosen == g
            if not mask.any():
                continue
            whole = bool(mask.all())
            part = flat if whole else flat[mask]
            beyond = self._check_domain(part, g, population, model_set, lengths[g], extrapolate)
            extrapolated[mask] |= beyond
            compiled = self._compile(model_set, population, g)
            intervals.append(IntervalSource(compiled.names, compiled.polynomials, part, lengths[g],
                                             None if whole else mask))
            evaluated = compiled.polynomials.evaluate(part, lengths[g])
            if beyond.any():
                self._check_physical({n: v[beyond] for n, v in zip(compiled.names, evaluated)}, part[beyond], g,
                                     population, model_set, lengths[g])
            for name, value in zip(compiled.names, evaluated):
                if whole:
                    values[name] = value
                else:
                    values.setdefault(name, np.full(flat.shape, np.nan))[mask] = value
            units.update(compiled.units)
            provenance.update(compiled.provenance)
            if compiled.narrower:
                factor = math.sqrt(lengths[g] / compiled.reference_leg_length_m)
                found, beyond = self._outside_own_data(compiled, part, factor, provenance, g, warn_for)
                outside.update(found)
                extrapolated[mask] |= beyond
        self._add_derived(values, units, provenance, model_set)
        first = str(chosen[0])
        length = lengths[first] if (chosen == first).all() else float("nan")
        return GaitParameters(values, flat, chosen, population, model_set, length, units, provenance, extrapolated,
                              tuple(intervals), outside)

    @staticmethod
    def _add_derived(values: dict, units: dict, provenance: dict, model_set: str) -> None:
        for name, value in derived_values(values).items():
            # A quantity the set itself fits (not a published fallback) is kept as fitted.
            if name in values and provenance.get(name) == model_set:
                continue
            values[name] = value
            units[name] = DERIVED_UNITS[name]
            provenance[name] = "derived"

    def trajectory(self, speed_profile, rate_hz: float, *, model_set: str | None = None, model: str | None = None,
                   **options):
        """Joint-angle setpoints for a speed or speed profile; see `gaitdata.trajectory.plan_trajectory`.

        Returns the setpoints ``time_s, phase, speed_mps, hip_left_deg, hip_right_deg,
        knee_left_deg, knee_right_deg, shoulder_left_deg, shoulder_right_deg`` (degrees,
        flexion positive; hip = thigh to the vertical). Other keywords (``duration_s``,
        ``population``, ``gait``, ``height_cm``, ``leg_length_m``, ``shoulder_factor``,
        ``extrapolate``, ..., or ``request=``, a `PlanRequest`) are passed on; ``model`` or
        ``model_set`` (default ``"refit"``, or the request's) names the model set.
        """
        from .trajectory import plan_trajectory  # the planner builds on this module

        if (model or model_set) is not None:
            options["model_set"] = model or model_set
        return plan_trajectory(self, speed_profile, rate_hz, **options)

    def choose_gait(self, speed_mps, *, population: str = "adult", model_set: str = "refit",
                    leg_lengths: dict | None = None, model: str | None = None) -> np.ndarray:
        """Gait chosen by ``gait="auto"`` per speed (array of ``"walk"``/``"run"``).

        Walk up to the top of the walking domain, run above. The rule uses where the data of the two
        gait models meet rather than a transition speed from outside: a speed inside the walking
        model's domain walks; a faster one runs.
        """
        model_set = model or model_set
        speeds = np.atleast_1d(np.asarray(speed_mps, dtype=float))
        available = self.gaits(population=population, model_set=model_set)
        if len(available) == 1:
            return np.full(speeds.shape, available[0])
        leg = (leg_lengths or {}).get("walk")
        _, walk_hi = self.speed_domain_mps(population=population, gait="walk", model_set=model_set, leg_length_m=leg)
        return np.where(speeds <= walk_hi * (1 + 1e-12), "walk", "run")

    def gait_notes(self, *, population: str, gait: str, model_set: str = "refit",
                   model: str | None = None) -> list[str]:
        """What a user of this gait model must be told: how it was made, and published errata.

        One line per note: child running made from adult running (`derived_gait_note`), and,
        for the ``yi2013`` set, the audit finding ids recorded as errata of its equations.
        """
        model_set = model or model_set
        notes = []
        derived = self.derived_gait_note(population=population, gait=gait, model_set=model_set)
        if derived:
            notes.append(f"{population} {gait}: {derived}")
        block = self._block(model_set, population, gait) or {}
        errata = sorted({e.split(":")[0] for spec in block.get("parameters", {}).values()
                         for e in spec.get("errata", [])})
        if errata:
            notes.append(f"{model_set} {population} {gait}: published equations with errata "
                         f"({', '.join(errata)}); see `gaitdata audit`")
        return notes

    def derived_gait_note(self, *, population: str, gait: str, model_set: str = "refit",
                          model: str | None = None) -> str | None:
        """How a gait model was made from another population's data, or None if from its own.

        Child running in the refit set is adult running scaled by dynamic similarity (there are
        no children's running data); everything that shows it should say so.
        """
        block = self._block(model or model_set, population, gait) or {}
        scaled = block.get("scaled_from")
        return scaled["label"] if scaled else None

    def _provenance(self, model_set: str, origin: str, population: str, gait: str, spec: dict) -> str:
        """Which set a value comes from, with what a user must know about it."""
        if origin != model_set:
            return f"{origin} (published; not refitted)"
        notes = []
        scaled = self._block(model_set, population, gait).get("scaled_from")
        if scaled:
            notes.append(scaled["label"])
        if spec.get("applied_from"):
            notes.append(spec["applied_from"])
        errata = [e.split(":")[0] for e in spec.get("errata", [])]
        if errata:
            notes.append("errata: " + ", ".join(errata))
        return f"{model_set} ({'; '.join(notes)})" if notes else model_set

    def _parameters(self, model_set: str, population: str, gait: str):
        """Yield ``(name, spec, model set it comes from)``; refit gaps filled from yi2013."""
        own = self._block(model_set, population, gait)["parameters"]
        for name in sorted(own):
            yield name, own[name], model_set
        if model_set != "yi2013":
            fallback = self._block("yi2013", population, gait)
            for name in sorted((fallback or {}).get("parameters", {})):
                if name not in own:
                    yield name, fallback["parameters"][name], "yi2013"

