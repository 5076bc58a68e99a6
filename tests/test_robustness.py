"""The fuzz: every surface, fed mostly valid input near its edges and hostile input beside it.

Nine surfaces, run in-process (``gaitdata.cli.main``, or the controller's public ``update``):
``params``, ``trajectory`` (constant speeds), speed-profile files, coefficient files (``params``,
``trajectory`` and ``validate`` on a mutated file), ``scenario run``, ``table``, ``motors`` and
`GaitController` histories. Each example is drawn *valid* (three in four, by construction: inside
the domains, accelerations below the bound, options in range, small coefficient changes) or
*hostile* (NaN, infinities, wrong units and types, broken files). A valid example must be answered
(exit 0) and its output checked: finite numbers, joint angles inside `JOINT_RANGE_DEG`, speeds inside
the profile's rows, no jump between samples, phase never going back. Any example may be refused,
but only as one ``gaitdata: error:`` line (exit 1 or 2, no traceback, no "internal error"), with
the old output file unchanged; the controller raises nothing but `InputValueError`.

``GAITDATA_FUZZ_EXAMPLES`` sets the examples per surface (default 40; ``table``, ``motors`` and
``scenario run``, each a second or more, get a quarter of it, at least 10); ``GAITDATA_FUZZ_REPORT=FILE``
writes the outcomes per surface as JSON (examples, valid, answered, refused and the accepted share).
"""

from __future__ import annotations

import collections
import contextlib
import io
import json
import math
import os
import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gaitdata import GaitModel
from gaitdata import document as coefficient_file
from gaitdata.cli import main
from gaitdata.errors import InputValueError
from gaitdata.trajectory import JOINT_RANGE_DEG

REPO = Path(__file__).resolve().parents[1]
COEFFICIENTS = REPO / "data" / "fitted" / "gaitdata-coefficients.json"
EXAMPLES = int(os.environ.get("GAITDATA_FUZZ_EXAMPLES", "40"))
DOCUMENT_TEXT = COEFFICIENTS.read_text(encoding="utf-8")
DOCUMENT = json.loads(DOCUMENT_TEXT)
MODEL = GaitModel(DOCUMENT, path=COEFFICIENTS)


def _fuzz(share: float = 1.0):
    """Hypothesis settings of one surface: ``share`` of `EXAMPLES` (at least 10)."""
    return settings(max_examples=max(10, int(EXAMPLES * share)), deadline=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow,
                                           HealthCheck.data_too_large])


#: Three valid examples in four (by construction); the outcome counts say what was accepted.
KIND = st.sampled_from(["valid", "valid", "valid", "hostile"])
#: Fastest joint motion the models make, deg/s (a knee at the top of running is about 1,000): a step
#: between two samples beyond this x the sample time is a jump.
MAX_JOINT_SPEED_DPS = 3000.0
#: Stride frequency bound, Hz: the phase never advances faster.
MAX_STRIDE_HZ = 3.0

OUTCOMES: collections.Counter = collections.Counter()


@pytest.fixture(scope="module", autouse=True)
def _outcome_report():
    """Write the outcome counts per surface (``GAITDATA_FUZZ_REPORT``) when the module is done."""
    yield
    target = os.environ.get("GAITDATA_FUZZ_REPORT")
    if not target:
        return
    surfaces: dict = {}
    for (surface, kind, outcome), count in sorted(OUTCOMES.items()):
        entry = surfaces.setdefault(surface, {"examples": 0, "valid": 0, "hostile": 0, "answered": 0,
                                              "refused": 0, "valid_answered": 0})
        entry["examples"] += count
        entry[kind] += count
        entry["answered" if outcome == "answered" else "refused"] += count
        if kind == "valid" and outcome == "answered":
            entry["valid_answered"] += count
    for entry in surfaces.values():
        entry["accepted_share"] = round(entry["answered"] / entry["examples"], 3)
    Path(target).write_text(json.dumps(surfaces, indent=1, sort_keys=True) + "\n", encoding="utf-8")


@pytest.fixture(scope="module")
def model():
    return MODEL


# -- running a command and judging what it did ---------------------------------------------------

def _run(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            status = main(argv)
        except SystemExit as exc:  # argparse's own usage errors
            status = exc.code if isinstance(exc.code, int) else 2
    return status, out.getvalue(), err.getvalue()


def _judge(surface: str, kind: str, status: int, out: str, err: str) -> bool:
    """Count the outcome; answered (True) with only ``gaitdata:`` lines on stderr, or one error line (False).

    A valid example must be answered.
    """
    OUTCOMES[(surface, kind, "answered" if status == 0 else "refused")] += 1
    assert "Traceback" not in err and "Traceback" not in out
    assert "internal error" not in err, err  # the CLI's last-resort guard means a bug was hit
    assert ".py:" not in err, err            # a raw Python warning (issue 16 item 21)
    lines = [line for line in err.splitlines() if line.strip()]
    assert all(line.startswith("gaitdata: ") for line in lines), err
    if status == 0:
        assert not any(line.startswith("gaitdata: error: ") for line in lines), err
        return True
    assert kind != "valid", f"a valid input was refused: {err}"
    assert status in (1, 2), (status, err)
    errors = [line for line in lines if line.startswith("gaitdata: error: ")]
    assert len(errors) == 1 and lines[-1] == errors[0], err
    return False


def _check_setpoints_csv(path: Path, *, speeds: tuple[float, float] | None = None) -> None:
    """Finite, joint angles in range, speed >= 0 (and inside the profile's rows), no jump, phase never back."""
    data = _read_csv(path)
    assert data.size > 0
    for name in data.dtype.names:
        assert np.isfinite(data[name]).all(), name
        joint = name.split("_")[0]
        if joint in JOINT_RANGE_DEG and name.endswith("_deg"):
            lo, hi = JOINT_RANGE_DEG[joint]
            assert lo <= data[name].min() and data[name].max() <= hi, name
    assert (data["speed_mps"] >= 0).all() and not np.signbit(data["speed_mps"]).any()
    if speeds is not None:
        assert speeds[0] - 1e-6 <= data["speed_mps"].min() and data["speed_mps"].max() <= speeds[1] + 1e-6
    if data.size > 1:
        dt = float(data["time_s"][1] - data["time_s"][0])
        assert (np.diff(data["phase"]) >= -1e-6).all()
        assert np.diff(data["phase"]).max() <= MAX_STRIDE_HZ * dt + 1e-5
        for name in data.dtype.names:
            if name.endswith("_deg"):
                assert np.abs(np.diff(data[name])).max() <= MAX_JOINT_SPEED_DPS * dt + 2e-6, name


def _read_csv(path: Path) -> np.ndarray:
    """A CSV written by gaitdata as a structured array: ``#`` lines (metadata, a note) skipped, the header named."""
    lines = [line for line in path.read_text(encoding="utf-8").splitlines() if not line.startswith("#")]
    return np.atleast_1d(np.genfromtxt(io.StringIO("\n".join(lines) + "\n"), delimiter=",", names=True))


def _check_params_json(text: str, *, refit: bool) -> None:
    from gaitdata.parameters import PHYSICAL_RANGES, unit_of

    payload = json.loads(text)
    values = payload["values"]
    for name, value in values.items():
        assert value is not None and math.isfinite(value), name
        unit = unit_of(name)
        if unit in PHYSICAL_RANGES:
            lo, hi = PHYSICAL_RANGES[unit]
            assert lo <= value <= hi, (name, value)
    if refit and not payload.get("extrapolated"):
        product = values["step_length_m"] * values["step_frequency_steps_per_s"]
        assert abs(product / payload["speed_mps"] - 1) <= 0.03


# -- speeds near the edges of the domains ----------------------------------------------------------

#: Where a valid speed is drawn: standing, the rule changes (domains' ends, the walk -> run band), inside.
WHERE = st.sampled_from(["zero", "walk_lo", "walk_top", "run_lo", "top", "inside", "inside", "inside"])


def _edges(model, population: str, height_cm) -> dict:
    legs = {g: model.leg_length_m(population=population, gait=g, height_cm=height_cm)
            for g in model.gaits(population=population)}
    domains = {g: model.speed_domain_mps(population=population, gait=g, leg_length_m=legs[g]) for g in legs}
    return {"zero": 0.0, "walk_lo": domains["walk"][0], "walk_top": domains["walk"][1],
            "run_lo": domains["run"][0], "top": domains["run"][1]}


def _valid_speed(model, where: str, fraction: float, population: str, height_cm) -> float:
    edges = _edges(model, population, height_cm)
    return fraction * edges["top"] if where == "inside" else edges[where]


NUMBER_TEXTS = st.sampled_from([
    "1.2", "0.8", "1.39", "2.5", "4", "0", "-1", "-0", "nan", "NaN", "inf", "-inf", "1e308", "-1e308", "1e-308",
    "0_5", "1,2", " 1.2 ", "abc", "", "1.2.3", "0x10", "1e5", "9" * 400, "True", "5e-324", "2.06", "0.51", "6.5",
])
CHOICES = {
    "--population": st.sampled_from(["adult", "child", "robot", ""]),
    "--gait": st.sampled_from(["auto", "walk", "run", "crawl"]),
    "--model": st.sampled_from(["refit", "yi2013", "best"]),
}
HEIGHTS = st.sampled_from([None, "100", "115.4", "150", "180", "200"])
HOSTILE_SIZES = st.sampled_from([None, ("--height-cm", "180"), ("--height-cm", "1.8"), ("--leg-length-m", "0.9"),
                                 ("--leg-length-m", "nan"), ("--height-cm", "-5"), ("--height-cm", "1_80")])


# -- params -------------------------------------------------------------------------------------------

@_fuzz()
@given(kind=KIND, where=WHERE, fraction=st.floats(0.001, 1.0), population=st.sampled_from(["adult", "child"]),
       height=HEIGHTS, kmh=st.booleans(), speed=NUMBER_TEXTS, hostile_population=CHOICES["--population"],
       gait=CHOICES["--gait"], model_set=CHOICES["--model"], size=HOSTILE_SIZES, extrapolate=st.booleans())
def test_params(model, kind, where, fraction, population, height, kmh, speed, hostile_population, gait,
                model_set, size, extrapolate):
    """`gaitdata params --json`: a valid speed in a domain (auto gait) answers finite, physical values."""
    if kind == "valid":
        value = max(_valid_speed(model, where, fraction, population, height), 0.02)
        if value < _edges(model, population, height)["walk_lo"]:   # params needs a gait domain: not standing
            value = _edges(model, population, height)["walk_lo"]
        argv = ["params", "--speed-kmh" if kmh else "--speed", repr(value * 3.6 if kmh else value), "--population",
                population, "--json"] + (["--height-cm", height] if height else [])
    else:
        argv = ["params", "--speed-kmh" if kmh else "--speed", speed, "--population", hostile_population, "--gait",
                gait, "--model", model_set, "--json"] + (list(size) if size else [])
        argv += ["--extrapolate"] if extrapolate else []
    status, out, err = _run(argv)
    if _judge("params", kind, status, out, err):
        _check_params_json(out, refit="yi2013" not in argv)


# -- trajectory at a constant speed ----------------------------------------------------------------

SMALL_DURATIONS = st.sampled_from(["0.5", "1", "2", "0", "-1", "nan", "inf", "1e308", "abc", "1e-9"])
SMALL_RATES = st.sampled_from(["10", "50", "100", "0", "-5", "inf", "1e308", "nan", "x", "1e-9"])


@_fuzz()
@given(kind=KIND, where=WHERE, fraction=st.floats(0.0, 1.0), population=st.sampled_from(["adult", "child"]),
       height=HEIGHTS, duration=st.floats(0.05, 3.0), rate=st.sampled_from([10, 50, 100, 500, 1000]),
       shoulder=st.sampled_from(["data", "paper"]), factor=st.floats(0.0, 1.5), lead=st.sampled_from([None, "right"]),
       speed=NUMBER_TEXTS, hostile_duration=SMALL_DURATIONS, hostile_rate=SMALL_RATES,
       hostile_population=CHOICES["--population"], gait=CHOICES["--gait"], model_set=CHOICES["--model"],
       hostile_factor=st.sampled_from([None, "0", "1", "2", "1e308", "-1", "nan"]), extrapolate=st.booleans(),
       extra=st.sampled_from([None, ("--max-velocity-dps", "1", "--strict"), ("--max-accel-dps2", "nan"),
                              ("--start-distance-m", "1"), ("--stop-time-s", "0"), ("--safe-stop-at", "0.5")]))
def test_trajectory(model, tmp_path, kind, where, fraction, population, height, duration, rate, shoulder, factor,
                    lead, speed, hostile_duration, hostile_rate, hostile_population, gait, model_set, hostile_factor,
                    extrapolate, extra):
    """`gaitdata trajectory --out FILE`: a valid constant speed gives a checked CSV; anything else one line and
    the old file kept.
    """
    out = tmp_path / "setpoints.csv"
    out.write_text("previous\n")
    if kind == "valid":
        value = _valid_speed(model, where, fraction, population, height)
        duration = max(duration, 1.0 / rate)
        argv = ["trajectory", "--speed", repr(value), "--duration", repr(duration), "--rate", str(rate),
                "--population", population, "--shoulder", shoulder, "--shoulder-factor", repr(factor)]
        argv += (["--height-cm", height] if height else []) + (["--lead", lead] if lead else [])
    else:
        argv = ["trajectory", "--speed", speed, "--duration", hostile_duration, "--rate", hostile_rate,
                "--population", hostile_population, "--gait", gait, "--model", model_set]
        argv += (["--shoulder-factor", hostile_factor] if hostile_factor else []) + list(extra or ())
        argv += ["--extrapolate"] if extrapolate else []
    status, stdout, err = _run(argv + ["--out", str(out)])
    if _judge("trajectory", kind, status, stdout, err):
        _check_setpoints_csv(out)
    else:
        assert out.read_text() == "previous\n"


# -- speed-profile files ---------------------------------------------------------------------------

@st.composite
def valid_profiles(draw):
    """Rows of a profile a lab would write: speeds in the adult domains (edges included), accelerations up to
    2.5 m/s^2 between rows (the smooth curve then stays below 10 m/s^2), odd but valid formatting.
    """
    edges = list(_edges(MODEL, "adult", None).values())   # the adult's rule changes (reference body), m/s
    count = draw(st.integers(2, 7))
    speeds = [draw(st.one_of(st.sampled_from(edges), st.floats(0.0, max(edges)))) for _ in range(count)]
    times = [draw(st.floats(-2.0, 1.0))]
    for before, after in zip(speeds, speeds[1:]):
        times.append(times[-1] + abs(after - before) / 2.5 + draw(st.floats(0.01, 3.0)))
    if times[-1] <= 0.2:
        times.append(1.0)
        speeds.append(speeds[-1])
    return times, speeds


def _profile_text(times, speeds, style: str) -> str:
    """The rows as CSV in one of the forms `read_speed_profile` accepts."""
    if style == "kmh":
        return "time_s,speed_kmh\n" + "".join(f"{t!r},{v * 3.6!r}\n" for t, v in zip(times, speeds))
    if style == "both":
        return "speed_kmh, time_s ,speed_mps,note\n" + "".join(f"{v * 3.6!r},{t!r},{v!r},x\n"
                                                              for t, v in zip(times, speeds))
    if style == "comments":
        return ("\ufeff# recorded on the track\ntime_s,speed_mps # m/s\n\n"
                + "".join(f" {t!r} , {v!r}  # row\r\n" for t, v in zip(times, speeds)))
    return "time_s,speed_mps\n" + "".join(f"{t!r},{v!r}\n" for t, v in zip(times, speeds))


CELLS = st.sampled_from(["0", "0.5", "1", "1.39", "2", "3", "4.5", "-1", "nan", "inf", "1e308", "abc", "", "1e-300",
                         "9" * 400, "0_5", "-0", "1e-320"])
HEADERS = st.sampled_from(["time_s,speed_mps", "time_s,speed_kmh", "time_s,speed_mps,speed_kmh", "speed_mps,time_s",
                           "time_s,speed_mps,speed_mps", "time,speed", "time_s", "", "# only a comment"])


@_fuzz()
@given(kind=KIND, rows=valid_profiles(), style=st.sampled_from(["plain", "kmh", "both", "comments"]),
       rate=st.sampled_from([20, 50, 100]), header=HEADERS,
       cells=st.lists(st.tuples(CELLS, CELLS, CELLS), min_size=0, max_size=6),
       duration=st.sampled_from([None, "2", "1e308"]))
def test_speed_profile_files(tmp_path, kind, rows, style, rate, header, cells, duration):
    """Any speed-profile CSV: a valid one gives a checked CSV whose speeds stay inside its rows; else one line."""
    profile = tmp_path / "profile.csv"
    if kind == "valid":
        times, speeds = rows
        profile.write_text(_profile_text(times, speeds, style), encoding="utf-8")
        argv, reached = ["trajectory", "--speed-profile", str(profile), "--rate", str(rate)], (min(speeds), max(speeds))
    else:
        width = len(header.split(",")) if header and not header.startswith("#") else 2
        profile.write_text(header + "\n" + "".join(",".join(r[:width]) + "\n" for r in cells), encoding="utf-8")
        argv, reached = ["trajectory", "--speed-profile", str(profile), "--rate", "20"], None
        argv += ["--duration", duration] if duration else []
    out = tmp_path / "setpoints.csv"
    out.write_text("previous\n")
    status, stdout, err = _run(argv + ["--out", str(out)])
    if _judge("speed profiles", kind, status, stdout, err):
        _check_setpoints_csv(out, speeds=reached)
    else:
        assert out.read_text() == "previous\n"


# -- coefficient files -------------------------------------------------------------------------------

def _paths(document, prefix=()):
    """Every (path, value) leaf of a document."""
    if isinstance(document, dict):
        for key, value in document.items():
            yield from _paths(value, prefix + (key,))
    elif isinstance(document, list):
        for index, value in enumerate(document):
            yield from _paths(value, prefix + (index,))
    else:
        yield prefix, document


LEAVES = [p for p, _ in _paths(DOCUMENT) if p and p[0] in ("models", "trajectory_templates", "written_by")][::37]
#: Fitted coefficients: a change of a few parts in a million keeps every value physical.
COEFFICIENT_LEAVES = [p for p, v in _paths(DOCUMENT)
                      if len(p) > 2 and p[0] == "models" and "coefficients" in p and isinstance(v, float)]
REPLACEMENTS = st.sampled_from([None, -1.0, 0.0, 1e6, -1e6, 250.0, "abc", [], {}, [[[[1]]]], True, 1e308, -0.53,
                                10 ** 309, "HUGE_INTEGER"])


def _set(document, where, value) -> None:
    target = document
    for key in where[:-1]:
        target = target[key]
    target[where[-1]] = value


@_fuzz()
@given(kind=KIND, valid_where=st.sampled_from(COEFFICIENT_LEAVES),
       relative=st.one_of(st.just(0.0), st.floats(1e-8, 1e-5), st.floats(-1e-5, -1e-8)),
       layout=st.sampled_from(["compact", "indented", "canonical"]), where=st.sampled_from(LEAVES),
       value=REPLACEMENTS, rehash=st.booleans(), allow=st.booleans())
def test_coefficient_files(tmp_path, kind, valid_where, relative, layout, where, value, rehash, allow):
    """A coefficient file changed slightly (rehashed, loaded with --allow-unreleased-values) or laid out anew
    answers `params`, `trajectory` and `validate`; one with a value replaced answers or gives one line.
    """
    document = json.loads(DOCUMENT_TEXT)  # a fresh copy of DOCUMENT, a few times faster than copy.deepcopy
    if kind == "valid":
        allow = relative != 0.0
        if allow:
            old = document
            for key in valid_where:
                old = old[key]
            _set(document, valid_where, old * (1.0 + relative))
            document["content_sha256"] = coefficient_file.content_hash(document)
        text = {"compact": json.dumps(document, separators=(",", ":")), "indented": json.dumps(document, indent=4),
                "canonical": coefficient_file.canonical_bytes(document).decode("utf-8")}[layout]
    else:
        _set(document, where, value)
        if rehash and value != "HUGE_INTEGER":
            document["content_sha256"] = coefficient_file.content_hash(document)
        text = json.dumps(document).replace('"HUGE_INTEGER"', "7" * 5000)
    path = tmp_path / "c.json"
    path.write_text(text, encoding="utf-8")
    flags = ["--coefficients", str(path)] + (["--allow-unreleased-values"] if allow else [])
    status, out, err = _run(["params", "--speed", "1.2", "--json", *flags])
    if _judge("coefficient files", kind, status, out, err):
        _check_params_json(out, refit=True)
        if allow:
            assert json.loads(out)["coefficients_values_note"]
        target = tmp_path / "t.csv"
        status, out, err = _run(["trajectory", "--speed", "1.2", "--duration", "1", "--rate", "20", "--out",
                                 str(target), *flags])
        if _judge("coefficient files", kind, status, out, err):
            _check_setpoints_csv(target)
    status, out, err = _run(["validate", str(path)] + (["--allow-unreleased-values"] if allow else []))
    if _judge("validate", kind, status, out, err):
        assert "valid gaitdata-coefficients" in out


# -- scenario presets ------------------------------------------------------------------------------

PRESET_NAMES = ["euroncap-cpna", "CPFA", "cpnco", "CPNC", "euroncap-cpla", "S8.3.1", "fmvss127-crossing-left",
                "S8.3.3", "fmvss127-along-path", "fmvss127-stationary"]


@_fuzz(0.25)
@given(kind=KIND, name=st.sampled_from(PRESET_NAMES), rate=st.sampled_from([50, 100, 200]),
       lead=st.sampled_from([None, "left", "right"]),
       stop=st.one_of(st.none(), st.none(), st.none(), st.floats(0.1, 0.9)),   # a safe stop plans at 4 kHz: slow
       check=st.booleans(), gait=st.sampled_from([None, "walk"]),
       hostile_name=st.sampled_from(["nope", "", "CPNA ", "euroncap"] + PRESET_NAMES),
       hostile=st.sampled_from([("--rate", "0"), ("--rate", "nan"), ("--rate", "1e-9"), ("--gait", "run"),
                                ("--safe-stop-at", "1e9"), ("--safe-stop-at", "-1"), ("--lead", "middle"),
                                ("--max-accel-dps2", "knee=1", "--strict")]))
def test_scenario_run(tmp_path, kind, name, rate, lead, stop, check, gait, hostile_name, hostile):
    """`gaitdata scenario run`: every preset (aliases, any case), a safe stop anywhere, checks: a checked CSV."""
    from gaitdata.scenarios import get_preset

    out = tmp_path / "run.csv"
    out.write_text("previous\n")
    if kind == "valid":
        argv = ["scenario", "run", name, "--rate", str(rate)] + (["--lead", lead] if lead else [])
        argv += (["--gait", gait] if gait else []) + (["--check"] if check else [])
        if stop is not None:
            argv += ["--safe-stop-at", repr(round(stop * get_preset(name).duration_s, 3))]
    else:
        argv = ["scenario", "run", hostile_name, *hostile]
    status, stdout, err = _run(argv + ["--out", str(out)])
    checks = None
    if status == 0 and "--check" in argv:  # the acceptance checks: one JSON line on stderr, after the notes
        lines = err.strip().splitlines()
        checks, err = json.loads(lines[-1]), "\n".join(lines[:-1])
    if _judge("scenario run", kind, status, stdout, err):
        _check_setpoints_csv(out)
        assert checks is None or checks["still_when_standing"] is True
    else:
        assert out.read_text() == "previous\n"


# -- lookup tables ---------------------------------------------------------------------------------

@_fuzz(0.25)
@given(kind=KIND, population=st.sampled_from(["adult", "child"]), height=HEIGHTS,
       fmt=st.sampled_from(["csv", "json", "c"]), points=st.sampled_from(["16", "32"]),
       tolerance=st.sampled_from(["0.02", "0.05", "0.1"]), top=st.one_of(st.none(), st.floats(0.1, 1.0)),
       shoulder=st.sampled_from(["data", "paper"]),
       hostile=st.sampled_from([("--tolerance-deg", "1e-9"), ("--tolerance-deg", "nan"), ("--phase-points", "8"),
                                ("--phase-points", "16.5"), ("--phase-points", "99999"), ("--max-speed", "40"),
                                ("--max-speed", "-1"), ("--shoulder-factor", "9"), ("--format", "xml"),
                                ("--phase-points", "4096")]))
def test_table(model, tmp_path, kind, population, height, fmt, points, tolerance, top, shoulder, hostile):
    """`gaitdata table`: a valid one is written and holds finite angles in range; else one line, old file kept."""
    out = tmp_path / ("table." + {"csv": "csv", "json": "json", "c": "h"}[fmt])
    out.write_text("previous\n")
    if kind == "valid":
        argv = ["table", "--population", population, "--phase-points", points, "--tolerance-deg", tolerance,
                "--shoulder", shoulder] + (["--height-cm", height] if height else [])
        if top is not None:
            argv += ["--max-speed", repr(top * _edges(model, population, height)["top"])]
    else:
        argv = ["table", "--phase-points", "16", "--tolerance-deg", "0.1", *hostile]
    status, stdout, err = _run(argv + ["--out", str(out)])
    if not _judge("table", kind, status, stdout, err):
        assert out.read_text() == "previous\n"
        return
    text = out.read_text(encoding="utf-8")
    if out.suffix == ".json":
        numbers = [v for _, v in _paths(json.loads(text)) if isinstance(v, float)]
    elif out.suffix == ".csv":
        numbers = _read_csv(out)
        for joint in ("hip", "knee", "shoulder"):
            lo, hi = JOINT_RANGE_DEG[joint]
            assert lo <= numbers[f"{joint}_deg"].min() and numbers[f"{joint}_deg"].max() <= hi
        numbers = [v for row in numbers for v in row]
    else:
        # no NaN written as a number: comments may say how a NaN input is read, code may call isnan()
        code = re.sub(r"/\*.*?\*/|//[^\n]*", "", text, flags=re.S).lower()
        assert "gd_angles_deg" in text and not re.search(r"(?<![a-z_])nan(?![a-z_(])", code)
        numbers = []
    assert all(math.isfinite(v) for v in numbers)


# -- motor sizing ----------------------------------------------------------------------------------

@_fuzz(0.25)
@given(kind=KIND, where=WHERE, fraction=st.floats(0.05, 1.0), population=st.sampled_from(["adult", "child"]),
       rate=st.sampled_from(["200", "400", "1000"]), inertia=st.sampled_from([None, "0.05", "knee=0.02"]),
       hostile=st.sampled_from([("--rate", "5"), ("--rate", "nan"), ("--speed", "-1"), ("--inertia-kgm2", "x"),
                                ("--duration", "0"), ("--speed", "1e308"), ("--phase", "jumping")]))
def test_motors(model, kind, where, fraction, population, rate, inertia, hostile):
    """`gaitdata motors --json`: a valid speed gives finite, non-negative peaks; a coarse rate is refused."""
    if kind == "valid":
        speed = max(_valid_speed(model, where, fraction, population, None), 0.05)
        argv = ["motors", "--speed", repr(speed), "--population", population, "--rate", rate, "--duration", "1",
                "--json"] + (["--inertia-kgm2", inertia] if inertia else [])
    else:
        argv = ["motors", "--speed", "1.2", "--duration", "1", "--json", *hostile]
    status, out, err = _run(argv)
    if _judge("motors", kind, status, out, err):
        for row in json.loads(out)["rows"]:
            for key, value in row.items():
                if key.startswith(("peak_", "rms_")) and value is not None:
                    assert math.isfinite(value) and value >= 0, (key, value)


# -- the controller --------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def controller_tables(model):
    """Lookup tables of an adult and a child (coarse, quick to build), from which controllers start."""
    import warnings

    from gaitdata.controller import build_table

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return {population: build_table(model, population=population, phase_points=32, tolerance_deg=0.05)
                for population in ("adult", "child")}


HOSTILE_TICKS = st.tuples(st.sampled_from([0.001, 0.0, -0.001, float("nan"), float("inf"), 1e15, 1e-300, "0.01"]),
                          st.sampled_from([1.2, float("nan"), float("inf"), -float("inf"), -1.0, 1e308, 1e-320, 0.0,
                                           "fast", None, True]))


@_fuzz()
@given(kind=KIND, population=st.sampled_from(["adult", "child"]),
       moves=st.lists(st.tuples(st.floats(1e-4, 0.02), st.floats(-0.05, 0.05), st.booleans()), min_size=1,
                      max_size=400),
       hostile=st.lists(HOSTILE_TICKS, min_size=1, max_size=20), start=st.sampled_from([0.0, 0.5, 1e17, -3.0]))
def test_controller_histories(controller_tables, kind, population, moves, hostile, start):
    """`GaitController.update`: a valid history (ticks of 0.1-20 ms, a speed that wanders over the whole range and
    holds at 0 and at the top) gives finite setpoints in the joint ranges at every tick; a hostile tick either does
    too or raises InputValueError, never anything else.
    """
    from gaitdata.controller import GaitController

    table = controller_tables[population]
    top = float(table.top_speed_mps)
    controller = GaitController(table=table, start_phase=0.0 if kind == "valid" else start)
    ticks, answered = [], True
    if kind == "valid":
        speed = 0.0
        for dt, change, hold in moves:
            speed = speed if hold else min(max(speed + change * top, 0.0), top)
            ticks.append((dt, speed))
    else:
        ticks = list(hostile)
    for dt, speed in ticks:
        try:
            setpoints = controller.update(dt, speed_mps=speed)
        except InputValueError as exc:
            assert kind != "valid", exc
            assert "\n" not in str(exc)
            answered = False
            continue
        for name in ("hip_left_deg", "hip_right_deg", "knee_left_deg", "knee_right_deg", "shoulder_left_deg",
                     "shoulder_right_deg"):
            value = getattr(setpoints, name)
            lo, hi = JOINT_RANGE_DEG[name.split("_")[0]]
            assert math.isfinite(value) and lo - 1e-9 <= value <= hi + 1e-9, (name, value)
        assert math.isfinite(setpoints.phase) and math.isfinite(setpoints.speed_mps)
    OUTCOMES[("controller", kind, "answered" if answered else "refused")] += 1


# -- the commands issue 8 and issue 16 name ---------------------------------------------------------

@pytest.mark.parametrize("argv", [
    ["trajectory", "--speed", "1.2", "--duration", "1e308", "--rate", "1e308"],
    ["trajectory", "--speed", "1e6", "--extrapolate", "--duration", "1", "--rate", "10"],
    ["trajectory", "--speed", "1e308", "--extrapolate", "--duration", "1", "--rate", "10"],
    ["params", "--speed", "1e308", "--extrapolate"],
    ["params", "--speed", "-inf"],
    ["params", "--speed", "0_5"],
    ["params", "--speed", "0.01", "--gait", "run", "--extrapolate"],
    ["params", "--speed", "3.3", "--gait", "walk", "--extrapolate"],
    ["params", "--speed", "1.2", "--height-cm", "1_80"],
    ["table", "--tolerance-deg", "1e-9"],
    ["motors", "--speed", "1.39", "--rate", "5"],
    ["scenario", "run", "CPNA", "--safe-stop-at", "0.5", "--check"],
])
def test_known_hostile_commands(argv, tmp_path):
    """The commands issues 8 and 16 name: one line each (or a finite answer), no numpy warnings, no traceback."""
    writes = argv[0] in ("trajectory", "table", "scenario")
    status, out, err = _run(argv + (["--out", str(tmp_path / "x.csv")] if writes else []))
    if "--check" in argv:  # the acceptance checks are one JSON line on stderr, as `--help` says
        checks = [line for line in err.splitlines() if line.startswith("{")]
        assert status != 0 or len(checks) == 1, err
        for line in checks:
            verdict = json.loads(line)
            assert all(v is None or isinstance(v, (bool, str)) or math.isfinite(v) for v in verdict.values()), line
        err = "\n".join(line for line in err.splitlines() if not line.startswith("{"))
    _judge("known commands", "hostile", status, out, err)
    assert "RuntimeWarning" not in err
