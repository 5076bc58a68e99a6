"""The old name of `gaitdata.trajectory.layout` (a `SpeedPlan` laid out for the kernels), for old imports."""

from .layout import *  # noqa: F401,F403
from .layout import __all__  # noqa: F401
