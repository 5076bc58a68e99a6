"""Speed profiles: reading CSV files (every check and its message), other forms, `ramp_profile`."""

from __future__ import annotations

import tracemalloc
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gaitdata import trajectory as tr
from gaitdata.errors import InputValueError
from gaitdata.scaling import trapezoid
from gaitdata.trajectory.hermite import hermite_value
from gaitdata.trajectory.profiles import SpeedProfile


@pytest.mark.parametrize("text, fragment", [
    ("time_s,speed\n0,1\n", "needs columns time_s and speed_mps (or speed_kmh); it has time_s, speed"),
    ("speed_mps\n1\n2\n", "has no time_s column; it has speed_mps"),
    ("time_s,speed_mps\n0,1\n1,fast\n", "speed_mps in data row 2 is 'fast', not a finite number"),
    ("time_s,speed_mps\n0,1\n1,1_0\n", "speed_mps in data row 2 is '1_0', not a finite number"),
    ("time_s,speed_mps\n0,1\n1,\n", "speed_mps in data row 2 is nan, not a finite number"),
    ("time_s,speed_mps\n0,1\n1\n", "speed_mps in data row 2 is nan, not a finite number"),
    ("time_s,speed_mps\n0,1\n,2\n", "time_s in data row 2 is nan, not a finite number"),
    ("time_s,speed_mps\n0,1\n1,inf\n", "speed_mps in data row 2 is inf, not a finite number"),
    ("time_s,speed_mps\n0,1\n1,-2\n", "-2 m/s in row 2 is negative"),
    ("time_s,speed_mps\n0,1\n0,2\n", "time 0 s in row 2 does not increase (previous 0 s)"),
    ("time_s,speed_mps\n0,1\n2,3\n1,4\n", "time 1 s in row 3 does not increase (previous 2 s)"),
    ("time_s,speed_mps\n", "no rows"),
    ("", "cannot be read as CSV: No columns to parse from file"),
    ("# only a comment\n", "cannot be read as CSV"),
    ("time_s,speed_mps\n0,1\n1,2,3\n", "cannot be read as CSV: Expected 2 fields in line 3, saw 3"),
    # issue 8: two units that disagree, a column named twice, a number too large for a float
    ("time_s,speed_mps,speed_kmh\n0,1,9\n1,2,9\n",
     "speed_mps 1.0 and speed_kmh 9.0 (= 2.5 m/s) disagree in data row 1; give one speed column"),
    ("time_s,speed_mps,speed_mps\n0,1,1\n1,2,2\n", "names column speed_mps more than once"),
    ("time_s,speed_mps\n0,1\n1," + "1" * 400 + "\n", "speed_mps in data row 2 is '111111111111...' (too large"),
    # issue 8: a step in the speed is refused, naming the rows (the legs would jump)
    ("time_s,speed_mps\n0,0\n0.0000001,2\n", "rows 1-2), an acceleration of 3e+07 m/s^2"),
])
def test_bad_speed_profile_files(tmp_path, text, fragment):
    path = tmp_path / "profile.csv"
    path.write_text(text)
    with pytest.raises(InputValueError) as caught:
        tr.read_speed_profile(path)
    assert fragment in str(caught.value)
    assert str(path) in str(caught.value)


def test_undecodable_file_and_missing_file(tmp_path):
    path = tmp_path / "bin.csv"
    path.write_bytes(b"time_s,speed_mps\n0,\xff\xfe\n")
    with pytest.raises(InputValueError, match="cannot be read as CSV: 'utf-8' codec can't decode byte 0xff"):
        tr.read_speed_profile(path)
    with pytest.raises(InputValueError, match="not found"):
        tr.read_speed_profile(tmp_path / "absent.csv")
    with pytest.raises(InputValueError, match="is a directory; give a CSV file"):
        tr.read_speed_profile(tmp_path)


@pytest.mark.parametrize("text, times, speeds", [
    ("# a comment\ntime_s,speed_kmh\n0,0\n2,5\n", [0.0, 2.0], [0.0, 5 / 3.6]),
    ("time_s , speed_mps \n 0 , 1 \n 1 , 2 \n", [0.0, 1.0], [1.0, 2.0]),
    ("time_s,speed_mps\n0,1 # trailing comment\n\n1,2\n", [0.0, 1.0], [1.0, 2.0]),
    ("speed_mps,time_s,note\n1,0,a\n2,1,b\n", [0.0, 1.0], [1.0, 2.0]),
    ("time_s,speed_mps,speed_kmh\n0,1,3.6\n1,2,7.2\n", [0.0, 1.0], [1.0, 2.0]),   # both, agreeing
    ("\ufefftime_s,speed_mps\r\n0,+1\r\n1,.5e0\r\n", [0.0, 1.0], [1.0, 0.5]),
])
def test_good_speed_profile_files(tmp_path, text, times, speeds):
    path = tmp_path / "p.csv"
    path.write_text(text, encoding="utf-8", newline="")
    profile = tr.read_speed_profile(path)
    assert isinstance(profile, tr.SpeedProfile)
    np.testing.assert_allclose(profile.time_s, times)
    np.testing.assert_allclose(profile.speed_mps, speeds, rtol=1e-15)
    np.testing.assert_array_equal(profile["speed_mps"], profile.speed_mps)
    assert profile.columns == ("time_s", "speed_mps") and len(profile) == 2


def test_other_forms_of_a_profile():
    pair = tr.as_speed_profile(([0.0, 2.0], [1.0, 3.0]))
    mapping = tr.as_speed_profile({"time_s": [0.0, 2.0], "speed_kmh": [3.6, 10.8]})
    again = tr.as_speed_profile(pair)
    for profile in (pair, mapping, again):
        np.testing.assert_allclose(profile.speed_at([-1.0, 0.0, 1.0, 2.0, 5.0]), [1.0, 1.0, 2.0, 3.0, 3.0])
    constant = tr.as_speed_profile(1.5)
    assert len(constant) == 1 and constant.speed_mps[0] == 1.5
    with pytest.raises(InputValueError, match="speed profile dict needs a time_s column"):
        tr.as_speed_profile({"speed_mps": [1.0]})
    with pytest.raises(InputValueError, match="speed profile dict needs time_s and speed_mps"):
        tr.as_speed_profile({"time_s": [1.0]})
    with pytest.raises(InputValueError, match="2 times but 1 speeds"):
        tr.as_speed_profile(([0.0, 1.0], [1.0]))
    with pytest.raises(InputValueError, match="speed -2 m/s in row 1 is negative"):
        tr.as_speed_profile(([0.0], [-2.0]))


def test_a_dataframe_is_a_profile_when_pandas_is_installed():
    try:
        import pandas as pd
    except ImportError:  # the runtime needs no pandas; then a DataFrame cannot be made either
        with pytest.raises(ImportError):
            tr.SpeedProfile([0.0], [1.0]).to_frame()
        return
    frame = pd.DataFrame({"time_s": [0.0, 1.0], "speed_kmh": [0.0, 7.2]})
    np.testing.assert_allclose(tr.as_speed_profile(frame).speed_mps, [0.0, 2.0])
    with pytest.raises(InputValueError, match="speed profile DataFrame needs time_s and speed_mps"):
        tr.as_speed_profile(pd.DataFrame({"t": [0.0]}))
    back = tr.ramp_profile(1.0).to_frame()
    assert list(back.columns) == ["time_s", "speed_mps"]


def test_startup_profile_reaches_5_kmh_within_1_m(model):
    """The Euro NCAP-style start: standing to 5 km/h over 1 m, continuous from rest."""
    profile = tr.ramp_profile(5 / 3.6, distance_m=1.0, start_s=0.5, hold_s=2.0)
    change = (profile.time_s >= 0.5) & (profile.time_s <= profile.time_s[-2])
    distance = trapezoid(profile.speed_mps[change], profile.time_s[change])
    assert distance == pytest.approx(1.0, rel=1e-3)
    trajectory = tr.plan_trajectory(model, profile, 1000)
    assert trajectory.speed_mps[-1] == pytest.approx(5 / 3.6)
    before = trajectory.time_s < 0.5
    assert all((trajectory[c][before] == 0.0).all() for c in tr.COLUMNS[3:])


def test_ramp_profile_checks_and_stops():
    stop = tr.ramp_profile(0.0, start_speed_mps=2.0, distance_m=2.0, start_s=0.0, hold_s=1.0, points=11)
    assert stop.speed_mps[0] == 2.0 and stop.speed_mps[-1] == 0.0
    assert stop.time_s[-2] == pytest.approx(2.0 * 2.0 / 2.0)  # T = 2 d / (v0 + v1)
    with pytest.raises(InputValueError, match="not both 0"):
        tr.ramp_profile(0.0)
    with pytest.raises(InputValueError, match="distance"):
        tr.ramp_profile(1.0, distance_m=-1.0)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(rows=st.lists(st.tuples(st.floats(allow_nan=True, allow_infinity=True, width=64),
                               st.floats(allow_nan=True, allow_infinity=True, width=64)), min_size=0, max_size=6))
def test_any_profile_rows_are_a_checked_profile_or_one_clear_error(tmp_path, rows):
    """Fuzzed rows (issue 8): either a profile whose speed stays within its rows and >= 0, or an
    InputValueError naming the file; never another exception.
    """
    path = tmp_path / "fuzz.csv"
    path.write_text("time_s,speed_mps\n" + "".join(f"{t!r},{v!r}\n" for t, v in rows))
    try:
        profile = tr.read_speed_profile(path)
    except InputValueError as exc:
        assert str(path) in str(exc)
        return
    t = np.linspace(profile.time_s[0] - 1.0, profile.time_s[-1] + 1.0, 2001)
    v = profile.speed_at(t)
    assert np.isfinite(v).all() and v.min() >= 0.0 and v.max() <= profile.speed_mps.max() + 1e-9
    assert profile.peak_acceleration()[0] <= tr.MAX_ACCEL_MPS2


def _rows_file(path, rows: int) -> None:
    times = np.arange(rows) * 0.01
    speeds = 1.0 + 0.2 * np.sin(times)
    with open(path, "w", encoding="utf-8") as handle:
        handle.write("time_s,speed_mps,comment\n")
        for begin in range(0, rows, 50_000):
            part = slice(begin, begin + 50_000)
            handle.write("".join(f"{t:.2f},{v:.6f},x\n" for t, v in zip(times[part], speeds[part])))


def test_reading_a_profile_costs_little_memory_per_row(tmp_path):
    """Issue 16 item 5: a long profile is read and checked with under 200 bytes a row at the peak (main: 490).

    50,000 rows rather than the issue's 200,000: the reader's peak per row is the same figure at either length
    (138.1 and 138.0 bytes, 138.2 at 25,000: what a row costs, not a fixed part spread over the rows), while
    the traced read of 200,000 rows was most of this test's 4.1 CPU-s (tracemalloc slows the read about sixfold).
    """
    path = tmp_path / "long.csv"
    rows = 50_000
    _rows_file(path, rows)
    tracemalloc.start()
    try:
        profile = tr.read_speed_profile(path)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert len(profile) == rows
    assert peak / rows < 200, f"{peak / rows:.0f} bytes a row"


def test_a_profile_beyond_the_row_cap_is_refused_in_one_line(tmp_path, monkeypatch):
    """Issue 16 item 5: more rows than MAX_PROFILE_ROWS (or more bytes than MAX_PROFILE_BYTES): one line, the cap."""
    from gaitdata.trajectory import profiles

    path = tmp_path / "long.csv"
    _rows_file(path, 1001)
    monkeypatch.setattr(profiles, "MAX_PROFILE_ROWS", 1000)
    with pytest.raises(InputValueError, match="more than 1000 rows; at most 1000 are read") as caught:
        profiles.read_speed_profile(path)
    assert "\n" not in str(caught.value)
    monkeypatch.setattr(profiles, "MAX_PROFILE_BYTES", 1000)
    with pytest.raises(InputValueError, match=r"bytes; at most 1000 are read"):
        profiles.read_speed_profile(path)


def test_a_profile_of_exactly_the_row_cap_is_read(tmp_path, monkeypatch):
    """The cap is a most: a file of exactly MAX_PROFILE_ROWS rows (here patched to 1000) is read whole."""
    from gaitdata.trajectory import profiles

    path = tmp_path / "exact.csv"
    _rows_file(path, 1000)
    monkeypatch.setattr(profiles, "MAX_PROFILE_ROWS", 1000)
    assert len(profiles.read_speed_profile(path)) == 1000


def test_an_overflowing_profile_is_refused_not_an_internal_error(tmp_path):
    """Issue 16 item 23: `0,0 / 0.5,1e308` overflows the cubic (its peak acceleration is NaN): refused by name."""
    path = tmp_path / "p.csv"
    path.write_text("time_s,speed_mps\n0,0\n0.5,1e308\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # and no numpy overflow warning on the way
        with pytest.raises(InputValueError, match="rows 1-2.*too large to compute"):
            tr.read_speed_profile(path)


@pytest.mark.parametrize("rows", [
    [(0.0, 1e-300), (0.5, 0.0)],                                       # rounding below 0 at 1e-316 m/s
    [(0.0, 1.348698305182413e16), (2023047457773620.0, 0.0), (4046094915547240.0, 1.348698305182413e16)],
    [(0.0, 0.0), (2023047457773620.0, 1.348698305182413e16)],          # rounding above the top row
    [(0.0, -0.0), (1.0, 0.0)],                                         # a row of -0
])
def test_a_profile_never_leaves_its_rows_range_or_goes_below_zero(rows):
    """Issue 16 item 23: the speed between two rows stays between them and >= 0 (never -0.0) at any scale."""
    profile = tr.as_speed_profile(tuple(np.array(rows).T))
    t = np.concatenate([np.linspace(rows[0][0] - 1.0, rows[-1][0] + 1.0, 20001), profile.time_s])
    v = profile.speed_at(t)
    assert np.isfinite(v).all() and not np.signbit(v).any()
    assert v.min() >= min(s for _, s in rows) and v.max() <= max(s for _, s in rows)


@pytest.mark.parametrize("profile, fragment", [
    (np.ma.array([1.0, 1.2], mask=[True, False]), "has masked (missing) entries"),
    ((np.ma.array([0.0, 2.0], mask=[False, True]), [1.0, 1.0]), "times [0.0 --] has masked"),
    (([0.0, [1.0]], [1.0, 1.0]), "are not a 1-d sequence of real numbers"),
    ((np.array([0, 1], dtype="m8[s]"), [1.0, 1.0]), "are not a 1-d sequence of real numbers"),
    (True, "is not a speed in m/s"),
    (np.timedelta64(1, "s"), "is not a speed in m/s"),
    (10 ** 400, "is not a speed in m/s"),
], ids=["masked", "masked times", "ragged times", "timedelta64 times", "True", "timedelta64", "10**400"])
def test_odd_python_speed_profiles_are_one_clear_error(model, profile, fragment):
    """Issue 16 item 13: masked arrays (a RecursionError before), time spans, ragged lists, True (1 m/s before)."""
    with pytest.raises(InputValueError) as caught:
        tr.plan_trajectory(model, profile, 10, duration_s=1.0)
    assert fragment in str(caught.value) and "\n" not in str(caught.value)


def test_a_profile_through_a_denormal_speed_is_planned(model):
    """Found by the fuzz: a row of 2.2e-309 m/s put grid nodes 1e-311 m/s apart; the interpolation weights were
    NaN and the planner hung. Nodes closer than 1e-9 m/s are one node now: a finite, checked plan.
    """
    profile = ([0.32036282839373653, 1.823356246029418, 3.213356246029418], [0.5100477079, 2.225073858507203e-309, 0])
    trajectory = tr.plan_trajectory(model, profile, 20)
    assert np.isfinite(trajectory.to_numpy()).all() and len(trajectory) == 64


def test_a_two_row_profile_whose_given_accelerations_dip_below_zero_is_refused():
    """Two rows (0.1 m/s at -2 m/s^2, then 0 m/s): the cubic between them falls below 0, refused naming the rows."""
    from gaitdata.trajectory.profiles import SpeedProfile

    with pytest.raises(InputValueError, match="between rows 1 and 2 the speed would fall to"):
        tr.as_speed_profile(SpeedProfile([0.0, 1.0], [0.1, 0.0], [-2.0, 0.0]))


def test_a_motion_without_start_or_stop_has_no_jerk():
    """A constant-speed motion profile (no start, no stop): its phases say a peak jerk of 0 and no start or stop."""
    _, phases = tr.motion_profile(1.2, duration_s=3.0)
    assert phases["peak_jerk_mps3"] == 0.0 and phases["start_s"] is None and phases["stop_s"] is None


def test_a_motion_s_peak_jerk_is_that_of_its_shorter_s_curve():
    """Start over 1 m and stop over 3 m at 1.2 m/s: the peak jerk is the start's 6 v / T^2, the larger of the two."""
    _, phases = tr.motion_profile(1.2, duration_s=8.0, start_distance_m=1.0, stop_distance_m=3.0)
    start = phases["start_s"][1] - phases["start_s"][0]
    stop = phases["stop_s"][1] - phases["stop_s"][0]
    assert start < stop and phases["peak_jerk_mps3"] == pytest.approx(6.0 * 1.2 / start ** 2, rel=1e-12)


def test_a_one_row_profile_has_no_acceleration():
    """A constant speed given as one row: its peak acceleration is 0 m/s^2, at row 0."""
    assert tr.as_speed_profile(1.2).peak_acceleration() == (0.0, 0)


def test_a_profile_file_over_the_readme_s_64_mb_is_refused_by_its_size(tmp_path):
    """A (sparse) profile file of 64 MiB + 1 byte, the README's limit, is refused by its size before it is read."""
    path = tmp_path / "big.csv"
    with open(path, "wb") as handle:
        handle.truncate(64 * 1024 * 1024 + 1)
    with pytest.raises(InputValueError, match=r"is 67108865 bytes; at most 67108864 are read"):
        tr.read_speed_profile(path)


def test_segment_ranges_find_a_cubic_s_overshoot_between_its_rows():
    """Rows 1 m/s at +2 m/s^2 then 1 m/s: the piece between rises to its vertex, the densely sampled maximum."""
    from gaitdata.trajectory.profiles import SpeedProfile

    profile = SpeedProfile([0.0, 0.8, 2.0], [1.0, 1.0, 1.0], [2.0, 0.0, 0.0])
    lo, hi = profile.segment_ranges()
    sampled = profile.speed_at(np.linspace(0.0, 0.8, 200001))
    assert hi[0] == pytest.approx(sampled.max(), rel=1e-9) and hi[0] > 1.2 and lo[0] == 1.0
    assert (lo[1], hi[1]) == (1.0, 1.0)


def test_the_speed_is_clipped_to_the_rows_around_each_time_as_by_bisection():
    """`speed_at` clips to the two rows around each time (the last at or before it), also just below a row."""
    rng = np.random.default_rng(5)
    for _ in range(50):
        count = int(rng.integers(2, 30))
        times = np.cumsum(rng.uniform(1e-3, 3.0, count)) + rng.uniform(-1.0, 1.0)
        speeds = np.where(rng.random(count) < 0.3, 0.0, np.abs(rng.normal(1.0, 1.0, count)))
        profile = SpeedProfile(times, speeds)
        probes = np.concatenate([rng.uniform(times[0] - 1, times[-1] + 1, 500), times,
                                 np.nextafter(times, -np.inf), np.nextafter(times, np.inf)])
        row = np.clip(np.searchsorted(times, probes, side="right") - 1, 0, count - 2)
        unclipped = hermite_value(times, speeds, profile.acceleration_mps2, probes)
        expected = np.maximum(np.clip(unclipped, np.minimum(speeds[row], speeds[row + 1]),
                                      np.maximum(speeds[row], speeds[row + 1])), 0.0) + 0.0
        got = profile.speed_at(probes)
        assert np.array_equal(got, expected) and not np.signbit(got).any()
