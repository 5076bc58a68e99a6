"""Follow the carrier: a real-time gait controller for a mannequin's motors.

On the test track the legs must be "synchronized to the forward motion of the mannequin"
(49 CFR 596.7(c)(1)): they follow the carrier's measured speed or distance, tick by tick, not a
speed profile written in advance. `GaitController` does that from the same planner as
`plan_trajectory`, sampled once into a `LookupTable` (speed x gait phase), which the exports
(`gaitdata.exports`) also write for embedded controllers; `CompactTable` holds the same planner
in about 10 KB (harmonics in phase, cubic in speed; within 0.1 deg) for the C controller, and
drives `GaitController(table=...)` as well.

>>> from gaitdata import GaitModel
>>> from gaitdata.controller import GaitController
>>> controller = GaitController(GaitModel.load(), population="adult", height_cm=175)
>>> for tick in range(2000):                   # 2 s at 1 kHz: the carrier reaches 5 km/h in 1 s
...     setpoints = controller.update(0.001, speed_mps=1.39 * min(tick / 1000, 1.0))
>>> round(setpoints.speed_mps, 3)              # the tracked speed: no lag at a steady speed
1.39
>>> for _ in range(300):                       # the carrier brakes at 5 m/s^2 and stands
...     setpoints = controller.update(0.001, speed_mps=max(0.0, 1.39 - 5.0 * (_ + 1) * 0.001))
>>> controller.standing, setpoints.knee_left_deg
(True, 0.0)
"""

from __future__ import annotations

from .compact import COMPACT_TOLERANCE_DEG, HARMONICS, CompactReader, CompactTable
from .compact_build import build_compact_table
from .drive import MotorSetpoints, motor_setpoints
from .limits import MotorLimiter, braking_speed
from .loop import (
                   DISTANCE_JUMP_M,
                   MAX_DT_S,
                   RESUME_ACCEL_MPS2,
                   SETTLE_S,
                   SLOPE_FADE_S,
                   SPEED_FILTER_HZ,
                   SPEED_JUMP_MPS,
                   STAND_TIME_S,
                   STANDSTILL_MPS,
                   START_BLEND_S,
                   GaitController,
                   Setpoints,
)
from .standstill import StandstillDetector, StandstillThresholds
from .table import LEG_JOINTS, PHASE_POINTS, TABLE_JOINTS, TOLERANCE_DEG, LookupTable, TableReader, build_table
from .tracker import CarrierTracker

__all__ = ["GaitController", "Setpoints", "MotorLimiter", "LookupTable", "TableReader", "build_table",
           "StandstillThresholds", "StandstillDetector", "CarrierTracker", "braking_speed", "SPEED_FILTER_HZ",
           "STANDSTILL_MPS", "MAX_DT_S", "SPEED_JUMP_MPS", "DISTANCE_JUMP_M", "START_BLEND_S", "SETTLE_S",
           "RESUME_ACCEL_MPS2", "SLOPE_FADE_S", "STAND_TIME_S", "PHASE_POINTS", "TOLERANCE_DEG", "LEG_JOINTS",
           "TABLE_JOINTS", "CompactTable", "CompactReader", "build_compact_table", "HARMONICS",
           "COMPACT_TOLERANCE_DEG", "MotorSetpoints", "motor_setpoints"]
