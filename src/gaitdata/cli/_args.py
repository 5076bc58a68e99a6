"""Options shared by several sub-commands, and turning their text into checked numbers."""

from __future__ import annotations

import argparse
from pathlib import Path

from .._checks import check_positive, to_number
from ..parameters import GAIT_CHOICES, KMH_PER_MPS, POPULATIONS

__all__ = ["add_speed", "add_body_size", "add_size", "add_coefficient_file", "add_extrapolate", "add_run_length",
           "add_shoulder_rule", "add_band_window", "add_shapes", "speed_from_args", "number", "real_number",
           "load_model", "plan_request", "body_size", "run_length"]

#: `PlanRequest` fields that every command with `add_body_size` has, and those some commands add
#: (taken when the command has them and they were given).
_BODY_FIELDS = ("population", "gait", "height_cm", "leg_length_m", "model_set", "extrapolate")
_OPTIONAL_FIELDS = ("shoulder_factor", "shoulder", "method", "shapes", "band_window")


def add_speed(parser: argparse.ArgumentParser, *, required: bool = True, standing: bool = False):
    """Add ``--speed`` (m/s) and ``--speed-kmh``; return the mutually exclusive group (to add more)."""
    speed = parser.add_mutually_exclusive_group(required=required)
    zero = " (0 stands)" if standing else ""
    speed.add_argument("--speed", metavar="V", help=f"speed in m/s{zero}")
    speed.add_argument("--speed-kmh", metavar="K", help=f"speed in km/h{zero}")
    return speed


def add_body_size(parser: argparse.ArgumentParser) -> None:
    """Add population, body size, gait, model set, coefficient file and ``--extrapolate``."""
    parser.add_argument("--population", choices=POPULATIONS, default="adult")
    add_size(parser)
    parser.add_argument("--gait", choices=GAIT_CHOICES, default="auto")
    parser.add_argument("--model-set", "--model", dest="model_set", choices=("refit", "yi2013"), default="refit",
                        help="refit (default: this package's fits) or yi2013 (the paper as published); "
                             "--model is the old spelling")
    add_coefficient_file(parser)
    add_extrapolate(parser)


def add_size(parser: argparse.ArgumentParser, *, instead: str = "") -> None:
    """Add ``--height-cm H`` | ``--leg-length-m L`` (one or the other); ``instead`` ends their help."""
    size = parser.add_mutually_exclusive_group()
    size.add_argument("--height-cm", type=real_number, metavar="H",
                      help="body height in cm (scales by dynamic similarity)" + instead)
    size.add_argument("--leg-length-m", type=real_number, metavar="L", help="leg length in m" + instead)


def add_coefficient_file(parser: argparse.ArgumentParser) -> None:
    """Add ``--coefficients PATH`` and ``--allow-unreleased-values`` (what `load_model` reads)."""
    parser.add_argument("--coefficients", type=Path, metavar="PATH",
                        help="coefficient JSON to read (default: the packaged file)")
    parser.add_argument("--allow-unreleased-values", action="store_true",
                        help="read a coefficient file whose values are not those of a known release "
                             "(a local refit); every output then says so")


def add_extrapolate(parser: argparse.ArgumentParser) -> None:
    """Add ``--extrapolate``."""
    parser.add_argument("--extrapolate", action="store_true",
                        help="evaluate outside the data's speed domain, with a warning")


def add_run_length(parser: argparse.ArgumentParser, *, steady: bool = False) -> None:
    """Add ``--duration S`` (the whole run, s); with ``steady``, or ``--steady-m D`` (the steady part, m).

    Without ``steady`` the duration is the length of what is planned (a profile's default: its
    last time). With it (a scenario: standing, start, steady part, stop, standing), ``--duration``
    is the whole run and the steady part is what is left of it, ``--steady-m`` the steady part's
    distance at the speed; the two exclude each other.
    """
    if not steady:
        parser.add_argument("--duration", metavar="S", help="length in s (default for a profile: its last time)")
        return
    length = parser.add_mutually_exclusive_group()
    length.add_argument("--steady-m", metavar="D",
                        help="the steady part: D m at the speed (instead of the preset's; standing, start and stop "
                             "stay the preset's)")
    length.add_argument("--duration", metavar="S",
                        help="the whole run: S s from the first sample to the last; the steady part (the standing "
                             "time of a stationary preset) is what the preset's standing, start and stop leave")


def body_size(args) -> dict:
    """``height_cm`` and ``leg_length_m`` as given (None where not), for `add_size`'s options."""
    return {"height_cm": getattr(args, "height_cm", None), "leg_length_m": getattr(args, "leg_length_m", None)}


def run_length(args) -> dict:
    """``steady_m`` and ``duration_s`` checked (> 0; None where not given), for `add_run_length`'s options."""
    steady, duration = getattr(args, "steady_m", None), getattr(args, "duration", None)
    return {"steady_m": None if steady is None else number(steady, "--steady-m", "m"),
            "duration_s": None if duration is None else number(duration, "--duration", "s")}


def add_shoulder_rule(parser: argparse.ArgumentParser, *, default: str | None = "data", extra: str = "") -> None:
    """Add ``--shoulder data|paper``: the measured arm swing (default) or the paper's proposal."""
    from ..trajectory.arm import SHOULDER_RULES

    parser.add_argument("--shoulder", choices=SHOULDER_RULES, default=default,
                        help="data: the measured arm swing of the coefficient file (offset + gain x opposite hip "
                             "at t - lag; --shoulder-factor scales it about its cycle mean); paper: Yi et al. "
                             "2013's proposal, --shoulder-factor x opposite hip (default " + (default or extra)
                             + "; a model set without arm data uses paper, with a note)")


def add_band_window(parser: argparse.ArgumentParser) -> None:
    """Add ``--band-window centred|causal``: how a fast crossing of the walk -> run band changes style."""
    from ..trajectory.band_slew import BAND_WINDOWS  # here: `gaitdata params` imports no planner

    parser.add_argument("--band-window", choices=tuple(BAND_WINDOWS), default="centred",
                        help="centred (default): the change of style spread over a stride centred on the crossing "
                             "(looks half a stride ahead); causal: what GaitController does online (its band slew "
                             "and stride rule), so the file is the controller's motion fed these speeds unfiltered")


def add_shapes(parser: argparse.ArgumentParser) -> None:
    """Add ``--shapes exact|grid``: the shapes evaluated at every sample, or read from grids (`shape_grid`)."""
    from ..trajectory.shape_grid import SHAPES, TOLERANCE_DEG  # here: `gaitdata params` imports no planner

    parser.add_argument("--shapes", choices=SHAPES, default=None,
                        help="exact: the shapes evaluated at every sample's speed (default); grid: read from (speed, "
                             f"phase) grids sampled once, within {TOLERANCE_DEG:g} deg of exact, faster for a "
                             "changing speed (template method only; the file's metadata says which)")


def real_number(text: str) -> float:
    """An option's text as a float, refusing what a person never means as a number (``1_80``, ``True``).

    Python's ``float`` reads ``1_80`` as 180; argparse reports the ValueError in one line.
    """
    return to_number(text, "value", "")


real_number.__name__ = "number"  # argparse names the type in its message: "invalid number value: '1_80'"


def number(text, name: str, unit: str, *, allow_zero: bool = False) -> float:
    """A finite number > 0 (>= 0 with ``allow_zero``) from an option's text."""
    return check_positive(text, name, unit, allow_zero=allow_zero)


def speed_from_args(args, *, allow_zero: bool = False) -> float:
    """Speed in m/s from ``--speed`` or ``--speed-kmh``."""
    if args.speed is not None:
        return number(args.speed, "speed", "m/s", allow_zero=allow_zero)
    return number(args.speed_kmh, "speed", "km/h", allow_zero=allow_zero) / KMH_PER_MPS


def load_model(args):
    """The `GaitModel` the options name; a note on stderr when its values are not a release's."""
    from ..model import GaitModel
    from ._warnings import say

    model = GaitModel.load(args.coefficients, allow_unreleased_values=args.allow_unreleased_values)
    if model.values_note:
        say(f"coefficient file {args.coefficients}: {model.values_note}")
    return model


def plan_request(args, **fields):
    """The command's `PlanRequest`: the body-size options, the shoulder and method options it has, then ``fields``.

    The one place the command line turns its arguments into plan options; ``fields`` (checked
    values, e.g. ``shoulder_factor``) replace what the arguments say.
    """
    from ..trajectory.request import PlanRequest  # the planner's package: not for the commands that need none

    given = {name: getattr(args, name) for name in _BODY_FIELDS if hasattr(args, name)}
    given.update({name: getattr(args, name) for name in _OPTIONAL_FIELDS if getattr(args, name, None) is not None})
    return PlanRequest.of(**dict(given, **fields))
