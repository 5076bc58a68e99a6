"""The C controller against GaitController on the same compact table, and fuzzed under the sanitizers."""

from __future__ import annotations

import functools
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

from gaitdata.exports import write_table
from gaitdata.scenarios import presets
from gaitdata.trajectory import JOINT_RANGE_DEG
from gaitdata.trajectory.output import JOINTS

RATE_HZ = 1000.0
DT = 1.0 / RATE_HZ
#: Largest angle difference C - Python, deg (the issue's: float64 0.01, float32 0.05).
TOLERANCE_DEG = {True: 0.01, False: 0.05}
ANGLES = slice(5, 11)
FLAGS = slice(12, 18)
VELOCITY = slice(18, 24)
ACCEL = slice(24, 30)
#: Largest feed-forward difference C - Python, as a share of the history's peak (float64, float32): the float
#: build's shape speed differenced over a tick (its rate) and over two (its change) carries float32 rounding, and
#: where a follower (limits, an emergency stand) switches from accelerating to braking, float32 may switch a tick
#: apart (its velocity then differs by up to A dt and its acceleration by up to A for that tick; measured: velocity
#: 0.0022 of the peak, acceleration 0.021). Through the walk -> run band the read speed's slew (its rate eased from
#: the last tick's, a second-order recursion) integrates float32 rounding: the float build's read speed is within
#: 1e-5 m/s of Python's (its lag and rate carried exactly, `BandSlew`), so a speed node of the table (where d2A/dv2
#: steps) may be crossed a tick apart, and a motor limit's follower switch a tick apart there (measured: acceleration
#: 0.082 of the peak, the CPFA start at 300 deg/s and 4,000 deg/s^2; double 5.6e-10).
FEED_FORWARD_SHARE = {True: {"velocity": 1e-6, "accel": 1e-4}, False: {"velocity": 5e-3, "accel": 0.1}}
FUZZ = Path(__file__).parent / "c" / "fuzz.c"
SANITIZE = ("-fsanitize=address,undefined,float-cast-overflow", "-fno-sanitize-recover=all", "-fno-omit-frame-pointer",
            "-g")


def _run_fuzz(program, seed: int, count: int) -> list:
    """The fuzz's summary words (a sanitizer report or a bad setpoint fails the run)."""
    result = subprocess.run([str(program), str(seed), str(count)], capture_output=True, text=True, timeout=600)
    assert result.returncode == 0 and not result.stderr.strip(), (result.stdout[-2000:], result.stderr[-4000:])
    return result.stdout.split()


@pytest.fixture(scope="module")
def tables(compact_adult_180cm, compact_child_115cm):
    """Compact tables of the 1.80 m adult and the 1.154 m child (the presets' mannequins)."""
    return {"adult": compact_adult_180cm, "child": compact_child_115cm}


@pytest.fixture(scope="module")
def programs(cc, tables, tmp_path_factory):
    """The driver built against each table's C files, float and double."""
    built = {}
    for population, table in tables.items():
        directory = tmp_path_factory.mktemp(f"c_{population}")
        source, _ = write_table(table, directory / "gait.c", "c")
        for double in (False, True):
            built[population, double] = cc.build([source, cc.driver], directory / f"driver{int(double)}",
                                                 double=double)
    return built


def _speeds(profile, duration_s: float, rate_hz: float = RATE_HZ) -> np.ndarray:
    times = np.arange(1, int(round(duration_s * rate_hz)) + 1) / rate_hz
    return np.asarray(profile.speed_at(times), dtype=float)


def _speed_ticks(speeds, dt: float = DT) -> list:
    return [("s", dt, float(v)) for v in speeds]


def _preset_histories() -> list:
    """Every preset's speed profile, fed as a measured speed at 1 kHz."""
    out = []
    for preset in presets():
        profile, phases = preset.profile()
        population = preset.target_class
        out.append((f"preset {preset.name}", population,
                    [("init", 0.0), *_speed_ticks(_speeds(profile, phases["duration_s"]))]))
    return out


def _histories() -> list:
    """The 20+ histories: every preset, noise, dropouts, stops, emergency stops, faults, limits, distance input."""
    rng = np.random.default_rng(15)
    cpna, _ = next(p for p in presets() if p.name == "euroncap-cpna").profile()
    cpfa, _ = next(p for p in presets() if p.name == "euroncap-cpfa").profile()
    walk = _speeds(cpna, 5.0)
    fast = _speeds(cpfa, 4.0)
    out = _preset_histories()
    distance = np.cumsum(walk) * DT
    out.append(("encoder distance, 1 mm counts", "adult",
                [("init", 0.25), *[("d", DT, float(np.round(x * 1000.0) / 1000.0)) for x in distance]]))
    out.append(("speed noise 0.05 m/s", "adult", [("init", 0.0), *_speed_ticks(fast + rng.normal(0, 0.05, fast.size))]))
    out.append(("standstill noise 0.1 m/s", "child", [("init", 0.0), *_speed_ticks(rng.normal(0, 0.1, 4000))]))
    held_noise = np.repeat(rng.normal(0.0, 0.1, 30), 100)      # a 10 Hz speed held at 1 kHz, then a start
    held_start = np.repeat(np.minimum(np.arange(1, 31) * 0.05, 1.2), 100)
    out.append(("standstill preset gnss-10hz: held noise, then a held ramp", "adult",
                [("gnss10",), ("init", 0.0), *_speed_ticks(np.concatenate([held_noise, held_start]))]))
    jitter = rng.integers(-2, 3, 3000) * 0.001
    out.append(("encoder jitter +-2 counts", "adult", [("init", 0.0), *[("d", DT, float(x)) for x in jitter]]))
    held = walk.copy()
    for start in range(1200, 4800, 700):
        held[start:start + 40] = held[start]          # the sensor repeats its last value
    dropout = _speed_ticks(held[:2000]) + [("s", 0.02, float(held[2000]))] + _speed_ticks(held[2001:])
    out.append(("dropouts: held readings and a 20 ms gap", "adult", [("init", 0.0), *dropout]))
    out.append(("emergency hold, with limits", "adult",
                [("limits", 400.0, 8000.0), ("init", 0.0), *_speed_ticks(walk[:2500]), ("hold",),
                 *_speed_ticks(walk[2500:3000])]))
    out.append(("emergency hold at 20 deg/s^2: joints stop at their ranges", "adult",
                [("elimits", 1e6, 20.0), ("init", 0.1), *_speed_ticks(fast[:2500]), ("hold",), *[("n", DT)] * 3000]))
    out.append(("emergency stand 0.3 s", "adult",
                [("init", 0.0), *_speed_ticks(fast[:2500]), ("stand", 0.3), *[("n", DT)] * 600]))
    out.append(("emergency stand, own limits", "child",
                [("limits", 500.0, 10000.0), ("elimits", 300.0, 3000.0), ("init", 0.0),
                 *_speed_ticks(walk[:2300]), ("stand", 0.4), *[("n", DT)] * 700]))
    out.append(("stop() with no input", "adult",
                [("init", 0.0), *_speed_ticks(walk[:1000]), ("stop", 0.0), *[("n", DT)] * 1500]))
    # at a steady speed the tracked acceleration is ~1e-12 m/s^2 of either sign: the stop is continuous in it
    out.append(("stop() at a steady speed", "adult",
                [("init", 0.0), *_speed_ticks(walk[:3500]), ("stop", 0.0), *_speed_ticks(walk[3500:4500])]))
    out.append(("stop(0.001) clamped, carrier goes on", "child",
                [("init", 0.0), *_speed_ticks(walk[:2500]), ("stop", 0.001), *_speed_ticks(walk[2500:4000]),
                 ("resume",), *_speed_ticks(walk[4000:])]))
    out.append(("motor limits 300 deg/s, 4000 deg/s^2", "adult",
                [("limits", 300.0, 4000.0), ("init", 0.0), *_speed_ticks(fast)]))
    nan_speed = _speed_ticks(walk[:2000]) + [("s", DT, float("nan"))] + _speed_ticks(walk[2001:2600])
    out.append(("fault: NaN speed", "adult", [("limits", 400.0, 8000.0), ("init", 0.0), *nan_speed]))
    jump = _speed_ticks(walk[:1800]) + [("s", DT, 9.0)] + _speed_ticks(walk[1801:2300])
    out.append(("fault: speed jump", "child", [("init", 0.0), *jump]))
    out.append(("fault: negative dt", "adult",
                [("init", 0.0), *_speed_ticks(walk[:2200]), ("s", -0.001, float(walk[2200])),
                 *_speed_ticks(walk[2201:2500])]))
    out.append(("fault: huge dt", "child",
                [("limits", 400.0, 8000.0), ("init", 0.0), *_speed_ticks(walk[:1900]), ("s", 5.0, float(walk[1900])),
                 *_speed_ticks(walk[1901:2300])]))
    out.append(("reset mid-run", "adult", [("init", 0.0), *_speed_ticks(walk[:2000]), ("reset", 1.2, 0.3),
                                           *_speed_ticks(np.full(1500, 1.2))]))
    out.append(("unfiltered", "child", [("filter", 0.0), ("init", 0.5), *_speed_ticks(walk)]))
    ramp = np.minimum(np.arange(1, 4001) * DT * 2.0, 6.5)
    out.append(("beyond the table: 0 -> 6.5 m/s", "adult", [("init", 0.0), *_speed_ticks(ramp)]))
    run = np.minimum(np.arange(1, 3001) * DT * 3.0, 3.0) + rng.normal(0, 0.02, 3000)
    out.append(("child running, noise, 500 Hz", "child", [("init", 0.0), *_speed_ticks(run[::2], dt=0.002)]))
    # the walk -> run band's slew (gaitdata.controller.band): braking through it from 8 km/h (the adult's 8 km/h
    # lies in its band), the shortest stop() there, and the table read at the tracked speed (config.band_slew 0)
    braking = np.concatenate([np.full(300, 8 / 3.6), np.maximum(0.0, 8 / 3.6 - 4.0 * DT * np.arange(1, 700))])
    for population in ("adult", "child"):
        out.append((f"band: braking at 4 m/s^2 from 8 km/h, {population}", population,
                    [("init", 0.3), ("reset", 8 / 3.6, 0.3), *_speed_ticks(braking)]))
    out.append(("band: the shortest stop() from 8 km/h", "adult",
                [("init", 0.0), ("reset", 8 / 3.6, 0.0), *_speed_ticks(braking[:100]), ("stop", 0.001),
                 *[("n", DT)] * 900]))
    out.append(("band: braking from 8 km/h, config.band_slew 0", "child",
                [("noband",), ("init", 0.3), ("reset", 8 / 3.6, 0.3), *_speed_ticks(braking)]))
    # a stop from a slowing state (GaitController.stop's shape): beyond the cubic's bound the deceleration eased off
    # first; forced eased within it (plan_safe_stop's choice); forced cubic beyond it (its deceleration clamped)
    slowing = np.concatenate([np.full(600, 1.4), 1.4 - 0.5 * DT * np.arange(1, 1001)])
    for label, command in (("beyond the cubic's bound: eased", ("stop", 6.0)),
                           ("eased as planned", ("shaped", 2.0, 1.0)),
                           ("cubic as planned, beyond its bound", ("shaped", 6.0, 0.0))):
        out.append((f"stop() slowing at 0.5 m/s^2, {label}", "adult",
                    [("init", 0.0), ("reset", 1.4, 0.0), *_speed_ticks(slowing), command, *[("n", DT)] * 2500]))
    # the held stop (SafeStop.hold_s) from a steep fall below walking, 0.4 m/s at -1 m/s^2; a hold that does not fit
    falling = np.concatenate([np.full(600, 1.4), 1.4 - 1.0 * DT * np.arange(1, 1001)])
    for label, command in (("held 0.5 s", ("held", 2.0, 1.0, 0.5)),
                           ("a hold too long: eased", ("held", 2.0, 1.0, 1.9))):
        out.append((f"stop() slowing at 1 m/s^2, {label}", "adult",
                    [("init", 0.0), ("reset", 1.4, 0.0), *_speed_ticks(falling), command, *[("n", DT)] * 2500]))
    return out


HISTORIES = _histories()
HISTORY_INDEX = {name: index for index, (name, _, _) in enumerate(HISTORIES)}
assert len(HISTORY_INDEX) == len(HISTORIES), "two histories share a name"


@pytest.fixture(scope="module")
def python_rows(cc, tables, run_once):
    """``python_rows(name)``: that history's rows through GaitController, one array.

    The Python run does not depend on the C build: it is run once (`run_once`, whichever worker asks first) for
    both the float32 and the float64 comparison (run by each, the second run was about a fifth of this file's CPU).
    """
    def rows(name: str, population: str, history) -> np.ndarray:
        return run_once(f"c-controller-python-{HISTORY_INDEX[name]}",
                        lambda directory: np.array(cc.run_python(tables[population], history)))
    return rows


@pytest.fixture(scope="module")
def history_texts(cc):
    """``history_texts(name)``: the driver's input of that history, written once for both builds (~1 CPU-s a build)."""
    return functools.cache(lambda name: cc.history_text(HISTORIES[HISTORY_INDEX[name]][2]))


@pytest.mark.parametrize("double", [False, True], ids=["float32", "float64"])
def test_c_state_is_at_most_1_kb(cc, programs, double):
    """sizeof(gd_controller), the whole state, is <= 1024 bytes in both builds."""
    line = cc.run(programs["adult", double], "size\n").split()
    assert line[0] == "size" and int(line[1]) <= 1024


def test_there_are_enough_histories():
    """At least 20 histories, every preset among them."""
    assert len(HISTORIES) >= 20
    assert sum(name.startswith("preset ") for name, _, _ in HISTORIES) == len(presets())


@pytest.mark.parametrize("double", [True, False], ids=["float64", "float32"])
@pytest.mark.parametrize("name, population, history", HISTORIES, ids=[h[0] for h in HISTORIES])
def test_c_controller_follows_the_python_controller(cc, python_rows, programs, history_texts, name, population,
                                                   history, double):
    """Every tick's six setpoints within 0.01 deg (float64) / 0.05 deg (float32); the same flags in float64."""
    python = python_rows(name, population, history)
    c = cc.run_c(programs[population, double], history_texts(name))
    assert c.shape == python.shape and (c[:, 0] == 0).all()
    difference = np.abs(c[:, ANGLES] - python[:, ANGLES])
    worst = int(np.argmax(difference.max(axis=1)))
    # (motor limits too: the float32 follower stays within 0.005 deg of Python's; main had 0.066 and a 0.1 allowance)
    assert difference.max() <= TOLERANCE_DEG[double], (name, worst, c[worst], python[worst])
    if not double:
        phase = lambda rows: rows[:, 2] + rows[:, 3]   # noqa: E731
        assert np.abs(phase(c) - phase(python)).max() <= 1e-5        # cycles: the compensated sum keeps it
    if double:
        np.testing.assert_array_equal(c[:, FLAGS], python[:, FLAGS])    # limited .. fault, every tick
        assert np.abs(c[:, 11] - python[:, 11]).max() <= 1e-9        # the measured speed
        assert np.abs(c[:, 4] - python[:, 4]).max() <= 1e-6          # the shape speed
    for name, columns in (("velocity", VELOCITY), ("accel", ACCEL)):    # the feed-forward
        scale = max(1.0, np.abs(python[:, columns]).max())
        share = np.abs(c[:, columns] - python[:, columns]).max() / scale
        assert share <= FEED_FORWARD_SHARE[double][name], (name, share, scale)
    low = min(lo for lo, _ in JOINT_RANGE_DEG.values())
    high = max(hi for _, hi in JOINT_RANGE_DEG.values())
    assert np.isfinite(c).all() and low <= c[:, ANGLES].min() and c[:, ANGLES].max() <= high


@pytest.mark.parametrize("double", [False, True], ids=["float32", "float64"])
def test_the_drivers_rows_as_doubles_are_its_text_rows(cc, programs, history_texts, double):
    """The rows the comparison reads (doubles in a file) are the driver's text rows, number for number.

    Through a NaN speed (a fault), a stop, an emergency stand, motor limits and speeds beyond the table, in both
    builds: every flag is set somewhere, so a column out of place would show.
    """
    read = {}
    for name in ("fault: NaN speed", "stop() with no input", "emergency stand 0.3 s",
                 "motor limits 300 deg/s, 4000 deg/s^2", "beyond the table: 0 -> 6.5 m/s"):
        program = programs[HISTORIES[HISTORY_INDEX[name]][1], double]
        text = cc.text_rows(cc.run(program, history_texts(name)))
        read[name] = cc.run_c(program, history_texts(name))
        assert read[name].shape == text.shape and text.shape[1] == 30, name
        np.testing.assert_array_equal(read[name], text, err_msg=name)
    flags = np.array([rows[:, FLAGS].max(axis=0) for rows in read.values()])   # history, flag
    assert (flags.max(axis=0) == 1).all()        # limited, clipped, stopping, standing, emergency, fault


@pytest.mark.parametrize("double", [False, True], ids=["float32", "float64"])
def test_c_controller_fuzz_under_sanitizers(cc, tables, tmp_path, double):
    """200,000 random inputs under ASan and UBSan: no report, every setpoint finite and in its joint's range.

    Among them NaN, inf, negative / huge / denormal dt, speeds beyond the table, commands, bad configurations.
    """
    source, _ = write_table(tables["child"], tmp_path / "gait.c", "c")
    ranges = [JOINT_RANGE_DEG[joint.split("_")[0]] for joint in JOINTS]
    fuzz = FUZZ.read_text().replace("@LOWS@", ", ".join(repr(float(lo)) for lo, _ in ranges)).replace(
        "@HIGHS@", ", ".join(repr(float(hi)) for _, hi in ranges))
    (tmp_path / "fuzz.c").write_text(fuzz)
    program = cc.build([source, tmp_path / "fuzz.c"], tmp_path / "fuzz", double=double, optimise="-O1",
                       extra=SANITIZE)
    counts = {}
    for seed in (1, 2):
        words = _run_fuzz(program, seed, 100_000)
        for key, value in zip(words[::2], words[1::2]):
            counts[key] = counts.get(key, 0) + int(value)
    assert counts["inputs"] == 200_000
    # it reached normal running as well as the faults: ticks without a fault, and emergency stops
    assert counts["ticks"] - counts["fault_ticks"] > 50_000 and counts["emergencies"] > 100


def test_the_c_example_of_driving_md_compiles_and_runs(cc, compact_adult, tmp_path):
    """docs/driving.md's complete C program: both builds, strict flags; it walks, then stands within 0.5 s."""
    text = (Path(__file__).resolve().parents[3] / "docs" / "driving.md").read_text(encoding="utf-8")
    examples = [block for block in re.findall(r"```c\n(.*?)```", text, flags=re.S) if "int main" in block]
    assert len(examples) == 1
    (tmp_path / "example.c").write_text(examples[0])
    source, _ = write_table(compact_adult, tmp_path / "gait.c", "c")
    for double in (False, True):
        program = cc.build([source, tmp_path / "example.c"], tmp_path / f"example{int(double)}", double=double)
        walking, standing = cc.run(program).splitlines()
        knee = float(re.search(r"knee_left (-?[0-9.]+) deg", walking).group(1))
        assert "speed 1.390 m/s" in walking and knee != 0.0
        seconds = float(re.search(r"after ([0-9.]+) s", standing).group(1))
        assert standing.startswith("standing 1") and seconds <= 0.5 and "knee_left 0.00 deg" in standing
    assert "| harmonics 12 / 16 / 12, cubic in speed, amplitude by formula, float32 | 52 |" in text
    assert f"{len(HISTORIES)} tick histories" in text
