"""The walk -> run band online: the speed the table is read at slews through the band over about a stride.

The table holds the gait at a constant speed, whose weight of running ``w(v)`` (the planner's
quintic, `gaitdata.trajectory.transition`) rises from 0 to 1 across a band only 0.12-0.15 m/s
wide. Read at the tracked speed, braking at 4 m/s^2 from 8 km/h crosses it in 30-37 ms: the style
changes within that, and the shoulder swings at 1,500-2,100 deg/s (steady gait 165-306). The
offline planner spreads the change over a stride with a window centred on the crossing; a
controller cannot look ahead, and its table has no run weight of its own (that would need a table
in speed *and* weight across the band and below it, where a lagging weight still holds running).
So `BandSlew` keeps what the table is read at, the **read speed** ``u`` (the shape speed of
`Setpoints.speed_mps`), as a state that follows the tracked shape speed ``v`` causally:

1. **Inside the band** ``u`` moves at most at ``W / T_c`` (m/s^2), ``W`` the band's width and
   ``T_c = min(T, BAND_STOP_SHARE v / -v')``: ``T`` one stride at the band's top (as the planner's
   window), shortened while the carrier slows to a share of the time its deceleration ``-v'`` leaves
   until it stands (during `GaitController.stop`, also to `PROFILE_STOP_SHARE` of the stop profile's
   time left: its deceleration is still to come), so that the change of style is over well before
   the legs must stand, and the lag it leaves is small. Moving down the band, that rate is divided by
   the weight's slope ``W w'(u) = 30 x^2 (1 - x)^2`` (``x`` where ``u`` is across the band; its mean
   over the band is 1; at least `BAND_EDGE_SLOPE`): the **style** then changes at an even rate,
   ``w'(u) u'`` about ``1 / T_c``, where a uniform ``u'`` changed it 1.875x faster at the band's middle
   than on average. So braking from inside the band (the 1.80 m adult at 8 km/h) no longer spends its
   short crossing where the style changes fastest. (Moving up, as in a start, ``u`` keeps its even rate:
   the even style there lowered the start's peaks, and so the limits a test derives from them, below
   what the motor limiter can follow through the band.)
2. **Approaching it** (within `BAND_APPROACH_MPS`, moving toward it) ``u``'s rate is at most
   ``sqrt((W / T_c)^2 + 2 BAND_RATE_CHANGE_MPS3 d)``, ``d`` its distance to the band: it brakes
   into the band at `BAND_RATE_CHANGE_MPS3` instead of stepping down its rate at the edge.
3. **Behind** ``v`` (out of the band or in it), the lag is a ratio ``rho = u / v`` that decays to 1 at
   `BAND_CATCH_UP_PER_S` (``rho <- 1 + (rho - 1) exp(-k dt)``, then ``u = rho v``): as ``v`` goes to 0,
   so does ``u``, so the legs stand with the carrier as before. While ``u`` lags or is in the band,
   its rate grows by at most `BAND_RATE_CHANGE_MPS3` a second beyond its last (it may fall freely;
   inside the band by at most ``(W / T_c) / (BAND_EASE_SHARE T_c)``, where the angles change steeply
   with speed): the catch-up after the band eases in, and the feed-forward (``A_v u'``, ``A_v u''``)
   stays continuous and small.
4. ``u`` equals ``v`` again (exactly) once both are outside the band within `SNAP_MPS`; ``v == 0``
   reads 0.

Everything else is the controller's as before: the phase advances by the legs' distance over the
stride length at ``u`` (the legs stay locked to the carrier's distance), a stop plans from ``u``, the
settle after a stop of the carrier starts from ``u``. Where ``u`` does not lag ``v`` and no step acts,
``u`` is ``v`` bit for bit: a history whose shape speed stays `BAND_APPROACH_MPS` or more from the band
(or approaches it slower than the rule 2 rate) gives the setpoints of the controller without it,
byte for byte. ``GaitController(band_slew=False)`` (C: ``config.band_slew = 0``) reads the table at
``v`` throughout, as before.

The rule is the controller's (`gaitdata.controller.loop`, re-exported by `gaitdata.controller.band`), kept in the
planner's layer so that the planner's ``band_window="causal"`` (`gaitdata.trajectory.evaluate`) reads the model at the
same read speed (`CausalReadSpeeds`: this class, tick by tick over the samples) and advances the phase at the
controller's stride rule (`stride_rate_at_distance`): the offline plan is then the online motion of an unfiltered
controller fed the plan's speeds.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from .planner import plan_speed_grid

__all__ = ["BandSlew", "CausalReadSpeeds", "causal_read_speeds", "stride_rate_at_distance", "BAND_WINDOWS",
           "band_window_info",
           "BAND_STOP_SHARE", "PROFILE_STOP_SHARE", "BAND_EASE_SHARE", "BAND_APPROACH_MPS",
           "BAND_RATE_CHANGE_MPS3", "BAND_CATCH_UP_PER_S", "BAND_EDGE_SLOPE", "SNAP_MPS"]

#: The planner's ways through a fast crossing of the walk -> run band (`PlanRequest.band_window`) -> what a file says.
BAND_WINDOWS = {
    "centred": "the run weight averaged over a stride centred on each sample (looks half a stride ahead)",
    "causal": ("the model read at GaitController's read speed through the band (its band slew, causal) and the "
               "phase at its stride rule (the carrier's distance over the stride length at the read speed): "
               "the online motion of an unfiltered controller fed these speeds"),
}
#: The band's crossing takes at most this share of the time to standing at the carrier's deceleration.
BAND_STOP_SHARE = 0.5
#: During `GaitController.stop` the crossing takes at most this share of the stop profile's time left.
PROFILE_STOP_SHARE = 0.25
#: How fast the read speed's rate may change where it brakes into the band or its catch-up eases in, m/s^3.
BAND_RATE_CHANGE_MPS3 = 100.0
#: Within this distance of the band the read speed brakes into it (10 m/s^2, the largest rate the
#: controller takes for physical, `MAX_ACCEL_MPS2`, brakes to 0 within it at `BAND_RATE_CHANGE_MPS3`), m/s.
BAND_APPROACH_MPS = 10.0 ** 2 / (2.0 * BAND_RATE_CHANGE_MPS3)
#: Inside the band the read speed's rate reaches the crossing's within this share of the crossing time at most.
BAND_EASE_SHARE = 0.25
#: A lagging read speed's ratio to the shape speed decays to 1 at this rate, 1/s (20 before the even style rate:
#: the longer crossing leaves more lag, whose faster decay then swung the default adult's compact shoulder at 5.5x).
BAND_CATCH_UP_PER_S = 12.0
#: Down the band the crossing's rate is divided by the weight's slope ``W w'(u)`` (the style at an even rate), but by no
#: less than this (near the band's edges, where the slope goes to 0, the read speed moves at most 1 / this times the
#: mean rate).
BAND_EDGE_SLOPE = 0.5
#: Outside the band, a read speed this close to the shape speed becomes it, m/s.
SNAP_MPS = 1e-9


class BandSlew:
    """The read speed's rule through the walk -> run band (the module docstring's steps 1-4).

    Parameters
    ----------
    band_mps : (float, float)
        The walk -> run band, m/s (the table's ``info["transition_band_mps"]``).
    stride_s : float
        One stride at the band's top, s (``1 / stride_frequency_hz(band[1])``).

    Notes
    -----
    The state is the last shape speed, the lag ``u - v`` and the read speed's last rate, each carried
    exactly from tick to tick (never recovered from the rounded read speed: a float32 build would
    otherwise drift by an ulp a tick inside the band, or keep a lag whose decay is below an ulp).
    """

    __slots__ = ("low_mps", "high_mps", "stride_s", "_previous", "_lag", "_rate")

    def __init__(self, band_mps, stride_s: float) -> None:
        self.low_mps, self.high_mps = float(band_mps[0]), float(band_mps[1])
        self.stride_s = float(stride_s)
        self.reset(0.0)

    def reset(self, speed_mps: float) -> None:
        """Start again at a shape speed (m/s) with no lag."""
        self._previous, self._lag, self._rate = speed_mps, 0.0, 0.0

    @property
    def lag_mps(self) -> float:
        """The read speed less the shape speed after the last tick, m/s (0: no lag)."""
        return self._lag

    def read_speed(self, shape_mps: float, read_mps: float, read_rate_mps2: float, dt: float,
                   stop_left_s: float = math.inf) -> float:
        """The read speed this tick (m/s) from the shape speed ``v`` (m/s), the last read speed and its rate (m/s^2).

        ``stop_left_s``: the time left of a stop profile in force (`GaitController.stop`), s: the crossing then takes
        at most `PROFILE_STOP_SHARE` of it (the profile's deceleration is still to come when it starts).
        """
        previous, lag = self._previous, self._lag
        self._previous = shape_mps
        low, high = self.low_mps, self.high_mps
        if lag == 0.0 and (shape_mps < low - BAND_APPROACH_MPS or shape_mps > high + BAND_APPROACH_MPS):
            return shape_mps          # no lag, far from the band: the shape speed itself (steps 1-3 cannot act)
        if shape_mps == 0.0:
            self._lag = self._rate = 0.0
            return 0.0
        last_rate = self._rate if lag != 0.0 else read_rate_mps2
        change = shape_mps - previous
        # step 3: the lag's ratio to the shape speed decays (u = v rho, rho - 1 = lag / v_previous)
        free = lag * (shape_mps / previous) * math.exp(-BAND_CATCH_UP_PER_S * dt) if previous > 0.0 else 0.0
        move = change + (free - lag)          # the read speed's step if nothing limits it
        cap, jerk = self._cap(read_mps, move > 0.0, shape_mps, change / dt, stop_left_s)
        cap *= dt
        limited = move > cap or -move > cap
        if limited:
            move = cap if move > 0.0 else -cap
        if limited or lag != 0.0 or low <= read_mps <= high:
            eased = _eased(move, last_rate, jerk * dt, dt)
            limited = limited or eased != move
            move = eased
        lag = (lag - change) + move if limited else free
        if abs(lag) <= SNAP_MPS and not low < shape_mps + lag < high and not low < shape_mps < high:
            lag = 0.0
        self._lag, self._rate = lag, move / dt
        return shape_mps + lag

    def _cap(self, read_mps: float, rising: bool, shape_mps: float, rate: float,
             stop_left_s: float) -> tuple[float, float]:
        """The read speed's largest rate (m/s^2) at ``read_mps`` moving up or down, how fast it may grow (m/s^3)."""
        low, high = self.low_mps, self.high_mps
        crossing = self.stride_s
        if rate < 0.0 and BAND_STOP_SHARE * shape_mps < crossing * -rate:
            crossing = BAND_STOP_SHARE * shape_mps / -rate
        if PROFILE_STOP_SHARE * stop_left_s < crossing:
            crossing = PROFILE_STOP_SHARE * stop_left_s
        inside = (high - low) / crossing
        if low <= read_mps <= high:
            jerk = min(BAND_RATE_CHANGE_MPS3, inside / (BAND_EASE_SHARE * crossing))
            if not rising:      # moving down the band: the style at an even rate (step 1)
                x = (read_mps - low) / (high - low)
                inside /= max(30.0 * x * x * (1.0 - x) * (1.0 - x), BAND_EDGE_SLOPE)
            return inside, jerk
        distance = low - read_mps if rising else read_mps - high
        if distance <= 0.0 or distance >= BAND_APPROACH_MPS:
            return math.inf, BAND_RATE_CHANGE_MPS3
        return math.sqrt(inside * inside + 2.0 * BAND_RATE_CHANGE_MPS3 * distance), BAND_RATE_CHANGE_MPS3


def _eased(move: float, last_rate: float, step: float, dt: float) -> float:
    """Step 3's easing of a step (m/s): its rate grows by at most ``step`` (m/s^2) beyond the last (m/s^2)."""
    rate = move / dt
    if rate < 0.0 and rate < min(last_rate, 0.0) - step:
        return dt * (min(last_rate, 0.0) - step)
    if rate > 0.0 and rate > max(last_rate, 0.0) + step:
        return dt * (max(last_rate, 0.0) + step)
    return move


class CausalReadSpeeds:
    """The read speed a `GaitController` (unfiltered) reads its table at, fed a sampled shape speed at a fixed tick.

    `BandSlew.read_speed` once per sample after the first, with the last read speed and its rate
    ``(u_k - u_(k-1)) / dt`` as the controller keeps them (`GaitController.update`, step 6): the samples are read
    chunk by chunk in order, the state carried across. A run of samples with no lag and farther than
    `BAND_APPROACH_MPS` from the band is the shape speed itself (the rule's own shortcut, taken without a call per
    sample).

    Parameters
    ----------
    band_mps : (float, float)
        The walk -> run band, m/s.
    stride_s : float
        One stride at the band's top, s.
    dt_s : float
        The tick, s (the planner's ``1 / rate_hz``).
    """

    __slots__ = ("_slew", "dt_s", "_last_mps", "_rate_mps2")

    def __init__(self, band_mps, stride_s: float, dt_s: float) -> None:
        self._slew = BandSlew(band_mps, stride_s)
        self.dt_s = float(dt_s)
        self._last_mps: float | None = None
        self._rate_mps2 = 0.0

    def fresh(self) -> CausalReadSpeeds:
        """The same read from the first sample again (no state carried)."""
        slew = self._slew
        return CausalReadSpeeds((slew.low_mps, slew.high_mps), slew.stride_s, self.dt_s)

    def read(self, shape_mps: np.ndarray) -> np.ndarray:
        """The read speeds (m/s) of the next samples of shape speed ``shape_mps`` (m/s, a 1-d array)."""
        out = np.array(shape_mps, dtype=float)
        n = out.size
        if n == 0:
            return out
        slew, dt = self._slew, self.dt_s
        near = np.flatnonzero((out >= slew.low_mps - BAND_APPROACH_MPS) & (out <= slew.high_mps + BAND_APPROACH_MPS))
        last, rate, k = self._last_mps, self._rate_mps2, 0
        if last is None:        # the first sample: where the controller starts (`GaitController.reset`), no lag
            slew.reset(float(out[0]))
            last, k = float(out[0]), 1
        while k < n:
            if slew.lag_mps == 0.0 and not slew.low_mps - BAND_APPROACH_MPS <= out[k] <= slew.high_mps \
                    + BAND_APPROACH_MPS:
                at = int(np.searchsorted(near, k))
                j = int(near[at]) if at < near.size else n       # samples k .. j - 1 read the shape speed itself
                before = float(out[j - 2]) if j - 2 >= k else last
                last = float(out[j - 1])
                rate = (last - before) / dt
                slew.reset(last)      # the state the rule's shortcut leaves: the last shape speed, no lag
                k = j
                continue
            read = slew.read_speed(float(out[k]), last, rate, dt)
            rate, last = (read - last) / dt, read
            out[k] = read
            k += 1
        self._last_mps, self._rate_mps2 = last, rate
        return out


def band_window_info(band_window: str) -> dict:
    """What a trajectory's plan says of its band window (`BAND_WINDOWS`): nothing for the default ``"centred"``."""
    if band_window == "centred":
        return {}
    return {"band_window": band_window, "band_window_rule": BAND_WINDOWS[band_window]}


def causal_read_speeds(model, plan, request, rate_hz: float, constant: bool = False) -> CausalReadSpeeds | None:
    """The controller's read speed over the samples at ``rate_hz`` (Hz) of a `SpeedPlan`; None: the speeds themselves.

    None for a request whose ``band_window`` is not ``"causal"``, for a plan without a band and for samples at one
    speed (``constant``): that is its own read speed (no lag arises), so no call per sample is spent on it. Each
    pass over the samples reads with its own `CausalReadSpeeds.fresh` copy.

    The crossing's time is one stride at the band's top, as the controller takes it from its table (which covers
    every speed): where the plan's grid stops below the band's top (a run that ends inside the band, CPFA's 1.80 m
    adult), the request's grid is planned at that speed (`plan_speed_grid`, ``request`` a `PlanRequest`).
    """
    band = plan.transition_mps
    if request.band_window != "causal" or constant or band is None or not plan.gait_pct:
        return None
    if plan.grid_mps[-1] < band[1]:
        with warnings.catch_warnings():     # only its stride frequency is read: the run's own plan said the rest
            warnings.simplefilter("ignore")
            plan = plan_speed_grid(model, [float(band[1])], **request.grid_options())
    stride_hz = float(np.interp(band[1], plan.grid_mps, plan.stride_frequency_hz))
    return CausalReadSpeeds(band, 1.0 / stride_hz, 1.0 / rate_hz)


def stride_rate_at_distance(stride_hz, shape_mps: np.ndarray, read_mps: np.ndarray) -> np.ndarray:
    """The phase's rate (cycles/s) of legs that cover the carrier's distance at the stride length of the read speed.

    The controller advances the phase by the distance over the stride length at the read speed ``u``,
    ``L(u) = u / f(u)`` (`GaitController.update`, step 5), so its rate is ``f(u) v / u`` at shape speed ``v``
    (m/s); ``stride_hz`` is ``f(u)`` (Hz) per sample. Where ``u == v`` (no lag) it is ``f(u)`` itself, and
    ``stride_hz`` unchanged (the very object) where the read speeds are the shape speeds' array itself.
    """
    if read_mps is shape_mps:
        return stride_hz
    stride = np.array(np.broadcast_to(stride_hz, np.shape(read_mps)), dtype=float)
    lagging = (read_mps != shape_mps) & (read_mps > 0.0)
    stride[lagging] *= shape_mps[lagging] / read_mps[lagging]
    return stride
