"""Is the carrier moving? A standstill detector with hysteresis (`StandstillDetector`, `StandstillThresholds`).

It reads, each tick, the carrier's distance increment ``x`` (m: the trapezoid of the measured
speed, signed, or the change of the measured distance) and whether the sensor gave an exact
zero (a speed of exactly 0, or the same distance as before).

- **Start** (standing -> moving): a one-sided CUSUM of the distance, ``S = max(0, S + x - delta dt)``,
  moving once ``S >= h``. Zero-mean noise cannot build ``S`` up (it drifts down by ``delta``
  per second): with white speed noise of sigma at the tick rate, the mean time to a false start
  is about ``exp(2 delta h / (sigma^2 dt))`` times ``sigma^2 dt / (2 delta^2)`` s: at 1 kHz,
  sigma 0.1 m/s and the defaults (``delta`` 0.02 m/s, ``h`` 5 mm), ``e^20``, millions of
  seconds. Encoder jitter of +-2 counts at 1 mm moves the distance by at most 4 mm from any
  earlier value, so ``S <= 4 mm < h``: never a start. A real start is taken once the carrier has
  covered ``h`` plus the drift (a 0.5 m/s^2 ramp: after 0.19 s and 9 mm).
  A *clean* sensor (exact zeros for `StandstillThresholds.quiet_s` before the first motion) has
  no noise to reject: its start is taken after ``clean_start_distance_m`` (0.1 mm) without
  drift, so that the legs start with the carrier as the offline plan does.
- **Stop** (moving -> standing): exact zeros for ``zero_dwell_s`` (a clean sensor says
  stationary at once, 10 ms by default), or the one-sided CUSUM of the shortfall
  ``Q = max(0, Q + delta_stop dt - x)`` reaching ``stop_distance_m`` (a noisy sensor, or a
  carrier going backwards: about ``stop_distance_m / delta_stop`` = 0.1 s after the stop).

The start and stop tests differ (hysteresis): between them the detector keeps its state.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

from .._checks import check_positive
from ..errors import InputValueError

__all__ = ["StandstillDetector", "StandstillThresholds"]


@dataclass(frozen=True)
class StandstillThresholds:
    """The detector's thresholds (module docstring); every one > 0.

    Attributes
    ----------
    start_drift_mps : float
        ``delta``, m/s: the start CUSUM's downward drift (speeds below it never start the legs).
    start_distance_m : float
        ``h``, m: the start CUSUM's threshold.
    clean_start_distance_m : float
        The start threshold of a clean sensor (no drift), m.
    quiet_s : float
        Exact zeros for this long before the first motion make the sensor clean, s.
    stop_drift_mps : float
        The stop CUSUM's speed, m/s (slower counts as stopped).
    stop_distance_m : float
        The stop CUSUM's threshold, m.
    zero_dwell_s : float
        Exact zeros for this long say stationary, s.
    """

    start_drift_mps: float = 0.02
    start_distance_m: float = 0.005
    clean_start_distance_m: float = 1e-4
    quiet_s: float = 0.1
    stop_drift_mps: float = 0.02
    stop_distance_m: float = 0.002
    zero_dwell_s: float = 0.01

    def __post_init__(self):
        for item in fields(self):
            unit = item.name.rsplit("_", 1)[-1].replace("mps", "m/s")
            check_positive(getattr(self, item.name), item.name.replace("_", " "), unit)

    @classmethod
    def gnss_10hz(cls) -> "StandstillThresholds":
        """Thresholds for a speed updated at 10 Hz and held between updates (GNSS) in a faster loop.

        The held noise is correlated over the hold ``T`` = 0.1 s, so the false-start exponent is
        ``2 delta h / (sigma^2 T)``, not ``/ (sigma^2 dt)``: 100x smaller at 1 kHz with the defaults
        (94 % of a minute standing at sigma 0.1 m/s). ``h`` 0.25 m and ``delta`` 0.04 m/s bring it
        back to the defaults' 20 at sigma 0.1 m/s (a minute standing, tested), at the price of a
        later start (about 1 s and 0.3 m on a 0.5 m/s^2 ramp).
        """
        return cls(start_drift_mps=0.04, start_distance_m=0.25)

    @classmethod
    def of(cls, value) -> "StandstillThresholds":
        """Thresholds from None (the defaults), an instance, a mapping of field -> value, or a preset's name.

        Presets: ``"gnss-10hz"`` (`gnss_10hz`).
        """
        if value is None:
            return cls()
        if isinstance(value, cls):
            return value
        if isinstance(value, str):
            if value not in _PRESETS:
                raise InputValueError(f"standstill preset {value!r} is not known; use {', '.join(sorted(_PRESETS))}")
            return getattr(cls, _PRESETS[value])()
        if isinstance(value, dict):
            unknown = sorted(set(value) - {f.name for f in fields(cls)})
            if unknown:
                raise InputValueError(f"standstill: unknown threshold(s) {', '.join(unknown)}; use "
                                      f"{', '.join(f.name for f in fields(cls))}")
            return cls(**value)
        raise InputValueError(f"standstill {value!r} must be a StandstillThresholds, a mapping of its fields "
                              f"or a preset ({', '.join(sorted(_PRESETS))})")


#: Named threshold presets (`StandstillThresholds.of`): name -> the classmethod that makes them.
_PRESETS = {"gnss-10hz": "gnss_10hz"}


class StandstillDetector:
    """Moving or standing, from the carrier's distance increments (module docstring).

    Attributes
    ----------
    moving : bool
        The detector's state.
    rise_m, fall_m : float
        The start and stop CUSUMs, m.
    covered_m : float
        The distance covered since the start CUSUM last left 0, m (what the legs make up at a start).
    quiet_s, zero_s : float
        How long the sensor has given exact zeros, s (``quiet_s`` while standing, before any motion).
    clean : bool
        The start under way is a clean sensor's (latched at its first increment after a quiet spell).
    """

    def __init__(self, thresholds: StandstillThresholds):
        self.thresholds = thresholds
        self.reset(moving=False)

    def reset(self, *, moving: bool) -> None:
        """Standing (or moving), with both CUSUMs at 0 and no quiet time yet."""
        self.moving = moving
        self.rise_m = self.fall_m = self.covered_m = 0.0
        self.quiet_s = self.zero_s = 0.0
        self.clean = False

    def update(self, increment_m: float, exact_zero: bool, dt: float) -> bool:
        """One tick: the increment (m), whether the sensor gave an exact zero, ``dt`` (s); True if the state changed."""
        limits = self.thresholds
        self.zero_s = self.zero_s + dt if exact_zero else 0.0
        if not self.moving:
            if exact_zero:
                self.quiet_s += dt
            else:
                if self.rise_m == 0.0:
                    self.clean = self.quiet_s >= limits.quiet_s
                self.quiet_s = 0.0
            drift = 0.0 if self.clean else limits.start_drift_mps
            self.rise_m = max(0.0, self.rise_m + increment_m - drift * dt)
            self.covered_m = self.covered_m + increment_m if self.rise_m > 0.0 else 0.0
            if self.rise_m == 0.0:
                self.clean = False
            threshold = limits.clean_start_distance_m if self.clean else limits.start_distance_m
            if self.rise_m >= threshold:
                self.moving, self.fall_m = True, 0.0
                return True
            return False
        self.fall_m = max(0.0, self.fall_m + limits.stop_drift_mps * dt - increment_m)
        if self.zero_s >= limits.zero_dwell_s or self.fall_m >= limits.stop_distance_m:
            self.moving, self.rise_m, self.covered_m, self.clean = False, 0.0, 0.0, False
            self.quiet_s = self.zero_s
            return True
        return False
