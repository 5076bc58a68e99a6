"""gaitdata: gait parameters and joint trajectories for limb-moving pedestrian mannequins.

The runtime (this package; numpy only) reads the coefficient JSON and answers:

- `GaitModel` -- ``GaitModel.load().params(speed_mps, ...)`` gives named, unit-suffixed gait
  parameters (`GaitParameters`); ``.trajectory(...)`` plans joint setpoints;
- `plan_trajectory` (its options in one `PlanRequest`), `plan_cycle`, `ramp_profile`,
  `read_speed_profile`, `motor_requirements` (see `gaitdata.trajectory`);
- the exceptions in `gaitdata.errors`.

`gaitdata.pipeline` builds the JSON from ``data/raw`` (a source checkout and the ``pipeline``
extra); the runtime never imports it.
"""

from __future__ import annotations

import importlib

from ._version import __version__
from .errors import (
    CoefficientFileError,
    ExtrapolationWarning,
    GaitDataError,
    InputValueError,
    MotorLimitError,
    RawDataIntegrityError,
    SpeedDomainError,
)
from .model import GaitModel, GaitParameters

#: Names of the face that live in the planner, imported when first used (``import gaitdata`` and
#: ``GaitModel.load()`` need no planner: the command line's ``params`` stays fast).
_LAZY = {name: "trajectory" for name in ("PlanRequest", "SpeedProfile", "Trajectory", "motor_requirements",
                                         "plan_cycle", "plan_trajectory", "ramp_profile", "read_speed_profile")}
#: Sub-packages reachable as attributes of the face (``gaitdata.trajectory``) before they are imported.
_SUBMODULES = ("trajectory", "controller", "exports", "scenarios", "cli")

__all__ = [
    "GaitModel",
    "GaitParameters",
    "plan_trajectory",
    "PlanRequest",
    "Trajectory",
    "SpeedProfile",
    "plan_cycle",
    "ramp_profile",
    "read_speed_profile",
    "motor_requirements",
    "GaitDataError",
    "InputValueError",
    "SpeedDomainError",
    "CoefficientFileError",
    "RawDataIntegrityError",
    "MotorLimitError",
    "ExtrapolationWarning",
    "__version__",
]


def __getattr__(name: str) -> object:
    """The planner's names and the sub-packages, imported on first use (PEP 562)."""
    if name in _LAZY:
        value = getattr(importlib.import_module(f"{__name__}.{_LAZY[name]}"), name)
    elif name in _SUBMODULES:
        value = importlib.import_module(f"{__name__}.{name}")
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY) | set(_SUBMODULES))
