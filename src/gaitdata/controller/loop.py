"""`GaitController`: the legs follow the carrier's distance, start and stop with it, and stand still on a noisy sensor.

The algorithm, in the order one `GaitController.update` runs it (the C controller follows it
line by line; every constant is named once below, with its unit):

1. **Input checks and faults.** ``dt`` must be a real number (else `InputValueError`);
   ``dt < MIN_DT_S`` (1 us, 0 too) returns the last setpoints unchanged. A fault is: ``dt`` NaN, infinite,
   negative or above `MAX_DT_S`; a speed or distance NaN or infinite; a speed that changes by
   more than ``SPEED_JUMP_MPS + MAX_ACCEL_MPS2 dt`` in one tick; a distance increment that
   changes by more than ``DISTANCE_JUMP_M + MAX_ACCEL_MPS2 dt^2`` from the previous increment.
   A fault latches the fault flag and the emergency stop ``"hold"`` (step 7); every later input is
   ignored until `GaitController.reset`. Programming errors stay `InputValueError` (one line):
   a value that is not a number at all, neither or both of speed and distance, a switch between them.
2. **Carrier distance.** ``D += x`` with ``x = (v + v_previous) dt / 2`` for a measured speed
   ``v`` (signed: a negative speed is noise or the carrier going back, never clipped here), or
   ``x = distance - distance_previous`` (the first distance only sets where the carrier is).
3. **Tracker** (`CarrierTracker`, poles at ``speed_filter_hz``, default `SPEED_FILTER_HZ`):
   distance ``d``, speed ``v_hat``, acceleration and jerk of the carrier from ``D``; exact for a
   constant jerk. ``speed_filter_hz=None``: ``d = D``, ``v_hat`` = the measured speed (or
   ``x / dt``), unfiltered.
4. **Standstill detector** (`StandstillDetector`, `StandstillThresholds`) on ``x``: standing ->
   moving when its start CUSUM passes its threshold (the legs' distance then starts at
   ``d`` less the distance covered since the CUSUM left 0, so the legs make it up), moving -> standing on exact
   zeros for a dwell or its stop CUSUM; at that moment the tracker is set to rest at ``D`` and
   the settle begins.
5. **Phase from distance.** Moving: the legs' distance ``l`` follows ``d`` without lag,
   ``l_new = d + (l + v_hat dt - d) exp(-omega dt)`` (it moves at the tracked speed and closes
   any gap with the tracker's own time constant: no white noise of the input reaches the
   cadence), never backwards (``dl = max(0, l_new - l)``: a carrier going back is waited for).
   The phase advances by ``dl (1 / L(v_shape) + 1 / L(v_shape_previous)) / 2``, ``L`` the stride
   length (`TableReader.stride_length_m`), so that the legs' distance (the integral of stride
   length over phase) equals the carrier's. Standing: ``dl = 0``. The phase is kept as a whole
   number of cycles (an integer) and a fraction in ``[0, 1)``: it never loses resolution.
6. **Shape speed** ``v_shape`` (picks the gait's shape and amplitude from the table): moving,
   ``clip(v_hat, 0, top)``, eased in over `START_BLEND_S` after a noisy sensor's start (``x smoothstep``);
   stopping (`GaitController.stop`), at most the stop profile's speed; after `GaitController.resume`,
   the rest of a start from standing to ``v_hat`` (`gaitdata.controller.resume`: ``v_hat smoothstep(x)``,
   ``x`` from where that start is at the shape speed of the resume, rising at `RESUME_ACCEL_MPS2` / the
   first tick's ``v_hat``; the slope at the resume fading into the start's over `SLOPE_FADE_S`), the
   legs' distance then gaining at most the shape speed's; standing, from
   its value at the stop to 0 over `SETTLE_S` (``1 - smoothstep``), then 0: every joint is at the
   standing pose, and stays there exactly while the carrier stands. Last, moving, the **read speed**
   (what the table is read at from here on, `Setpoints.speed_mps`) slews through the walk -> run band
   (`BandSlew`, `gaitdata.controller.band`: at most the band's width over a stride, or a share of the
   time to standing while the carrier slows; braking into the band and easing out of it at
   `BAND_RATE_CHANGE_MPS3`; a lag as a ratio to the shape speed that decays at `BAND_CATCH_UP_PER_S`);
   elsewhere it is the shape speed itself (``band_slew=False``: everywhere).
7. **Targets and limits.** ``angles(v_shape, fraction)`` from the table's reader; with motor limits
   the braking follower (`MotorLimiter`) keeps each setpoint inside the gait's envelope at
   ``v_shape`` (`TableReader.envelope_deg`). In an emergency stop the targets are not read:
   ``"hold"`` brakes each joint's velocity to 0 at the emergency acceleration limit (no overshoot),
   ``"stand"`` drives each joint to standing with the follower, at the gentlest acceleration
   (within the emergency limits) that gets there within ``stand_time_s``. Last, every setpoint is
   kept inside `JOINT_RANGE_DEG` (a joint held at an end of its range stops there: `keep_in_range`).
8. **Feed-forward** (`Setpoints.velocity_dps`, `Setpoints.accel_dps2`). The rates of this tick:
   the phase's ``p' = dphase / dt`` (step 5's advance) and the shape speed's
   ``v' = (v_shape - v_shape_previous) / dt``, and their change ``p'' = (p' - p'_previous) / dt``,
   ``v'' = (v' - v'_previous) / dt``. With the table's partials at ``(v_shape, fraction)``
   (``motion``: ``A_p``, ``A_pp``, ``A_v``, ``A_pv``, ``A_vv``) the targets move at
   ``A_p p' + A_v v'`` and accelerate at ``A_pp p'^2 + 2 A_pv p' v' + A_vv v'^2 + A_p p'' + A_v v''``
   (the chain rule: the derivatives in phase at the phase now, so the cycle's curvature has no lag;
   the rates are a tick's, which change slowly). A joint a motor limit moved: the follower's
   velocity ``u`` and ``(u - u_previous) / dt`` (``u_previous`` its velocity a tick before); in an
   emergency stop the same of the hold or the stand (which start from the feed-forward velocity);
   a joint held at an end of its range, and every joint standing (shape speed 0 at the standing
   pose): 0. (The rates are backward differences, so the acceleration shows a step of the
   shape speed's slope, at a stop's detection or a start's easing, one tick late, as the setpoints'
   own second difference does; on a noisy sensor it carries the noise the setpoints carry.)

Delays: the tracker follows a speed ramp, an S-curve's middle and a steady speed without lag;
where the jerk changes, its speed error dies out with time constant ``1 / omega`` (`delay_s`,
32 ms at 5 Hz). The legs' distance follows the carrier's within millimetres through every start.
Offline and online differ where the offline planner looks ahead: a crossing of the walk -> run
band faster than two strides, which the planner spreads over a stride centred on it
(`gaitdata.trajectory.transition`), the tracker's transient inside that band (where the angles
change steeply with speed), and the start detector's evidence on a noisy sensor (docs/driving.md).
"""

from __future__ import annotations

import math

from .._checks import check_positive
from ..errors import InputValueError
from ..trajectory.output import JOINTS
from ..trajectory.request import PlanRequest
from ..trajectory.scurves import cubic_lasts, falling_easing_fits, held_stop_fits
from ..trajectory.stop import shortest_stop_s, stop_profile
from .band import BandSlew
from .drive import MotorSetpoints, joint_map_of, motor_setpoints
from .emergency import (
    INNER_HIGH_DEG,
    INNER_LOW_DEG,
    STAND_TIME_S,
    EmergencyStop,
    keep_in_range,
)
from .feedforward import motion_rates_of, target_motion
from .inputs import (
    DISTANCE_JUMP_M,
    MAX_DT_S,
    MAX_PHASE_CYCLES,
    MIN_DT_S,
    SPEED_JUMP_MPS,
    CarrierInput,
    odd_dt,
    split_phase,
)
from .limits import MotorLimiter, joint_limits
from .queries import TableQueries
from .resume import RESUME_ACCEL_MPS2, SLOPE_FADE_S, ResumeEasing, smoothstep
from .setpoints import Setpoints
from .standstill import StandstillDetector, StandstillThresholds
from .status import ControllerStatus
from .table import PHASE_POINTS, TOLERANCE_DEG, LookupTable, build_table
from .tracker import CarrierTracker

__all__ = ["GaitController", "Setpoints", "SPEED_FILTER_HZ", "STANDSTILL_MPS", "MAX_DT_S", "MIN_DT_S", "SPEED_JUMP_MPS",
           "DISTANCE_JUMP_M", "START_BLEND_S", "SETTLE_S", "STAND_TIME_S", "MAX_PHASE_CYCLES", "RESUME_ACCEL_MPS2",
           "SLOPE_FADE_S"]

#: Default pole frequency of the carrier tracker, Hz (error time constant 1 / (2 pi f) = 32 ms).
SPEED_FILTER_HZ = 5.0
#: Speeds below this never start the legs on a noisy sensor, m/s (`StandstillThresholds.start_drift_mps`).
STANDSTILL_MPS = StandstillThresholds().start_drift_mps
#: After a start, the shape speed is eased in over this time, s.
START_BLEND_S = 0.1
#: After the carrier stops, the shape speed goes to 0 (the legs to standing) over this time, s.
SETTLE_S = 0.05
_INF = math.inf
#: Builds a `Setpoints` from a tuple without NamedTuple's argument handling (once per tick).
_new_setpoints = tuple.__new__


class GaitController(ControllerStatus, CarrierInput, EmergencyStop, TableQueries):
    """Leg, knee and shoulder setpoints that follow a carrier's measured speed or distance in real time.

    Parameters
    ----------
    model : GaitModel
    request : PlanRequest, optional
        The plan's options, as `plan_trajectory` (the same planner, sampled once into a
        `LookupTable`): population, gait, height_cm, leg_length_m, model_set, extrapolate, method,
        shoulder_factor, shoulder, and start_phase, the right-leg phase at reset, cycles (|phase| <=
        `MAX_PHASE_CYCLES`). A controller follows the carrier: no lead, cadence or amplitude factor.
    **options
        `PlanRequest`'s fields as keywords (``population="child"``, ``start_phase=0.25``, ...),
        replacing the request's.
    max_speed_mps : float, optional
        Top speed, m/s; a higher measured speed is clipped to it (`Setpoints.clipped`).
    speed_filter_hz : float or None
        Pole frequency of the carrier tracker, Hz (> 0); None follows the measured speed and
        distance unfiltered.
    max_velocity_dps, max_accel_dps2 : float or mapping, optional
        Motor limits, deg/s and deg/s^2: one number for every joint, or a mapping from a joint
        (``"knee_left"``, ...) or a joint pair (``"hip"``, ``"knee"``, ``"shoulder"``) to its limit.
    emergency_velocity_dps, emergency_accel_dps2 : float or mapping, optional
        The emergency stop's limits (same forms); default: the motor limits (none: a hold freezes at once).
    standstill : StandstillThresholds, mapping or str, optional
        The standstill detector's thresholds, or a preset's name (``"gnss-10hz"``: a speed held at
        10 Hz, `StandstillThresholds.gnss_10hz`).
    phase_points, tolerance_deg
        Resolution of the table (see `build_table`).
    table : LookupTable, optional
        A table already built (the options above that shape it are then not used); any object
        with a ``reader()`` giving `TableReader`'s members.
    joint_map : JointMap, str or Path, optional
        The drives' map (sign, offset, gear ratio, encoder counts; a `JointMap` or the path of a
        ``--joint-map`` CSV): `motor` gives each tick's setpoints on the drives' side with it.
    band_slew : bool
        True (default): the speed the table is read at slews through the walk -> run band over about
        a stride (`gaitdata.controller.band`); False: the table is read at the tracked speed throughout
        (the controller before the slew: braking through the band swings the joints much faster).

    Notes
    -----
    Build it once before the control loop (about a second: the planner is sampled then); each
    `update` then costs a few microseconds of plain Python (see ``benchmarks/controller.py``).
    """

    def __init__(self, model=None, *, request: PlanRequest | None = None, max_speed_mps=None,
                 speed_filter_hz=SPEED_FILTER_HZ, max_velocity_dps=None, max_accel_dps2=None,
                 phase_points: int = PHASE_POINTS, tolerance_deg: float = TOLERANCE_DEG,
                 table: LookupTable | None = None, emergency_velocity_dps=None, emergency_accel_dps2=None,
                 standstill=None, joint_map=None, band_slew: bool = True, **options):
        request = _controller_request(request, options)
        #: The drives' `JointMap` (`motor`); the identity without ``joint_map``.
        self.joint_map = joint_map_of(joint_map)
        omega = None if speed_filter_hz is None else 2 * math.pi * check_positive(
            speed_filter_hz, "speed filter frequency", "Hz")
        limiter = MotorLimiter.of(max_velocity_dps, max_accel_dps2)
        velocity = joint_limits(max_velocity_dps if emergency_velocity_dps is None else emergency_velocity_dps,
                           "emergency max velocity", "deg/s")
        accel = joint_limits(max_accel_dps2 if emergency_accel_dps2 is None else emergency_accel_dps2,
                        "emergency max acceleration", "deg/s^2")
        self._thresholds = StandstillThresholds.of(standstill)
        start = split_phase(request.start_phase, "start phase")
        if table is None:
            if model is None:
                raise InputValueError("GaitController needs a GaitModel (or a LookupTable as table=)")
            table = build_table(model, request=request.replace(start_phase=0.0), max_speed_mps=max_speed_mps,
                                phase_points=phase_points, tolerance_deg=tolerance_deg)
        self.table = table
        #: The `PlanRequest` the controller was built with (when ``table=`` was given, its own options are the table's).
        self.request = request
        self.speed_filter_hz = None if omega is None else omega / (2 * math.pi)
        self._omega = omega
        self._limiter = limiter
        self._emergency_velocity = velocity or [_INF] * len(JOINTS)
        self._emergency_accel = accel or [_INF] * len(JOINTS)
        self._reader = table.reader()
        self._motion_rates = motion_rates_of(self._reader)
        self._band = _band_slew(table, self._reader, band_slew)
        self._top = self._reader.top_speed_mps
        self._standing_pose = self._reader.angles(0.0, 0.0)
        self._tracker = CarrierTracker(omega) if omega is not None else None
        self._detector = StandstillDetector(self._thresholds)
        self._whole, self._fraction = start
        self._resume = ResumeEasing()
        self.reset()

    def motor(self, setpoints: Setpoints | None = None) -> MotorSetpoints:
        """The drives' position, velocity and acceleration (counts or motor deg) of the last tick (or ``setpoints``).

        The joint map (``joint_map=``) as the file exports apply it (`JointMap.position`,
        `JointMap.rate_scale`): the numbers a file written with ``--joint-map`` holds.
        """
        return motor_setpoints(self._last if setpoints is None else setpoints, self.joint_map)

    # -- state -------------------------------------------------------------------------------
    def reset(self, *, speed_mps: float = 0.0, phase: float | None = None) -> Setpoints:
        """Start again at a speed (m/s, default standing) and phase (cycles; default: keep the current one).

        The carrier is taken as moving steadily at ``speed_mps`` (or standing), the time and the
        distances set to 0, the motor limits' state to the setpoints there at rest; `stop`, an
        emergency stop and a fault are lifted.
        """
        speed = min(check_positive(speed_mps, "speed", "m/s", allow_zero=True), self._top)
        if phase is not None:
            self._whole, self._fraction = split_phase(phase, "phase")
        self._time = 0.0
        self._carrier = self._legs = self._legs_walked = 0.0
        self._previous_speed = speed          # the last measured speed (speed input), m/s
        self._previous_distance = None        # the last measured distance (distance input), m
        self._previous_increment = speed * 0.0
        self._mode = None
        self._shape = speed
        if self._band is not None:
            self._band.reset(speed)
        self._inverse_length = 1.0 / self._reader.stride_length_m(speed)
        self._since_start = START_BLEND_S
        self._waiting = False
        self._settle_from, self._since_stop = 0.0, SETTLE_S
        self._stopping, self._stop, self._stop_elapsed = False, None, 0.0
        self._resume.end()
        self._emergency, self._fault, self._emergency_time = None, False, 0.0
        self._stand_accel = [0.0] * len(JOINTS)
        self._limit_delay, self._targets_stood_at = 0.0, None
        if self._tracker is not None:
            self._tracker.reset(0.0, speed)
        self._detector.reset(moving=speed > 0.0)
        self._output = self._reader.angles(speed, self._fraction)
        self._velocity = [0.0] * len(JOINTS)
        # feed-forward (step 8): the carrier moving steadily at `speed` (the limiter starts at rest)
        self._phase_rate = self._reader.stride_frequency_hz(speed) if speed > 0.0 else 0.0
        self._shape_rate = 0.0
        if self._limiter is None and speed > 0.0:
            self._ff_velocity, self._ff_accel = target_motion(self._reader.motion(speed, self._fraction),
                                                               self._phase_rate, 0.0, 0.0, 0.0)
        else:
            self._ff_velocity, self._ff_accel = [0.0] * len(JOINTS), [0.0] * len(JOINTS)
        self._previous_dt = 0.0
        self._decay_dt, self._decay = -1.0, 1.0
        if self._limiter is not None:
            self._limiter.reset(self._output)
        self._standing = speed == 0.0 and self._output == self._standing_pose
        self._last = self._setpoints(speed, False, False)
        return self._last

    def stop(self, *, stop_time_s=None, eased: bool | None = None, hold_s: float = 0.0) -> float:
        """Bring the legs to standing along the safe stop's speed profile, never faster than the carrier.

        Parameters
        ----------
        stop_time_s : float, optional
            Time from now to speed 0, s (> 0). Default: one stride at the current speed. A time
            shorter than the planner allows (`gaitdata.trajectory.stop.shortest_stop_s`: the
            cubic's deceleration within `MAX_ACCEL_MPS2`, at least 0.2 s) is **clamped** to it:
            a stop command in a control loop must not fail.
        eased : bool, optional
            The stop's shape from a slowing state (`gaitdata.trajectory.stop.stop_profile`'s
            ``eased``): None (default) the cubic where it lasts (``T <= 3 v0 / -a0``), beyond that
            the deceleration eased off first where that fits (`falling_easing_fits`), else the
            cubic from the steepest deceleration that lasts (``a0 = -3 v0 / T``); True or False
            the shape `plan_safe_stop` chose (`SafeStop.eased`), where it can be followed (else
            the default). Ignored unless the speed is falling.
        hold_s : float, optional
            The held stop's hold, s (>= 0; `SafeStop.hold_s`): from a slowing state, where it fits
            (`gaitdata.trajectory.scurves.held_stop_fits`), the deceleration eased off with a falling
            jerk, the speed held ``hold_s`` so a swing ends, then the S-curve (`stop_profile`'s
            ``hold_s``), whatever ``eased``. 0 (default) or where it does not fit: no hold.

        Returns
        -------
        float
            The stop time used, s.

        Notes
        -----
        The legs then follow the lower of the carrier and the stop profile
        (`gaitdata.trajectory.stop.stop_profile` from the shape speed and the tracked
        acceleration now, the S-curve `plan_safe_stop` plans): when the carrier stops first, the
        legs stop with it; when the profile ends first, the legs stand while the carrier goes on.
        Without an input (``update(dt)``), the carrier is taken to follow the profile. Give
        `plan_safe_stop`'s ``stop_time_s`` to stop as it planned (the carrier following it, the
        angles are the planned ones; from a slowing state give its ``eased`` and ``hold_s`` too).
        """
        if eased is not None and not isinstance(eased, bool):
            raise InputValueError(f"eased {eased!r} is not a bool; give True, False or None (the default shape)")
        if isinstance(hold_s, bool) or not isinstance(hold_s, (int, float)) or not 0.0 <= hold_s < _INF:
            raise InputValueError(f"hold_s {hold_s!r} is not a time >= 0 s; give SafeStop.hold_s, or 0 for no hold")
        v0, a0 = self._shape, self.acceleration_mps2
        frequency = self._reader.stride_frequency_hz(v0)
        shortest = shortest_stop_s(v0, a0)
        if stop_time_s is None:
            length = 1.0 / frequency if frequency > 0.0 else shortest
        else:
            length = check_positive(stop_time_s, "stop time", "s")
        length = max(length, shortest)
        profile = _slowing_stop_profile(v0, a0, length, eased, float(hold_s)) if v0 > 0.0 else None
        self._stop = None if profile is None else (profile.time_s.tolist(), profile.speed_mps.tolist(),
                                                   profile.acceleration_mps2.tolist())
        self._stop_elapsed = 0.0
        self._stopping = True
        self._resume.end()
        if self._band is not None:      # the stop profile starts at the read speed: no lag behind it
            self._band.reset(v0)
        return length

    def resume(self) -> None:
        """Follow the measured speed again after `stop`, easing the gait back in as a start from standing would.

        The shape speed rises from its value now (0 if the legs stand) to the carrier's along the
        rest of a start from standing (`gaitdata.controller.resume`: mean acceleration
        `RESUME_ACCEL_MPS2`, continuous during a stop), the cadence the gait's own at that speed;
        then the legs follow the carrier's distance again. Without `stop` in force, nothing changes.
        """
        if self._stopping:
            self._stopping = False
            self._resume.begin(self._shape, self._shape_rate)
            if self._band is not None:      # the easing starts at the read speed: no lag behind it
                self._band.reset(self._shape)

    # -- one tick ------------------------------------------------------------------------------
    def update(self, dt_s: float, speed_mps: float | None = None, distance_m: float | None = None) -> Setpoints:
        """Advance one control tick and return its setpoints (the module docstring's steps 1-8).

        Parameters
        ----------
        dt_s : float
            Time since the previous update (or the reset), s (below `MIN_DT_S`, 0 too, reads the
            setpoints again; negative, non-finite or above `MAX_DT_S` is a fault).
        speed_mps : float, optional
            Measured carrier speed, m/s (signed; the legs never walk backwards).
        distance_m : float, optional
            Carrier distance, m, instead of a speed (the first one given only sets where the
            carrier is). A distance behind the furthest one reached is waited for.

        Give exactly one of ``speed_mps`` and ``distance_m`` (neither while stopping or in an
        emergency stop), and keep to the same one until `reset`.

        Returns
        -------
        Setpoints

        Raises
        ------
        InputValueError
            ``dt_s``, a speed or a distance that is not a number at all; neither or both given;
            a change from speed to distance input or back. (NaN, infinite and jumps are faults.)
        """
        dt = dt_s if (dt_s.__class__ is float and MIN_DT_S <= dt_s <= MAX_DT_S) else odd_dt(dt_s)
        if dt == 0.0:
            return self._last
        if dt != dt:        # a fault dt (NaN marks it): no time to move in
            self._measured_or_none(0.0, speed_mps, distance_m, check_only=True)
            return self._raise_fault(0.0)
        if self._emergency is not None:
            self._measured_or_none(dt, speed_mps, distance_m, check_only=True)
            return self._emergency_tick(dt)
        reading = self._measured_or_none(dt, speed_mps, distance_m)
        if reading is None:
            return self._raise_fault(dt)
        increment, exact_zero, measured, clipped = reading
        self._carrier += increment
        tracker = self._tracker
        if tracker is not None:
            tracker.update(self._carrier, dt)
            estimate, tracked = tracker.speed_mps, tracker.distance_m
        else:
            estimate, tracked = measured, self._carrier
        detector = self._detector
        if detector.update(increment, exact_zero, dt):
            if detector.moving:     # a start: make up the distance the detector needed (never behind the furthest)
                self._legs = max(self._legs, tracked - detector.covered_m)
                self._since_start = START_BLEND_S if detector.clean else 0.0    # a clean start needs no easing
                self._waiting = tracked < self._legs
            else:                                     # a stop: settle from here
                self._settle_from, self._since_stop = self._shape, 0.0
                self._resume.end()
                if tracker is not None:
                    tracker.reset(self._carrier, 0.0)
        shape, gained = self._advance(dt, estimate, tracked)
        advance = self._walk(shape, gained)
        targets, self._ff_velocity, self._ff_accel = self._target_rates(dt, shape, advance)
        self._shape = shape
        self._time += dt
        limited = False
        if self._limiter is not None:
            lows, highs = self._reader.envelope_deg(shape)
            previous = self._limiter.velocity
            targets, limited = self._limiter.step(targets, dt, lows, highs)
            if limited:
                self._limited_motion(previous, dt)
        self._finish(targets, dt, shape)
        self._last = self._setpoints(measured, limited, clipped)
        return self._last

    def _advance(self, dt: float, estimate: float, tracked: float) -> tuple[float, float]:
        """The shape speed (m/s) and the legs' distance gained this tick (m): steps 5 and 6."""
        if self._waiting and tracked >= self._legs:
            self._waiting, self._since_start = False, 0.0
        if not self._detector.moving or self._waiting:      # standing, or behind the furthest distance reached
            settled = self._settle(dt)
            if self._band is not None:
                self._band.reset(settled)
            return settled, 0.0
        shape = 0.0 if estimate < 0.0 else (self._top if estimate > self._top else estimate)
        if self._since_start < START_BLEND_S:
            self._since_start += dt
            shape *= smoothstep(self._since_start / START_BLEND_S)
        resuming = self._resume.active
        if resuming:
            shape = self._resume.shape_mps(shape, dt)
        if self._omega is not None:
            if dt != self._decay_dt:
                self._decay_dt, self._decay = dt, math.exp(-self._omega * dt)
            new = tracked + (self._legs + estimate * dt - tracked) * self._decay
        else:
            new = tracked
        gained = new - self._legs if new > self._legs else 0.0
        self._legs += gained
        if self._stopping:
            before = self._stop_speed()
            self._stop_elapsed += dt
            after = self._stop_speed()
            shape = min(shape, after)
            gained = min(gained, 0.5 * (before + after) * dt)
        if self._band is not None:      # the walk -> run band: what the table is read at slews through it
            left = self._stop[0][-2] - self._stop_elapsed if self._stopping and self._stop is not None else _INF
            shape = self._band.read_speed(shape, self._shape, self._shape_rate, dt, left)
        if resuming:        # the legs walk at the eased (read) speed, the gait's cadence, as in a start
            gained = min(gained, 0.5 * (self._shape + shape) * dt)
        return shape, gained

    def _settle(self, dt: float) -> float:
        """Step 6 standing: the shape speed (m/s) from its value at the stop to 0 over `SETTLE_S`, then 0."""
        if self._since_stop >= SETTLE_S:
            return 0.0
        self._since_stop += dt
        if self._since_stop >= SETTLE_S:
            return 0.0
        return self._settle_from * (1.0 - smoothstep(self._since_stop / SETTLE_S))

    def _walk(self, shape: float, gained: float) -> float:
        """Step 5's phase: advance it by the legs' distance gained (m) over the stride length; the advance, cycles."""
        inverse = 1.0 / self._reader.stride_length_m(shape)
        advance = gained * 0.5 * (inverse + self._inverse_length)
        self._fraction += advance
        self._legs_walked += gained
        self._inverse_length = inverse
        if self._fraction >= 1.0:
            whole = math.floor(self._fraction)
            self._whole += int(whole)
            self._fraction -= whole
        return advance

    def _target_rates(self, dt: float, shape: float, advance: float) -> tuple[list, list, list]:
        """Steps 7-8: the targets, their velocities and accelerations from this tick's rates (and keep the rates)."""
        phase_rate, shape_rate = advance / dt, (shape - self._shape) / dt
        phase_accel, shape_accel = (phase_rate - self._phase_rate) / dt, (shape_rate - self._shape_rate) / dt
        self._phase_rate, self._shape_rate = phase_rate, shape_rate
        return self._motion_rates(shape, self._fraction, phase_rate, shape_rate, phase_accel, shape_accel)

    def _limited_motion(self, previous: list, dt: float) -> None:
        """Step 8: a limited joint's feed-forward is the follower's motion (its velocity changes by at most A dt)."""
        for k, acted in enumerate(self._limiter.acted):
            if acted:
                u = self._limiter.velocity[k]
                self._ff_velocity[k], self._ff_accel[k] = u, (u - previous[k]) / dt

    def _finish(self, out: list, dt: float, shape: float) -> None:
        """Keep the setpoints and their velocities; say whether the legs stand (and how late the limits made it)."""
        self._previous_dt = dt
        if not INNER_LOW_DEG <= min(out) or not max(out) <= INNER_HIGH_DEG:
            for k in keep_in_range(out, self._limiter.velocity if self._limiter is not None else None):
                self._ff_velocity[k] = self._ff_accel[k] = 0.0      # held at the end of its range
        if shape == 0.0 and out == self._standing_pose:
            self._ff_velocity, self._ff_accel = [0.0] * len(JOINTS), [0.0] * len(JOINTS)
        self._output = out
        targets_stand = shape == 0.0 and (self._stopping or self._waiting or not self._detector.moving)
        if targets_stand and self._targets_stood_at is None:
            self._targets_stood_at = self._time
        elif not targets_stand:
            self._targets_stood_at = None
        was = self._standing
        self._standing = targets_stand and out == self._standing_pose
        if self._standing and not was and self._targets_stood_at is not None:
            self._limit_delay = self._time - self._targets_stood_at

    def _stop_speed(self) -> float:
        """The stop profile's speed (m/s) at the time elapsed since the stop; 0 after it."""
        if self._stop is None:
            return 0.0
        times, speeds, slopes = self._stop
        t = self._stop_elapsed
        if t >= times[-1]:
            return 0.0
        k = 0
        while t >= times[k + 1]:
            k += 1
        h = times[k + 1] - times[k]
        s = (t - times[k]) / h
        # cubic Hermite through (speed, slope) at both ends of the piece
        value = ((2 * s - 3) * s * s + 1) * speeds[k] + ((s - 2) * s + 1) * s * h * slopes[k] \
            + (3 - 2 * s) * s * s * speeds[k + 1] + (s - 1) * s * s * h * slopes[k + 1]
        return value if value > 0.0 else 0.0

    def _setpoints(self, measured: float, limited: bool, clipped: bool) -> Setpoints:
        out, u, a = self._output, self._ff_velocity, self._ff_accel
        return _new_setpoints(Setpoints, (self._time, self._whole + self._fraction, self._shape, out[0], out[1],
                                          out[2], out[3], out[4], out[5], measured, limited, clipped, self._stopping,
                                          self._standing, self._emergency is not None, self._fault, u[0], u[1], u[2],
                                          u[3], u[4], u[5], a[0], a[1], a[2], a[3], a[4], a[5]))


def _band_slew(table, reader, band_slew) -> BandSlew | None:
    """The read speed's rule through the table's walk -> run band (None: ``band_slew`` False, or no band)."""
    if band_slew is not True and band_slew is not False:
        raise InputValueError(f"band_slew must be True or False, not {band_slew!r}")
    band = getattr(table, "info", {}).get("transition_band_mps") if band_slew else None
    if not band:
        return None
    return BandSlew(band, 1.0 / reader.stride_frequency_hz(float(band[1])))


def _slowing_stop_profile(v0: float, a0: float, length: float, eased: bool | None, hold_s: float = 0.0):
    """The stop profile from (v0 > 0 m/s, a0 m/s^2) over ``length`` s, its shape as `GaitController.stop` says.

    The held stop where ``hold_s`` is given and fits; the cubic from (v0, a0) lasts while ``length <=
    3 v0 / -a0``; beyond, the deceleration eases off first where it fits (the first piece begins at
    ``a0``, so the shape speed's slope is continuous at the command), else the cubic from ``a0 = -3
    v0 / length`` (a longer cubic from a steeper (v0, a0) would dip below 0).
    """
    if a0 >= 0.0:
        return stop_profile(v0, a0, length)
    if hold_s > 0.0 and held_stop_fits(v0, a0, length, hold_s):
        return stop_profile(v0, a0, length, hold_s=hold_s)
    fits = falling_easing_fits(v0, a0, length)
    if eased is None:
        eased = not cubic_lasts(v0, a0, length) and fits
    if eased and fits:
        return stop_profile(v0, a0, length, eased=True)
    if not cubic_lasts(v0, a0, length):
        a0 = -3.0 * v0 / length
    return stop_profile(v0, a0, length, eased=False)


def _controller_request(request, options: dict) -> PlanRequest:
    """The controller's `PlanRequest`; refuse what a controller that follows the carrier cannot do."""
    request = PlanRequest.of(request, **options)
    unsupported = [name for name, default in (("lead", None), ("cadence_factor", 1.0), ("amplitude_factor", 1.0),
                                              ("templates", None), ("shapes", "exact"))
                   if getattr(request, name) != default]
    if unsupported:
        raise InputValueError(f"GaitController takes no {', '.join(unsupported)} (it follows the carrier from its "
                              "start phase, with the planner's cadence and amplitude, the file's templates and its "
                              "own table of the exact shapes)")
    return request
