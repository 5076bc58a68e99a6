"""Extrema against curves whose extrema are known analytically (peaks between two samples)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gaitdata.pipeline.extrema import hip_extrema, knee_extrema, unwrap_cycle_pct, unwrap_extrema, unwrap_note

STEP_PCT = 2.0                                 # the Schwartz 2008 grid
PCT = np.arange(51) * STEP_PCT                 # 0, 2, ..., 100 % (closing sample included)
OMEGA = 2 * math.pi / 100.0                    # one cycle, rad per % cycle
AMPLITUDE_DEG = 30.0


def _cosine(peak_pct: float) -> np.ndarray:
    return AMPLITUDE_DEG * np.cos(OMEGA * (PCT - peak_pct))


@pytest.mark.parametrize("peak_pct", [91.3, 90.5, 91.9, 90.0, 56.7])
def test_cosine_peak_between_two_samples(peak_pct):
    """The parabola through the three samples around a cosine's peak finds it to 1.5e-3 % and 5e-4 deg.

    For y = A cos(w (x - x0)) sampled every h with the true peak d from the nearest sample, the
    parabola's vertex lies at d' = (h / 2) tan(w d) / tan(w h / 2) (exact). With |w d| <= w h / 2,
    |d' - d| <= d (w h / 2)^2 / 3 <= 1 % x 0.0628^2 / 3 = 1.3e-3 % of the cycle; the vertex value
    misses A by at most the quartic Taylor term, A (w h)^4 / 24 = 3.1e-4 deg. The nearest sample
    alone would be up to 1 % (half a step) late or early.
    """
    found = hip_extrema(PCT, _cosine(peak_pct), flexion_search_pct=(55.0, 100.0))
    nearest = STEP_PCT * round(peak_pct / STEP_PCT)
    d = peak_pct - nearest
    expected = nearest + (STEP_PCT / 2) * math.tan(OMEGA * d) / math.tan(OMEGA * STEP_PCT / 2)
    assert found["hip_flexion_pct"] == pytest.approx(expected, abs=1e-9)
    assert found["hip_flexion_pct"] == pytest.approx(peak_pct, abs=1.5e-3)
    assert found["hip_flexion_deg"] == pytest.approx(AMPLITUDE_DEG, abs=5e-4)
    # the trough half a cycle away, found the same way
    assert found["hip_extension_pct"] == pytest.approx((peak_pct - 50.0) % 100.0, abs=1.5e-3)
    assert found["hip_extension_deg"] == pytest.approx(-AMPLITUDE_DEG, abs=5e-4)


def test_hip_flexion_is_the_swing_peak_not_a_higher_early_stance_peak():
    """A thigh curve can peak twice; flexion is the maximum in 55-100 %, not the global one."""
    y = 20 * np.cos(OMEGA * (PCT - 85.0)) + 16 * np.exp(-((PCT - 4.0) / 4.0) ** 2)
    assert np.argmax(y) * STEP_PCT < 10          # the global maximum is the early-stance bump
    found = hip_extrema(PCT, y)
    assert found["hip_flexion_pct"] == pytest.approx(85.0, abs=0.01)


# A knee curve built of half-cosines between knots (cycle %, deg) that are exact extrema: the
# derivative is zero at every knot. Each half-wave's duration is proportional to the square root
# of its amplitude, so the two half-waves meeting at a knot have the same curvature there and the
# curve is symmetric about each extremum up to fourth-order terms.
_AMPLITUDES_DEG = np.array([12.0, 50.0, 58.0, 20.0])
_KNOT_DEG = np.array([20.0, 8.0, 58.0, 0.0, 20.0])
_DURATIONS = np.sqrt(_AMPLITUDES_DEG) / np.sqrt(_AMPLITUDES_DEG).sum() * 100.0
_KNOT_PCT = np.concatenate([[12.3], 12.3 + np.cumsum(_DURATIONS)])
KNEE_NAMES = ("knee_stance_flexion", "knee_stance_extension", "knee_swing_flexion", "knee_swing_extension")


def _knee(pct) -> np.ndarray:
    q = (np.asarray(pct, dtype=float) - _KNOT_PCT[0]) % 100.0 + _KNOT_PCT[0]
    out = np.empty_like(q)
    for k in range(4):
        m = (q >= _KNOT_PCT[k]) & (q < _KNOT_PCT[k + 1])
        t = (q[m] - _KNOT_PCT[k]) / _DURATIONS[k]
        out[m] = _KNOT_DEG[k] + (_KNOT_DEG[k + 1] - _KNOT_DEG[k]) * (1 - np.cos(math.pi * t)) / 2
    return out


def test_knee_reversals_of_a_curve_with_known_extrema():
    """All four knee extrema to 0.015 % and 0.008 deg, none of them on a sample.

    The bound of the cosine test with the shortest half-wave (15.3 % long, so w' = pi / 15.3 per
    %) in place of the cycle: |d' - d| <= 1 % x (w' h / 2)^2 / 3 = 0.014 %; value error at most
    (A / 2) (w' h)^4 / 24 = 0.007 deg for its 12 deg amplitude.
    """
    assert all(abs(p / STEP_PCT - round(p / STEP_PCT)) > 0.05 for p in _KNOT_PCT[:4])
    found = knee_extrema(PCT, _knee(PCT))
    for name, pct, deg in zip(KNEE_NAMES, _KNOT_PCT, _KNOT_DEG):
        assert found[f"{name}_pct"] == pytest.approx(pct % 100.0, abs=0.015), name
        assert found[f"{name}_deg"] == pytest.approx(deg, abs=0.008), name


def test_closing_sample_optional_and_bad_curves_refused():
    """The same extrema with or without the 100 % sample; short, ragged or NaN curves are refused."""
    y = _knee(PCT)
    assert knee_extrema(PCT[:-1], y[:-1]) == pytest.approx(knee_extrema(PCT, y))
    with pytest.raises(ValueError, match=">= 5"):
        knee_extrema(PCT[:4], y[:4])
    with pytest.raises(ValueError, match="uniformly"):
        knee_extrema(np.r_[PCT[:10], PCT[11:]], np.r_[y[:10], y[11:]])
    with pytest.raises(ValueError, match="NaN"):
        knee_extrema(PCT, np.where(PCT == 40, np.nan, y))


def test_unwrap_cycle_pct():
    assert unwrap_cycle_pct(3.0, 80.0) == pytest.approx(103.0)
    assert unwrap_cycle_pct(99.0, 70.0) == pytest.approx(99.0)
    assert unwrap_cycle_pct(150.0, 20.0) == pytest.approx(50.0)
    assert unwrap_cycle_pct(20.0, 20.0) == pytest.approx(120.0)   # after, not at, the event


def test_unwrap_extrema_moves_only_the_two_timings_near_the_wrap():
    """Hip flexion after hip extension, knee swing extension after swing flexion; nothing else."""
    values = {"hip_flexion_pct": 1.5, "hip_extension_pct": 55.0, "knee_swing_flexion_pct": 72.0,
              "knee_swing_extension_pct": 0.5, "knee_stance_flexion_pct": 99.0, "hip_flexion_deg": 30.0}
    out = unwrap_extrema(values)
    assert out == {**values, "hip_flexion_pct": 101.5, "knee_swing_extension_pct": 100.5}
    assert values["hip_flexion_pct"] == 1.5                            # a copy
    assert unwrap_extrema({"hip_flexion_pct": 1.5}) == {"hip_flexion_pct": 1.5}  # its partner absent
    assert "hip_extension_pct" in unwrap_note("hip_flexion_pct") and unwrap_note("hip_extension_pct") == ""


@pytest.mark.parametrize("peak_pct", [101.3, 103.9, 100.6])
def test_hip_swing_peak_past_heel_contact_is_followed_into_the_next_cycle(peak_pct):
    """A late-swing peak just after heel contact is found where it is (unwrapped past 100 %), not at the window's end.

    The search window of hip flexion ends at 100 %; the curve is still rising there, so the
    periodic search follows it into the next cycle. The old search stopped at the last sample
    before 100 % (98 % on this grid), 2-6 % early.
    """
    found = unwrap_extrema(hip_extrema(PCT, _cosine(peak_pct)))
    assert found["hip_flexion_pct"] == pytest.approx(peak_pct, abs=1.5e-3)
    assert found["hip_flexion_deg"] == pytest.approx(AMPLITUDE_DEG, abs=5e-4)


def test_knee_stance_peak_before_its_window_start_is_followed_back():
    """A window whose first sample is its maximum follows the curve back across its start (a periodic window)."""
    y = AMPLITUDE_DEG * np.cos(OMEGA * (PCT - 97.0)) + 40.0 * np.exp(-((PCT - 70.0) / 8.0) ** 2)
    found = knee_extrema(PCT, y, stance_search_pct=(0.0, 35.0))
    assert found["knee_stance_flexion_pct"] == pytest.approx(97.0, abs=0.05)
