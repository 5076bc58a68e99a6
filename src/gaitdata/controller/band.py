"""The walk -> run band online: the read speed's slew (`BandSlew`), defined in `gaitdata.trajectory.band_slew`.

The rule lives in the planner's layer so that the planner's ``band_window="causal"`` reads the model at the very
read speed the controller does (one definition, two users); its docstring gives steps 1-4 and every constant.
"""

from __future__ import annotations

from ..trajectory.band_slew import (
    BAND_APPROACH_MPS,
    BAND_CATCH_UP_PER_S,
    BAND_EASE_SHARE,
    BAND_EDGE_SLOPE,
    BAND_RATE_CHANGE_MPS3,
    BAND_STOP_SHARE,
    PROFILE_STOP_SHARE,
    SNAP_MPS,
    BandSlew,
)

__all__ = ["BandSlew", "BAND_STOP_SHARE", "PROFILE_STOP_SHARE", "BAND_EASE_SHARE", "BAND_APPROACH_MPS",
           "BAND_RATE_CHANGE_MPS3", "BAND_CATCH_UP_PER_S", "BAND_EDGE_SLOPE", "SNAP_MPS"]
