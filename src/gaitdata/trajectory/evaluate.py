"""Setpoints from a speed profile: sampling, phase integration, evaluation (`plan_trajectory`, `SetpointStream`).

Nothing is returned that a leg cannot make: every block of setpoints is checked before it is
handed on, each value finite and inside `JOINT_RANGE_DEG` (NaN is always a violation); the
shoulder factor is at most `MAX_SHOULDER_FACTOR`; extrapolation stops at
`gaitdata.trajectory.planner.MAX_EXTRAPOLATION`.
"""

from __future__ import annotations

import math

import numpy as np

from .._checks import check_choice, check_positive, plain, to_number
from ..errors import InputValueError
from .arm import SHOULDER_RULE_TEXT, check_shoulder, fallback_note
from .band_slew import BAND_WINDOWS, band_window_info, causal_read_speeds, stride_rate_at_distance
from .control_points import JOINT_RANGE_DEG, STANDING_POSE_DEG
from .grid import merge_intervals
from .kernels import PlanEvaluator
from .output import ANGLE_COLUMNS, COLUMNS, Cycle, Trajectory
from .planner import SpeedPlan, plan_speed_grid
from .profiles import SpeedProfile, as_speed_profile
from .request import PlanRequest
from .shape_grid import ShapeGrid, check_shapes, shape_grid_info
from .transition import RunWeightSchedule
from .writer import Writable, coefficients_record

__all__ = ["MAX_SAMPLES", "CHUNK_SAMPLES", "MAX_SHOULDER_FACTOR", "LEADS", "BAND_WINDOWS", "check_shoulder_factor",
           "check_setpoints", "plan_angles", "fill_in_chunks", "plan_trajectory", "SetpointStream",
           "stride_frequency_hz", "plan_cycle", "speed_plan_for", "PlanRequest"]

#: Largest number of samples `plan_trajectory` will produce (about 14 h at 1 kHz).
MAX_SAMPLES = 50_000_000
#: Samples evaluated at a time (bounds the temporary memory to a few MB).
CHUNK_SAMPLES = 1 << 16
#: Largest shoulder factor: one and a half times the arm swing (measured, or the paper's opposite hip;
#: gaitdata's bound; with it the arm of the fastest run the models cover stays inside the shoulder
#: range of `JOINT_RANGE_DEG`, with either rule).
MAX_SHOULDER_FACTOR = 1.5
#: The leading leg (the one that swings first from t = 0) -> right-leg phase at t = 0, cycles. At phase
#: 0 the right heel strikes and the left leg, half a cycle on, is about to swing: the left leads.
LEADS = {"left": 0.0, "right": 0.5}


def check_shoulder_factor(value) -> float:
    """Check a shoulder factor: a finite number in 0 - `MAX_SHOULDER_FACTOR` (0: no arm swing).

    Parameters
    ----------
    value : float or str
        The arm swing's scale (dimensionless; `gaitdata.trajectory.arm`).

    Returns
    -------
    float

    Raises
    ------
    InputValueError
        Not a number, not finite, negative (each arm would swing against the opposite hip), or
        above `MAX_SHOULDER_FACTOR`.
    """
    factor = to_number(value, "shoulder factor", "(a number >= 0)")
    if not math.isfinite(factor):
        raise InputValueError(f"shoulder factor {plain(factor)} is not finite; give a number >= 0")
    if factor < 0:
        raise InputValueError(
            f"shoulder factor {factor:g} is negative: it would swing each arm against the opposite hip, "
            "which neither the measured arms nor Yi et al. 2013 (shoulder = factor x opposite hip) do; give a "
            "factor >= 0 (0 keeps the arms still)"
        )
    if factor > MAX_SHOULDER_FACTOR:
        raise InputValueError(
            f"shoulder factor {factor:g} is above {MAX_SHOULDER_FACTOR:g} (1.5 times the arm swing, "
            "gaitdata's bound, which keeps the arm swing in a human range); give 0 - "
            f"{MAX_SHOULDER_FACTOR:g}"
        )
    return factor


def check_setpoints(block: np.ndarray, *, what: str = "the planned setpoints") -> None:
    """Refuse a block of setpoints (rows `COLUMNS`) with a value not finite or outside `JOINT_RANGE_DEG`.

    Parameters
    ----------
    block : ndarray, shape (9, n)
    what : str
        How the message names the setpoints.

    Raises
    ------
    InputValueError
        Naming the column, the time and the value; NaN always counts.
    """
    if _within_ranges(block):
        return
    bad = ~np.isfinite(block)
    if bad.any():
        row, column = np.argwhere(bad)[0]
        raise InputValueError(
            f"{what} are not finite: {COLUMNS[row]} is {plain(block[row, column])} at t = "
            f"{plain(block[0, column])} s; nothing is returned or written (check the coefficient file "
            "and the options)"
        )
    for row in range(3, len(COLUMNS)):
        joint = COLUMNS[row].split("_")[0]
        lo, hi = JOINT_RANGE_DEG[joint]
        values = block[row]
        low, high = float(values.min()), float(values.max())
        if low < lo or high > hi:
            column = int(np.argmin(values)) if low < lo else int(np.argmax(values))
            raise InputValueError(
                f"{what} leave the {joint} range {lo:g} - {hi:g} deg: {COLUMNS[row]} is "
                f"{values[column]:.6g} deg at t = {block[0, column]:.6g} s; nothing is returned or written "
                "(a shoulder factor or an extrapolation too large?)"
            )


def _within_ranges(block: np.ndarray) -> bool:
    """Whether every value of ``block`` is finite and each angle inside `JOINT_RANGE_DEG`, by reductions alone.

    A NaN makes a row's minimum NaN (no comparison holds) and an infinity its sum or extreme
    infinite, so a True here is exact; a False sends `check_setpoints` to the value-by-value
    search, which finds and names the value (or, a sum that only overflowed, passes the block).
    """
    with np.errstate(over="ignore", invalid="ignore"):   # a sum past the largest float only means: look closer
        sums = [float(np.add.reduce(block[row])) for row in range(3)]
    if not all(math.isfinite(total) for total in sums):
        return False
    for row in range(3, len(COLUMNS)):
        lo, hi = JOINT_RANGE_DEG[COLUMNS[row].split("_")[0]]
        values = block[row]
        if not (float(values.min()) >= lo and float(values.max()) <= hi):
            return False
    return True


def plan_angles(plan: SpeedPlan, phase_cycles, speed_mps, *, shoulder_factor: float = 1.0,
                shoulder: str = "data") -> dict:
    """Evaluate a `SpeedPlan` at given phases and speeds (no time integration).

    Parameters
    ----------
    plan : SpeedPlan
        From `plan_speed_grid`; the speeds must lie in what it covers.
    phase_cycles : array_like
        Right-leg phase, cycles (0 = right heel contact).
    speed_mps : float or array_like
        Speed per sample, m/s.
    shoulder_factor : float
        >= 0 (see `plan_trajectory`).
    shoulder : {"data", "paper"}
        The shoulder rule (see `plan_trajectory`).

    Returns
    -------
    dict
        ``hip_left_deg``, ``hip_right_deg``, ``knee_left_deg``, ``knee_right_deg``,
        ``shoulder_left_deg``, ``shoulder_right_deg``: angles in deg, arrays of the phases' shape.

    Raises
    ------
    InputValueError
        Speeds outside the plan's grid, or a bad shoulder factor.
    """
    factor = check_shoulder_factor(shoulder_factor)
    check_shoulder(shoulder)
    phase = np.asarray(phase_cycles, dtype=float)
    if not np.isfinite(phase).all():
        raise InputValueError("phases must be finite numbers (cycles)")
    speeds = np.broadcast_to(np.asarray(speed_mps, dtype=float), phase.shape).ravel()
    flat_phase = phase.ravel()
    if speeds.size and (speeds.min() < plan.grid_mps[0] - 1e-12 or speeds.max() > plan.grid_mps[-1] + 1e-12):
        raise InputValueError(
            f"speeds {speeds.min():g}-{speeds.max():g} m/s are outside the plan's "
            f"{plan.grid_mps[0]:g}-{plan.grid_mps[-1]:g} m/s"
        )
    out = np.empty((len(COLUMNS), flat_phase.size))
    fill_in_chunks(PlanEvaluator(plan, factor, shoulder), speeds, flat_phase, out)
    return {name: out[COLUMNS.index(name)].reshape(phase.shape) for name in ANGLE_COLUMNS}


def fill_in_chunks(evaluator: PlanEvaluator, speeds: np.ndarray, phases: np.ndarray, out: np.ndarray) -> None:
    """``out[:, k]``: the planner's columns at speed ``speeds[k]`` (m/s) and phase ``phases[k]`` (cycles), flat arrays.

    In chunks of `CHUNK_SAMPLES`, each clipped to the plan's grid, located and filled: the planner's bits
    depend on the chunking, so whatever must equal `plan_angles` (the compact build's sampler) fills here.
    """
    grid = evaluator.plan.grid_mps
    for begin in range(0, phases.size, CHUNK_SAMPLES):
        rows = slice(begin, min(begin + CHUNK_SAMPLES, phases.size))
        chunk_speeds = np.clip(speeds[rows], grid[0], grid[-1])
        evaluator.fill(evaluator.locate(chunk_speeds), np.ascontiguousarray(phases[rows]), out[:, rows])


def plan_trajectory(model, speed_profile, rate_hz, *, duration_s=None, stream=False,
                    request: PlanRequest | None = None, **options) -> Trajectory:
    """Joint-angle setpoints at a controller's rate for a (possibly changing) speed.

    Parameters
    ----------
    model : GaitModel
    speed_profile : float, (times, speeds), table or path
        Constant speed in m/s (>= 0; 0 stands), or a profile with ``time_s`` (s) and
        ``speed_mps`` (m/s) (or ``speed_kmh``), the monotone C1 cubic between rows, held beyond
        its ends (see `gaitdata.trajectory.profiles`).
    rate_hz : float
        Setpoint rate, Hz; samples at ``t = k / rate_hz``, ``k = 0 .. round(duration_s * rate_hz) - 1``.
    duration_s : float, optional
        Length, s. Default: the last time of the profile (required for a constant speed).
    request : PlanRequest, optional
        The plan's options (population, gait, body size, model set, extrapolation, method and
        templates, shoulder rule and factor, start phase or leading leg, cadence and amplitude factors, band
        window: ``"causal"`` is what `GaitController` does in the walk -> run band; `PlanRequest`); default: all.
    **options
        `PlanRequest`'s fields as keywords (``population="child"``, ``shoulder_factor=0.5``, ...),
        each replacing the request's.
    stream : bool
        Return a `SetpointStream` instead: the same samples, planned block by block when they are
        read or written (memory flat in the duration).

    Returns
    -------
    Trajectory
        Columns `COLUMNS`: ``time_s`` (s), ``phase`` (cycles of the right leg, cumulative),
        ``speed_mps`` (m/s), ``hip_left_deg``, ``hip_right_deg`` (thigh to vertical, flexion
        positive), ``knee_left_deg``, ``knee_right_deg`` (flexion positive),
        ``shoulder_left_deg``, ``shoulder_right_deg`` (flexion = arm forward positive).
        ``Trajectory.plan`` records the model set, leg length, domains, rules and templates used,
        ``gaits_used`` (the gaits reached by the samples, weight > 0), ``notes``
        (`GaitModel.gait_notes` of those gaits: lines the user must be shown), ``start`` and
        ``motion_notes`` (how the run starts, which leg leads; lines to show too), ``lead``.

    Raises
    ------
    InputValueError, SpeedDomainError
        Bad rate, duration, profile or options (e.g. a negative shoulder factor); speeds above
        the model's domain, or, with an explicit gait, between the bottom of the walking domain
        and the gait's own domain (the same errors as `GaitModel.params`); setpoints not finite or
        outside `JOINT_RANGE_DEG` (`check_setpoints`).
    """
    setpoints = SetpointStream(model, speed_profile, rate_hz, duration_s=duration_s, request=request, **options)
    return setpoints if stream else setpoints.collect()


class SetpointStream(Writable):
    """The setpoints of `plan_trajectory`, block by block (memory bounded by `CHUNK_SAMPLES`).

    ``blocks()`` yields (9, m) arrays of `COLUMNS` (views of one reused buffer: use or copy each
    before the next), each checked by `check_setpoints`; ``to_csv``/``to_npz`` write them as they
    come; ``collect()`` gives the `Trajectory`; ``plan`` is `Trajectory.plan`.

    Parameters
    ----------
    model, speed_profile, rate_hz, duration_s, request, **options
        As `plan_trajectory` (the options are checked and the speed grid planned at once).
    speed_plan : SpeedPlan, optional
        The speed grid already planned for this request (`plan_speed_grid` with
        ``request.grid_options()``) covering every speed the profile reaches: reused, not planned
        again (a service that plans several runs of one request over the same speeds plans once).

    Attributes
    ----------
    samples : int
        Number of samples.
    profile : SpeedProfile
    speed_plan : SpeedPlan
    request : PlanRequest
        The options planned with.
    info : dict
        `Trajectory.plan` as far as known (``gaits_used`` and ``notes`` once every block was made;
        `plan` finds them by a pass over the speeds when asked before).
    """

    columns = COLUMNS

    def __init__(self, model, speed_profile, rate_hz, *, duration_s=None, request: PlanRequest | None = None,
                 speed_plan: SpeedPlan | None = None, **options):
        self.request = request = PlanRequest.of(request, **options)
        self.rate_hz = check_positive(rate_hz, "rate", "Hz")
        self.profile = as_speed_profile(speed_profile)
        duration = _duration(self.profile, duration_s)
        factor = check_shoulder_factor(request.shoulder_factor)
        shoulder = request.shoulder
        check_shoulder(shoulder)
        grid = check_shapes(request.shapes, request.method) == "grid"
        self.samples = _sample_count(duration, self.rate_hz)
        self.start_phase, lead = _start_phase(request.start_phase, request.lead)
        self.cadence_factor = _factor(request.cadence_factor, "cadence factor")
        self.amplitude_factor = _factor(request.amplitude_factor, "amplitude factor")
        end_s = (self.samples - 1) / self.rate_hz
        path_v, intervals = _speeds_reached(self.profile, end_s)
        if speed_plan is None:
            speed_plan = plan_speed_grid(model, path_v, **request.grid_options(), intervals=intervals,
                                         uses_arm=shoulder == "data")
        else:
            _check_covers(speed_plan, path_v, intervals)
        self.speed_plan = speed_plan
        self.constant = path_v[0] if np.ptp(path_v) == 0 else None
        self.band_window = check_choice("band window", request.band_window, tuple(BAND_WINDOWS))
        centred = self.constant is None and self.band_window == "centred"
        self.schedule = RunWeightSchedule(self.speed_plan, self.profile, end_s) if centred else None
        self._evaluator = PlanEvaluator(self.speed_plan, factor, shoulder)
        self._causal = causal_read_speeds(model, self.speed_plan, request, self.rate_hz, self.constant is not None)
        # the one seam of the approximating path: only the shapes of varying chunks are read from grids
        self._fill = ShapeGrid(self._evaluator, model, request).fill if grid else self._evaluator.fill
        self._model = model
        start, motion_notes = _start_notes(self.profile, self.constant, lead)
        rule = self._evaluator.shoulder_rule
        self.info = dict(self.speed_plan.info, gaits_used=[], notes=[], rate_hz=self.rate_hz, duration_s=duration,
                         shoulder_factor=factor, shoulder=shoulder, shoulder_rule=SHOULDER_RULE_TEXT[rule],
                         start_phase=self.start_phase, lead=lead, start=start, **band_window_info(self.band_window),
                         motion_notes=motion_notes, coefficients=coefficients_record(model))
        self._shoulder_notes = [fallback_note(self.info)] if rule != shoulder else []
        self._complete = False
        if self.cadence_factor != 1.0 or self.amplitude_factor != 1.0:
            self.info.update(cadence_factor=self.cadence_factor, amplitude_factor=self.amplitude_factor)
        if grid:
            self.info.update(shape_grid_info())

    def __len__(self) -> int:
        """Number of samples."""
        return self.samples

    @property
    def plan(self) -> dict:
        """`Trajectory.plan`: how the samples are planned, with ``gaits_used`` and ``notes``."""
        if not self._complete:
            gaits_used = [g for g in self.speed_plan.gaits if g in self._gaits_reached()]
            self.info.update(gaits_used=gaits_used,
                             notes=_notes(self._model, gaits_used, self.info) + self._shoulder_notes)
            self._complete = True
        return self.info

    @property
    def notes(self) -> list[str]:
        """``plan["notes"]``."""
        return self.plan["notes"]

    def collect(self) -> Trajectory:
        """All samples in memory, as a `Trajectory`."""
        values = np.empty((len(COLUMNS), self.samples))
        for _ in self.blocks(values):  # the blocks are written into ``values``
            pass
        return Trajectory(values, self.plan)

    def blocks(self, out: np.ndarray | None = None):
        """Yield (9, m) blocks of setpoints in order, into ``out`` (9, n) if given, else one reused buffer.

        ``info`` gets ``gaits_used`` and ``notes`` when the last block has been made.
        """
        n, rate, evaluator = self.samples, self.rate_hz, self._evaluator
        buffer = np.empty((len(COLUMNS), min(CHUNK_SAMPLES, n))) if out is None else None
        phase_before, stride_before = self.start_phase, None
        reached = set()
        causal = None if self._causal is None else self._causal.fresh()    # one pass's read
        for begin in range(0, n, CHUNK_SAMPLES):
            end = min(begin + CHUNK_SAMPLES, n)
            block = out[:, begin:end] if out is not None else buffer[:, :end - begin]
            time_s, phase, speeds = block[0], block[1], block[2]
            run_weight = self._speeds(begin, time_s, speeds)
            read = speeds if causal is None else causal.read(speeds)    # the speed the model is read at
            located = evaluator.locate(read, run_weight)
            stride = stride_rate_at_distance(evaluator.stride_frequency_hz(located), speeds, read)
            if self.cadence_factor != 1.0:
                stride = stride * self.cadence_factor
            phase_before, stride_before = _integrate_phase(stride, rate, phase_before, stride_before, phase)
            self._fill(located, phase, block)
            if self.amplitude_factor != 1.0:
                _scale_about_standing(block, self.amplitude_factor)
            check_setpoints(block)
            reached |= evaluator.gaits_reached(read, located)
            if end == n:
                gaits_used = [g for g in self.speed_plan.gaits if g in reached]
                self.info.update(gaits_used=gaits_used,
                                 notes=_notes(self._model, gaits_used, self.info) + self._shoulder_notes)
                self._complete = True
            yield block

    def _speeds(self, begin: int, time_s: np.ndarray, speeds: np.ndarray):
        """Times (s) and speeds (m/s) of samples ``begin ..`` in place; return their run weight (or None)."""
        np.divide(np.arange(begin, begin + time_s.size, dtype=float), self.rate_hz, out=time_s)
        if self.constant is None:
            speeds[:] = self.profile.speed_at(time_s)
        else:
            speeds[:] = self.constant
        return None if self.schedule is None else self.schedule.run_weight_at(time_s, speeds)

    def _gaits_reached(self) -> set:
        """The gaits the samples reach, from their speeds alone (no angles)."""
        reached = set()
        size = min(CHUNK_SAMPLES, self.samples)
        time_s, speeds = np.empty(size), np.empty(size)
        causal = None if self._causal is None else self._causal.fresh()    # one pass's read
        for begin in range(0, self.samples, CHUNK_SAMPLES):
            count = min(CHUNK_SAMPLES, self.samples - begin)
            run_weight = self._speeds(begin, time_s[:count], speeds[:count])
            located = self._evaluator.locate(read := speeds[:count] if causal is None else causal.read(speeds[:count]),
                                             run_weight)
            reached |= self._evaluator.gaits_reached(read, located)
        return reached


def _scale_about_standing(block: np.ndarray, factor: float) -> None:
    """The angle rows of ``block`` times ``factor`` about the standing pose (0 deg for every joint)."""
    for row in range(3, len(COLUMNS)):
        stand = STANDING_POSE_DEG.get(COLUMNS[row].split("_")[0], 0.0)
        block[row] -= stand
        block[row] *= factor
        block[row] += stand


def _factor(value, name: str) -> float:
    """A scale factor in (0, 1]."""
    factor = check_positive(value, name, "(a number in (0, 1])")
    if factor > 1.0:
        raise InputValueError(f"{name} {factor:g} is above 1; give a number in (0, 1] (1 = unscaled)")
    return factor


def _start_phase(start_phase, lead) -> tuple[float, str]:
    """The right-leg phase at t = 0 (cycles, finite) and the leading leg it makes."""
    phase = to_number(start_phase, "start phase", "cycles")
    if not math.isfinite(phase):
        raise InputValueError(f"start phase {plain(phase)} is not finite; give the right-leg phase at t = 0 "
                              "in cycles (0 = right heel contact)")
    if lead is not None:
        check_choice("lead", lead, tuple(LEADS))
        if phase != 0.0:
            raise InputValueError("give a leading leg or a start phase, not both")
        return LEADS[lead], lead
    # the leg that swings first: the one whose phase is in the second half of its cycle at t = 0
    return phase, "left" if (phase % 1.0) < 0.5 else "right"


def _start_notes(profile: SpeedProfile, constant, lead: str) -> tuple[str, list]:
    """How the run starts (``"standing"`` / ``"mid-stride"``) and the lines that say so."""
    speed0 = float(profile.speed_at(0.0))
    if speed0 == 0.0:
        return "standing", [f"starts from standing; the {lead} leg swings first"]
    what = "a constant speed" if constant is not None else f"{speed0:.4g} m/s"
    return "mid-stride", [
        f"starts mid-stride at full amplitude at {what} at t = 0 (no start from standing; the {lead} leg "
        "swings first); give a start distance (--start-distance-m) to start from standing"
    ]


def _notes(model, gaits_used: list, info: dict) -> list[str]:
    """`GaitModel.gait_notes` of the gaits the samples reach, in order (and the plan's gait rule, if one acted)."""
    notes = [note for g in gaits_used
             for note in model.gait_notes(population=info["population"], gait=g, model=info["model_set"])]
    if info.get("gait_rule") and "walk" in gaits_used:
        notes.append(info["gait_rule"])
    return notes


def _duration(profile: SpeedProfile, duration_s) -> float:
    """The duration (s), checked; by default the profile's last time."""
    if duration_s is None:
        if len(profile) < 2:
            raise InputValueError("give a duration (duration_s, --duration; s) for a constant speed "
                                  "or a one-row profile")
        duration_s = float(profile.time_s[-1])
    return check_positive(duration_s, "duration", "s")


def _sample_count(duration: float, rate: float) -> int:
    """Samples in ``duration`` s at ``rate`` Hz, checked (at least 1, at most `MAX_SAMPLES`)."""
    product = duration * rate
    if not math.isfinite(product) or product > MAX_SAMPLES + 0.5:
        shown = "more samples than a float can count" if not math.isfinite(product) else f"{product:.6g} samples"
        raise InputValueError(
            f"duration {duration:g} s at {rate:g} Hz gives {shown}; at most {MAX_SAMPLES} per call"
        )
    n = int(round(product))
    if n < 1:
        raise InputValueError(f"duration {duration:g} s at {rate:g} Hz gives no sample")
    return n


def _speeds_reached(profile: SpeedProfile, end_s: float) -> tuple[np.ndarray, list]:
    """The speeds the samples reach, m/s.

    The rows inside ``[0, end_s]`` and the ends, and every piece between them (as intervals,
    merged; the speed between two rows stays between theirs).
    """
    knots_t = profile.time_s
    inside = (knots_t > 0) & (knots_t < end_s)
    path_t = np.concatenate([[0.0], knots_t[inside], [end_s]])
    path_v = profile.speed_at(path_t)
    pieces = [np.column_stack([path_v[:-1], path_v[1:]])] if path_v.size > 1 else []
    if len(profile) > 1 and not profile.monotone:
        # a row acceleration given by hand (a stop from a moment of the run) may overshoot the rows
        lo, hi = profile.segment_ranges()
        reached = (profile.time_s[1:] > 0) & (profile.time_s[:-1] < end_s) & ((lo != 0.0) | (hi != 0.0))
        pieces.append(np.column_stack([lo[reached], hi[reached]]))
    return path_v, merge_intervals(np.concatenate(pieces)) if pieces else []


def _integrate_phase(stride_hz, rate: float, phase_before: float, stride_before: float | None,
                     out: np.ndarray) -> tuple[float, float]:
    """Phase (cycles) = the running trapezoidal integral of the stride frequency (Hz), into ``out``.

    Returns the last phase and stride frequency, where the next chunk continues.
    """
    stride = np.broadcast_to(stride_hz, out.shape)
    if np.ndim(stride_hz) == 0:
        # one stride frequency: (f + f) * 0.5 is f exactly, so each step is f / rate (two passes fewer)
        out[1:] = float(stride_hz) / rate
    else:
        np.add(stride[1:], stride[:-1], out=out[1:])
        out[1:] *= 0.5
        out[1:] /= rate
    out[0] = 0.0 if stride_before is None else 0.5 * (stride[0] + stride_before) / rate
    np.cumsum(out, out=out)
    out += phase_before
    return float(out[-1]), float(stride[-1])


def _check_covers(plan: SpeedPlan, path_v: np.ndarray, intervals: list) -> None:
    """Refuse a reused speed plan whose grid does not cover every speed a profile reaches."""
    reached = np.concatenate([path_v, np.asarray(intervals, dtype=float).ravel()])
    low, high = float(reached.min()), float(reached.max())
    if low < plan.grid_mps[0] - 1e-12 or high > plan.grid_mps[-1] + 1e-12:
        raise InputValueError(f"the speed plan covers {plan.grid_mps[0]:g}-{plan.grid_mps[-1]:g} m/s, not the "
                              f"profile's {low:g}-{high:g} m/s; plan it for these speeds (or give none)")


def speed_plan_for(model, speeds_mps, *, request: PlanRequest | None = None, **options) -> SpeedPlan:
    """The speed grid of a request covering ``speeds_mps`` (m/s): what `SetpointStream` reuses as ``speed_plan``.

    ``speeds_mps`` are nodes; a start or stop passes every speed below its top, so the range from 0
    to the highest speed is covered as an interval too.
    """
    request = PlanRequest.of(request, **options)
    speeds = np.asarray(speeds_mps, dtype=float).ravel()
    return plan_speed_grid(model, speeds, **request.grid_options(), intervals=[(0.0, float(speeds.max()))],
                           uses_arm=request.shoulder == "data")


def stride_frequency_hz(model, speed_mps: float, *, request: PlanRequest | None = None,
                        speed_plan: SpeedPlan | None = None, **options) -> float:
    """Stride frequency the planner uses at a constant speed.

    Parameters
    ----------
    model : GaitModel
    speed_mps : float
        Speed, m/s (>= 0).
    request, **options
        As `plan_trajectory` (only the fields of `GRID_OPTIONS` matter here).
    speed_plan : SpeedPlan, optional
        A speed grid of the request covering the speed (`speed_plan_for`), reused.

    Returns
    -------
    float
        Strides per second, Hz: half `GaitModel.params`' ``step_frequency_steps_per_s`` in a gait's
        domain (blended in the walk -> run band), ``f(v_lo) v / v_lo`` below the lowest speed.
    """
    if speed_plan is None:
        request = PlanRequest.of(request, **options)
        speed_plan = plan_speed_grid(model, [float(speed_mps)], **request.grid_options())
    else:
        _check_covers(speed_plan, np.array([float(speed_mps)]), [])
    return float(np.interp(speed_mps, speed_plan.grid_mps, speed_plan.stride_frequency_hz))


def plan_cycle(model, speed_mps: float, *, points: int = 101, request: PlanRequest | None = None,
               **options) -> Cycle:
    """One gait cycle at a constant speed, right leg (and the left shoulder, which follows the right hip).

    Parameters
    ----------
    model : GaitModel
    speed_mps : float
        Speed, m/s (> 0).
    points : int
        Samples over the cycle, 0 .. 100 % inclusive.
    request, **options
        As `plan_trajectory` (population, gait, height_cm, ...).

    Returns
    -------
    Cycle
        ``cycle_pct`` (% cycle), ``hip_deg``, ``knee_deg``, ``shoulder_deg`` (deg); ``plan`` as
        `plan_trajectory`'s (``gaits_used``, ``notes``, ...).
    """
    speed = check_positive(speed_mps, "speed", "m/s")
    request = PlanRequest.of(request, **options)
    period = 1.0 / stride_frequency_hz(model, speed, request=request)
    trajectory = plan_trajectory(model, speed, (points - 1) / period,
                                 duration_s=period * points / (points - 1), request=request)
    pct = trajectory.phase * 100.0
    pct[-1] = 100.0
    columns = {"cycle_pct": pct, "hip_deg": trajectory["hip_right_deg"],
               "knee_deg": trajectory["knee_right_deg"], "shoulder_deg": trajectory["shoulder_left_deg"]}
    return Cycle(columns, attrs={"plan": trajectory.plan})
