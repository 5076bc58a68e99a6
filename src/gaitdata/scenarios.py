"""Scenario presets: the Euro NCAP and FMVSS No. 127 pedestrian-target tests, ready to run.

The numbers come from the packaged presets' data file (``gaitdata-scenarios.json``, written by
``gaitdata export`` from ``data/raw/protocols``; see its data card): target class and height,
speed, the distance within which the speed is reached, the speed tolerance, the start offset, and
whether legs and arms move, each with the quotes it was read in. What the protocols do not fix,
gaitdata chooses here, and every preset's notes say so:

- **steady phase**: crossing scenarios walk the start offset (to the vehicle path's centre) and
  `CROSSING_MARGIN_M` beyond at the speed, counted from the end of the start; along-path
  scenarios hold the speed `LONGITUDINAL_STEADY_S`; the stationary one stands `STATIONARY_S`;
- **start** from standing: the S-curve covering exactly the protocol's distance (Euro NCAP's
  nominal distance; the gentlest start FMVSS's "within 1.5 m" allows);
- **stop**: the S-curve over the same distance (no protocol fixes the stop; FMVSS: "leg
  articulation ... stops when the apparatus stops", which the standing rule gives);
- **standing** `STAND_BEFORE_S` before moving and `STAND_AFTER_S` after the stop;
- **size**: Euro NCAP targets use the heights of the public implementation's catalog (bounding
  boxes, labelled as such); the FMVSS mannequins' sizes (49 CFR 596) were not read, so FMVSS
  presets use the same targets (the Euro NCAP implementation's height for the class), labelled
  as gaitdata's choice; so do the Euro NCAP reverse presets (CPRA/Cm, CPRA/Cs), whose protocol
  was not read;
- **arms**: still where the rule says they do not move (FMVSS: hanging at 0 deg, the paper's
  rule with factor 0, ``shoulder="paper"``); otherwise the measured arm swing, as `plan_trajectory`
  plans it by default (``shoulder="data"``);
- **gait** (`preset_gait`): by the Froude number ``Fr = v^2 / (g L)`` of the target at the
  preset's speed (L by the model's leg-length rule for the target's height): adults of every
  size switch from walking to running at about ``Fr = 0.5`` (`WALK_RUN_FROUDE`), so a preset at
  or above it runs (``gait="run"``: the 8 km/h adult presets, Fr about 0.6 for a 1.80 m adult,
  which Euro NCAP calls "running"), one below it walks (the model's ``gait="auto"``; Euro NCAP's
  "running" child at 5 km/h has Fr about 0.38: the preset walks and says so). A run starts and
  stops by walking below the running data (`gaitdata.trajectory.planner.WALK_INTO_RUN_RULE`).
  The notes give the Froude number, the rule and the protocol's word.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

from . import document as _document
from ._checks import check_positive
from .errors import CoefficientFileError, InputValueError
from .parameters import KMH_PER_MPS
from .scaling import G_MPS2
from .scenario_checks import check_run
from .trajectory.body import body_height_m
from .trajectory.evaluate import plan_trajectory
from .trajectory.request import PlanRequest
from .trajectory.scurves import motion_profile
from .trajectory.sizing import SIZING_RATE_HZ, motor_sizing
from .trajectory.stop import safe_stop_at

__all__ = ["SCENARIOS_FILENAME", "SCENARIOS_FORMAT", "STAND_BEFORE_S", "STAND_AFTER_S", "CROSSING_MARGIN_M",
           "LONGITUDINAL_STEADY_S", "STATIONARY_S", "WALK_RUN_FROUDE", "WALK_RUN_FROUDE_SOURCE", "Preset",
           "ScenarioRun",
           "default_path", "read_scenarios", "presets", "get_preset", "froude_number", "preset_gait", "gait_note",
           "steady_parameters",
           "run_preset", "check_run", "scenario_report"]

SCENARIOS_FILENAME = "gaitdata-scenarios.json"
SCENARIOS_FORMAT = "gaitdata-scenarios"
_MAX_FILE_BYTES = 2 * 1024 * 1024
#: gaitdata's choices for what the protocols leave open (see the module docstring), s and m.
STAND_BEFORE_S = 0.5
STAND_AFTER_S = 0.5
CROSSING_MARGIN_M = 2.0
LONGITUDINAL_STEADY_S = 10.0
STATIONARY_S = 5.0
#: Froude number v^2 / (g L) of the preferred walk -> run transition (`WALK_RUN_FROUDE_SOURCE`).
WALK_RUN_FROUDE = 0.5
WALK_RUN_FROUDE_SOURCE = (
    "Kram R, Domingo A, Ferris DP (1997) Effect of reduced gravity on the preferred walk-run transition speed. "
    "J Exp Biol 200:821-826, abstract: \"humans and other bipeds with different leg lengths all choose to switch "
    "from a walk to a run at different absolute speeds but at approximately the same Froude number (0.5)\" (read "
    "in the NASA Technical Reports Server record 20040173033 and PubMed 9076966); Carr & McGee 2009 (PMC2719915): "
    "\"Human unsuited Fr* is relatively constant (~0.5)\""
)
_REQUIRED = ("scenario_id", "protocol_code", "alias", "protocol", "layout", "target_class", "target_name",
             "target_height_m", "speed_kmh", "speed_mps", "acceleration_distance_m",
             "acceleration_distance_meaning", "speed_tolerance_kmh", "start_lateral_distance_m", "legs_articulate",
             "arms_move", "arms_rule", "legs_rule", "protocol_gait_word", "caveat", "sources")


def default_path() -> Path:
    """The presets' data file shipped beside the coefficient JSON (the wheel's, else the checkout's)."""
    return _document.default_path().with_name(SCENARIOS_FILENAME)


def read_scenarios(path=None) -> dict:
    """Read and check the presets' data file (format, content hash, fields).

    Raises
    ------
    CoefficientFileError
        Missing, unreadable, too large, not this format, edited (hash), or a scenario without a field.
    """
    path = Path(path) if path is not None else default_path()
    try:
        if path.stat().st_size > _MAX_FILE_BYTES:
            raise CoefficientFileError(f"presets file {path} is larger than {_MAX_FILE_BYTES} bytes")
        text = path.read_bytes().decode("utf-8")
        data = json.loads(text, parse_constant=_refuse_constant)
    except (OSError, UnicodeDecodeError, ValueError, RecursionError) as exc:
        raise CoefficientFileError(f"presets file {path} cannot be read: {str(exc).splitlines()[0]}") from None
    if not isinstance(data, dict) or data.get("format") != SCENARIOS_FORMAT:
        raise CoefficientFileError(f"presets file {path} is not a {SCENARIOS_FORMAT!r} file")
    body = {key: value for key, value in data.items() if key != "content_sha256"}
    if hashlib.sha256(_document.canonical_bytes(body)).hexdigest() != data.get("content_sha256"):
        raise CoefficientFileError(f"presets file {path}: content_sha256 does not match its content "
                                   "(edited by hand? re-export with gaitdata export)")
    for row in data.get("scenarios", []):
        missing = [name for name in _REQUIRED if name not in row]
        if missing:
            raise CoefficientFileError(f"presets file {path}: scenario {row.get('scenario_id')!r} lacks {missing}")
    return data


def _refuse_constant(name: str):
    raise ValueError(f"the number {name} is not allowed")


@dataclass(frozen=True)
class Preset:
    """One test scenario, ready to plan (see the module docstring for gaitdata's choices).

    Attributes
    ----------
    name : str
        The scenario id (``"euroncap-cpna"``); `aliases` are its protocol code and other names.
    protocol, protocol_code, layout, target_class, target_name : str
    height_m : float
        Target height, m; `height_source` says where it comes from.
    speed_mps, speed_tolerance_mps : float
        Speed and the protocol's tolerance, m/s.
    acceleration_distance_m : float or None
        Reach the speed within this distance, m (None: stationary).
    steady_s : float
        Length of the steady phase, s (`steady_rule` says how it was chosen).
    stop_distance_m : float or None
        The stop's distance, m (gaitdata's choice).
    shoulder_factor : float
        0 (arms still at 0 deg) or 1 (the measured arm swing).
    notes : tuple of str
        What a user must be told (sources, choices, caveats).
    record : dict
        The data file's row (values with their ``sources``).
    leg_length_m : float or None
        A leg length given instead of the height (`resized`), m; the plan scales by it, and
        `height_m` is the height the model's rule gives it. None: the height decides.
    """

    name: str
    aliases: tuple
    protocol: str
    protocol_code: str
    layout: str
    target_class: str
    target_name: str
    height_m: float
    height_source: str
    speed_mps: float
    speed_tolerance_mps: float
    acceleration_distance_m: float | None
    steady_s: float
    steady_rule: str
    stop_distance_m: float | None
    shoulder_factor: float
    protocol_gait_word: str
    notes: tuple
    record: dict = field(repr=False, compare=False)
    leg_length_m: float | None = None

    @property
    def speed_kmh(self) -> float:
        """Speed, km/h."""
        return self.speed_mps * KMH_PER_MPS

    @property
    def moving(self) -> bool:
        """Whether the target moves (False for the stationary test)."""
        return self.speed_mps > 0

    @property
    def duration_s(self) -> float:
        """Whole run, s: standing, start, steady phase, stop, standing."""
        return self.profile()[1]["duration_s"]

    def profile(self):
        """(SpeedProfile, phases): the preset's speed against time (`motion_profile`) and its phases."""
        if not self.moving:
            from .trajectory.profiles import as_speed_profile

            return as_speed_profile(([0.0, self.steady_s], [0.0, 0.0])), {
                "start_s": None, "steady_s": (0.0, self.steady_s), "stop_s": None, "duration_s": self.steady_s}
        start_s = 2.0 * self.acceleration_distance_m / self.speed_mps
        stop_s = 2.0 * self.stop_distance_m / self.speed_mps
        total = STAND_BEFORE_S + start_s + self.steady_s + stop_s + STAND_AFTER_S
        profile, phases = motion_profile(self.speed_mps, duration_s=total,
                                         start_distance_m=self.acceleration_distance_m,
                                         stop_distance_m=self.stop_distance_m, stand_before_s=STAND_BEFORE_S,
                                         stand_after_s=STAND_AFTER_S)
        return profile, dict(phases, duration_s=total)

    def plan_request(self, *, gait: str | None = None, model=None, request: PlanRequest | None = None,
                     **options) -> PlanRequest:
        """The `PlanRequest` of the preset: its population, height, gait, shoulder rule and factor.

        ``gait``: an explicit gait; else, given the ``model``, the preset's own (`preset_gait`), else
        ``"auto"``. Arms still: the paper's rule with factor 0 (0 deg throughout; the measured arm's
        factor scales about its cycle mean, which follows the speed). The preset's fields replace
        those of ``request``; ``options`` (`PlanRequest` fields) replace the preset's.
        """
        return PlanRequest.of(PlanRequest.of(request, **self.plan_options(gait=gait, model=model)), **options)

    def plan_options(self, *, gait: str | None = None, model=None) -> dict:
        """`plan_request`'s preset fields as keywords: population, body size, gait, shoulder rule and factor."""
        if gait is None and model is not None:
            gait = preset_gait(model, self)
        return dict(self.size_options(), population=self.target_class, gait=gait or "auto",
                    shoulder_factor=self.shoulder_factor, shoulder="paper" if self.shoulder_factor == 0 else "data")

    def size_options(self) -> dict:
        """The body size the preset plans: ``height_cm`` and ``leg_length_m`` (one of them None)."""
        if self.leg_length_m is not None:
            return {"height_cm": None, "leg_length_m": self.leg_length_m}
        return {"height_cm": self.height_m * 100.0, "leg_length_m": None}

    def resized(self, model, *, height_cm: float | None = None, leg_length_m: float | None = None) -> Preset:
        """The preset for another body: a height (cm), or a leg length (m); the notes say so.

        With a leg length the plan scales by it and `height_m` (the OSI skeleton's, the notes') is
        the height the model's leg-length rule gives it (`height_for_leg_length_m`, labelled derived).
        The population stays the preset's. Neither given: the preset itself.

        Raises
        ------
        InputValueError
            Both given, or a size the model does not take (its message).
        """
        if height_cm is None and leg_length_m is None:
            return self
        if height_cm is not None and leg_length_m is not None:
            raise InputValueError("give either height_cm or leg_length_m, not both")
        height_m, how = body_height_m(model, population=self.target_class, height_cm=height_cm,
                                      leg_length_m=leg_length_m)
        given = f"{how} (--height-cm)" if height_cm is not None else f"{how} (--leg-length-m)"
        source = (f"{given}: the run's choice instead of the preset's {self.height_m:g} m "
                  f"(the preset's target: {self.height_source}); population {self.target_class} as the preset's")
        return dataclasses.replace(self, height_m=height_m, height_source=source, leg_length_m=leg_length_m,
                                   notes=_renoted(self.notes, self.height_source, source))

    def with_length(self, *, steady_m: float | None = None, duration_s: float | None = None) -> Preset:
        """The preset with another steady part: ``steady_m`` m at the speed, or a whole run of ``duration_s`` s.

        ``duration_s`` is the whole run (first sample to last): the steady part is what the
        preset's standing, start and stop leave of it (a stationary preset stands it all). The
        start, the stop and the standing before and after stay the preset's; the notes say what
        changed. Neither given: the preset itself.

        Raises
        ------
        InputValueError
            Both given; ``steady_m`` for the stationary preset (it has no speed to hold); a duration
            not longer than the preset's standing, start and stop; a value not > 0.
        """
        if steady_m is None and duration_s is None:
            return self
        if steady_m is not None and duration_s is not None:
            raise InputValueError("give either --steady-m (the steady part, m) or --duration (the whole run, s), "
                                  "not both")
        if steady_m is not None:
            steady_m = check_positive(steady_m, "--steady-m", "m")
            if not self.moving:
                raise InputValueError(f"--steady-m {steady_m:g}: preset {self.name} stands (no speed to hold); "
                                      "give --duration S for its standing time")
            steady_s = steady_m / self.speed_mps
            rule = (f"{steady_m:g} m at the speed ({steady_s:.3g} s): --steady-m, the run's choice instead of the "
                    f"preset's {self.steady_s:.3g} s")
        else:
            duration_s = check_positive(duration_s, "--duration", "s")
            fixed = self.duration_s - self.steady_s
            steady_s = duration_s - fixed
            if steady_s <= 0:
                raise InputValueError(f"--duration {duration_s:g} s: preset {self.name}'s standing, start and stop "
                                      f"take {fixed:.4g} s; give more, or --steady-m D")
            rule = (f"{steady_s:.4g} s (--duration {duration_s:g} s for the whole run, less {fixed:.4g} s of "
                    f"standing, start and stop): the run's choice instead of the preset's {self.steady_s:.3g} s")
        return dataclasses.replace(self, steady_s=steady_s, steady_rule=rule,
                                   notes=_renoted(self.notes, self.steady_rule, rule))


def _renoted(notes: tuple, old: str, new: str) -> tuple:
    """``notes`` with the text ``old`` replaced by ``new`` where a note says it; else with ``new`` added."""
    if not any(old in note for note in notes):
        return tuple(notes) + (new,)
    return tuple(note.replace(old, new) for note in notes)


def presets(path=None) -> list[Preset]:
    """Every preset of the data file, in its order."""
    data = read_scenarios(path)
    rows = data["scenarios"]
    return [_preset(row, rows) for row in rows]


def get_preset(name: str, path=None) -> Preset:
    """A preset by its id, protocol code or alias (case-insensitive), e.g. ``"CPNC"``.

    Raises
    ------
    InputValueError
        No preset has that name; the message lists them.
    """
    if not isinstance(name, str) or not name.strip():
        raise InputValueError(f"scenario name must be a non-empty string, got {name!r}")
    wanted = name.strip().casefold()
    known = presets(path)
    for preset in known:
        if wanted in {preset.name.casefold(), *(a.casefold() for a in preset.aliases)}:
            return preset
    raise InputValueError(f"unknown scenario {name!r}; valid: " + ", ".join(
        f"{p.name} ({'/'.join(p.aliases)})" if p.aliases else p.name for p in known))


def _height(row: dict, rows: list) -> tuple[float, str]:
    """The target height (m) and where it comes from."""
    if row["target_height_m"] is not None:
        return float(row["target_height_m"]), (
            f"{row['target_height_m']:g} m: the bounding-box height of the public implementation's catalog "
            f"({row['target_name']}), not the protocol text; a bounding box is not necessarily the dummy's stature")
    same = [r for r in rows if r["target_class"] == row["target_class"] and r["target_height_m"] is not None]
    if not same:
        raise CoefficientFileError(f"scenario {row['scenario_id']}: no target height, and none for a "
                                   f"{row['target_class']} elsewhere in the file")
    height = float(same[0]["target_height_m"])
    why = "the mannequin sizes of 49 CFR 596 were not read" if row["protocol"].startswith("FMVSS") else \
        "no target height was read for this scenario"
    return height, f"{height:g} m: gaitdata's choice, the same target as {same[0]['scenario_id']} ({why})"


def _steady(row: dict) -> tuple[float, str]:
    """The steady phase (s) and the rule that gave it."""
    speed = float(row["speed_mps"])
    if speed == 0:
        return STATIONARY_S, f"standing {STATIONARY_S:g} s (gaitdata's choice; the test fixes no duration)"
    if row["layout"] == "crossing" and row["start_lateral_distance_m"] is not None:
        distance = float(row["start_lateral_distance_m"]) - float(row["acceleration_distance_m"]) + CROSSING_MARGIN_M
        return distance / speed, (
            f"{distance:g} m at the speed ({distance / speed:.3g} s): the start offset "
            f"{row['start_lateral_distance_m']:g} m to the vehicle path's centre, less the start's "
            f"{row['acceleration_distance_m']:g} m, plus {CROSSING_MARGIN_M:g} m beyond (gaitdata's choice)")
    return LONGITUDINAL_STEADY_S, f"{LONGITUDINAL_STEADY_S:g} s at the speed (gaitdata's choice)"


def _preset(row: dict, rows: list) -> Preset:
    height, height_source = _height(row, rows)
    steady_s, steady_rule = _steady(row)
    speed = float(row["speed_mps"])
    distance = row["acceleration_distance_m"]
    arms_still = row["arms_move"] is False
    side = f" from the {row['start_side']}" if row["start_side"] else ""
    notes = [f"{row['protocol']} ({row['protocol_version']}), {row['protocol_code']}: "
             f"{row['target_name'] or 'target not read'}, "
             f"{row['target_class']}, {row['layout']}{side}"]
    notes.append(f"target height {height_source}")
    if speed > 0:
        meaning = "within" if row["acceleration_distance_meaning"] == "maximum" else "over the nominal"
        tolerance = "no tolerance read" if row["speed_tolerance_kmh"] is None else \
            f"tolerance {row['speed_tolerance_kmh']:g} km/h"
        notes.append(
            f"speed {row['speed_kmh']:g} km/h ({speed:.4g} m/s), held exactly in the steady phase ({tolerance}); "
            f"from standing to the speed {meaning} {distance:g} m: an "
            f"S-curve over exactly {distance:g} m, peak acceleration {0.75 * speed ** 2 / distance:.3g} m/s^2")
        notes.append(f"steady phase {steady_rule}")
        notes.append(f"stop: an S-curve over {distance:g} m (gaitdata's choice; the protocols fix no stop); "
                     f"standing {STAND_BEFORE_S:g} s before the start and {STAND_AFTER_S:g} s after the stop, legs "
                     "still whenever the target stands")
    else:
        notes.append(f"stationary: the target stands, legs still ({row['legs_rule']}); {steady_rule}")
    notes.append("arms still (" + row["arms_rule"] + ")" if arms_still else
                 "arms swing as measured (gaitdata's arm model from Schreiber 2019 walking and Hamner 2013 "
                 "running; the protocol read says nothing of arms)")
    if row["caveat"]:
        notes.append(f"caveat: {row['caveat']}")
    aliases = tuple(a for a in (row["protocol_code"], row["alias"]) if a)
    return Preset(row["scenario_id"], aliases, row["protocol"], row["protocol_code"], row["layout"],
                  row["target_class"], row["target_name"], height, height_source, speed,
                  (row["speed_tolerance_kmh"] or 0.0) / KMH_PER_MPS, distance, steady_s, steady_rule,
                  distance if speed > 0 else None, 0.0 if arms_still else 1.0, row["protocol_gait_word"],
                  tuple(notes), row)


def froude_number(model, preset: Preset) -> tuple[float, float]:
    """(Froude number v^2 / (g L), leg length L in m) of the preset's target at its speed (L by the model's rule)."""
    leg = model.leg_length_m(population=preset.target_class, gait="walk", **preset.size_options())
    return preset.speed_mps ** 2 / (G_MPS2 * leg), leg


def preset_gait(model, preset: Preset) -> str:
    """The preset's gait: ``"run"`` at or above the walk -> run Froude number (`WALK_RUN_FROUDE`), else ``"auto"``.

    ``"auto"`` walks at these speeds (the model's choice); a preset runs only if the model has a
    running model for the target.
    """
    if not preset.moving or "run" not in model.gaits(population=preset.target_class):
        return "auto"
    froude, _ = froude_number(model, preset)
    return "run" if froude >= WALK_RUN_FROUDE else "auto"


def gait_note(model, preset: Preset, *, gait: str | None = None) -> str | None:
    """How the preset's gait is decided (Froude number, rule, the protocol's word), and any explicit choice.

    E.g. Euro NCAP calls its child target "running" at 5 km/h; a 1.154 m child at that speed has a
    Froude number below the walk -> run transition at 0.5 (`froude_number`): the preset walks.
    """
    if not preset.moving:
        return None
    froude, leg = froude_number(model, preset)
    own = preset_gait(model, preset)
    runs = own == "run"
    where = (f"a {preset.height_m:g} m {preset.target_class} at {preset.speed_kmh:g} km/h has Froude number "
             f"v^2 / (g L) = {froude:.2f} (dimensionless speed {math.sqrt(froude):.2f}, leg length {leg:.3f} m), "
             f"{'at or above' if runs else 'below'} the walk -> run transition of people at Fr = "
             f"{WALK_RUN_FROUDE:g} (Kram et al. 1997): the preset {'runs' if runs else 'walks'}")
    word = preset.protocol_gait_word
    if word:
        agrees = (word == "running") == runs
        where += f"; the protocol says '{word}'" + ("" if agrees else f", the data say {'run' if runs else 'walk'}")
        if not agrees and not runs:
            where += _explicit_run_note(model, preset)
    if gait is not None and gait != ("run" if runs else "walk"):
        where += f"; gait {gait}: an explicit choice against the preset's, labelled as such"
    return where


def _explicit_run_note(model, preset: Preset) -> str:
    """What an explicit run of a walking preset does: a labelled choice, or refused below the running data."""
    if "run" not in model.gaits(population=preset.target_class):
        return "; there is no running model for this target"
    leg = model.leg_length_m(population=preset.target_class, gait="run", **preset.size_options())
    run_lo, _ = model.speed_domain_mps(population=preset.target_class, gait="run", leg_length_m=leg)
    if preset.speed_mps < run_lo:
        return (f"; an explicit run (gait='run', --gait run) is refused: the running data start at {run_lo:.2f} m/s "
                f"({run_lo * KMH_PER_MPS:.1f} km/h) for this size")
    return "; a run is an explicit, labelled choice (gait='run', --gait run)"


def steady_parameters(model, preset: Preset, *, gait: str | None = None):
    """`GaitModel.params` of the preset's steady phase: its speed, target and gait (the motion planned there).

    With the preset's gait (`preset_gait`) or an explicit one; inside the walk -> run band of
    ``"auto"`` the values are the planner's blend (``gait`` ``"walk+run"``, ``run_weight``).
    None for the stationary preset.
    """
    if not preset.moving:
        return None
    options = preset.plan_options(gait=gait, model=model)
    return model.params(preset.speed_mps, population=options["population"], height_cm=options["height_cm"],
                        leg_length_m=options["leg_length_m"], gait=options["gait"])


@dataclass
class ScenarioRun:
    """A planned preset: the setpoints and what to tell the user."""

    preset: Preset
    trajectory: object
    profile: object
    phases: dict
    notes: list
    stop: object = None


def run_preset(model, name, *, rate_hz: float = 1000.0, gait: str | None = None, safe_stop_at_s: float | None = None,
               steady_m: float | None = None, duration_s: float | None = None, request: PlanRequest | None = None,
               **options) -> ScenarioRun:
    """Plan a preset (by name or `Preset`) at ``rate_hz``.

    Parameters
    ----------
    model : GaitModel
    name : str or Preset
    rate_hz : float
        Setpoint rate, Hz.
    gait : {"walk", "run"}, optional
        An explicit gait instead of the preset's (`preset_gait`; labelled in the notes).
    steady_m, duration_s : float, optional
        The steady part's distance (m) or the whole run's length (s) instead of the preset's
        (`Preset.with_length`).
    request, **options
        As `plan_trajectory` (e.g. ``extrapolate``, ``lead``, ``amplitude_factor`` from
        `fit_to_limits`); the preset sets population, height, gait and shoulder (`Preset.plan_request`),
        keywords replace them; ``height_cm`` or ``leg_length_m`` resize the preset (`Preset.resized`).
    safe_stop_at_s : float, optional
        Command a safe stop (`safe_stop_at`) at this time instead of the preset's stop.

    Returns
    -------
    ScenarioRun
    """
    preset = name if isinstance(name, Preset) else get_preset(name)
    preset = preset.with_length(steady_m=steady_m, duration_s=duration_s).resized(
        model, height_cm=options.pop("height_cm", None), leg_length_m=options.pop("leg_length_m", None))
    profile, phases = preset.profile()
    plan = preset.plan_request(gait=gait, model=model, request=request, **options)
    notes = list(preset.notes)
    note = gait_note(model, preset, gait=gait)
    if note:
        notes.append(note)
    stop = None
    if safe_stop_at_s is not None:
        stop = safe_stop_at(model, profile, safe_stop_at_s, rate_hz, request=plan)
        trajectory, profile = stop.trajectory, stop.profile
        notes.append(stop.note)
    else:
        trajectory = plan_trajectory(model, profile, rate_hz, duration_s=phases["duration_s"], request=plan)
    notes += list(trajectory.notes) + list(trajectory.plan.get("motion_notes", []))
    return ScenarioRun(preset, trajectory, profile, phases, notes, stop)


def scenario_report(model, name, *, rate_hz: float = 200.0, sizing_rate_hz: float = SIZING_RATE_HZ) -> dict:
    """What a report page shows of one preset: profile, joint angles, motor figures, notes, checks.

    Parameters
    ----------
    model : GaitModel
    name : str or Preset
    rate_hz : float
        Rate of the angles and profile returned (for plotting), Hz.
    sizing_rate_hz : float
        Rate of the motor sizing, Hz.

    Returns
    -------
    dict
        ``preset`` (`Preset`), ``notes`` (list of str), ``phases`` (s), ``trajectory``
        (`Trajectory` at ``rate_hz``: ``time_s``, ``speed_mps`` and the angle columns),
        ``sizing`` (`MotorSizing`: per joint and phase, ``sizing.table.to_frame()``), ``checks``
        (`check_run`).
    """
    run = run_preset(model, name, rate_hz=rate_hz)
    preset = run.preset
    sizing = motor_sizing(model, run.profile, duration_s=run.phases["duration_s"], rate_hz=sizing_rate_hz,
                          request=preset.plan_request(model=model))
    return {"preset": preset, "notes": run.notes, "phases": run.phases, "trajectory": run.trajectory,
            "sizing": sizing, "checks": check_run(run)}
