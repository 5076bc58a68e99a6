"""``scenario run`` / ``from-xosc`` with every ``trajectory`` output option, the body size and the run's length,
and the OSI traces (``--format osi|mcap``) of ``trajectory`` and ``scenario run`` (issue 19 items 1-3).
"""

from __future__ import annotations

import io
import json
from pathlib import Path

import numpy as np
import pytest

from gaitdata import GaitModel
from gaitdata import scenarios as sc
from gaitdata import trajectory as tr
from gaitdata.cli import main
from gaitdata.exports.osi_trace import read_mcap_trace, read_osi_trace
from gaitdata.exports.skeleton import BONE_TYPES

pytestmark = pytest.mark.filterwarnings("ignore::gaitdata.errors.ExtrapolationWarning")
NCAP = Path(__file__).resolve().parents[4] / "shared" / "data" / "openscenario-ncap" / "OpenSCENARIO" / "NCAP"
RATE = 100


@pytest.fixture(scope="module")
def model():
    return GaitModel.load()


@pytest.fixture(scope="module")
def cpna(model):
    """The CPNA preset planned by the library at `RATE`, as `scenario run CPNA` plans it."""
    return sc.run_preset(model, "CPNA", rate_hz=RATE).trajectory


def _run(capsys, *args):
    try:
        status = main([str(a) for a in args])
    except SystemExit as exc:  # argparse's own refusals (options that exclude each other)
        status = exc.code
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def _one_error(capsys, *args) -> str:
    status, out, err = _run(capsys, *args)
    lines = [line for line in err.splitlines() if line.strip()]
    assert status == 2 and out == "" and len(lines) == 1 and lines[0].startswith("gaitdata: error: "), err
    return lines[0]


def _csv(text: str):
    """(columns, values, metadata or None) of a CSV with or without its '#' header."""
    comments = [line[2:] for line in text.splitlines() if line.startswith("# ")]
    rows = [line for line in text.splitlines() if not line.startswith("#")]
    meta = json.loads("\n".join(comments[1:])) if comments else None
    return rows[0].split(","), np.loadtxt(rows[1:], delimiter=",", ndmin=2), meta


def test_scenario_run_without_the_new_options_writes_the_same_bytes(capsys, cpna):
    """Stdout of `scenario run CPNA` is byte for byte the planned preset's plain CSV (as before the options)."""
    status, out, _ = _run(capsys, "scenario", "run", "CPNA", "--rate", RATE)
    expected = io.StringIO()
    cpna.to_csv(expected)
    assert status == 0 and out == expected.getvalue() and "#" not in out


def test_scenario_run_takes_the_column_options(capsys, tmp_path, cpna):
    """--units rad, --derivatives, --joint-map and --metadata header change the columns as `trajectory`'s do."""
    joint_map = tmp_path / "map.csv"
    joint_map.write_text("joint,sign,offset_deg\nknee_right,-1,10\n")
    status, out, err = _run(capsys, "scenario", "run", "CPNA", "--rate", RATE, "--units", "rad", "--derivatives",
                            "--joint-map", joint_map, "--metadata", "header")
    assert status == 0, err
    columns, values, meta = _csv(out)
    assert len(columns) == 21 and "hip_left_velocity_radps" in columns and "knee_left_accel_radps2" in columns
    np.testing.assert_allclose(values[:, columns.index("knee_right_rad")], np.radians(10 - cpna["knee_right_deg"]),
                               atol=1e-6)
    np.testing.assert_allclose(values[:, columns.index("hip_left_rad")], np.radians(cpna["hip_left_deg"]), atol=1e-6)
    assert meta["options"]["name"] == "CPNA" and meta["options"]["units"] == "rad"
    assert any("euroncap" in note or "Euro NCAP" in note for note in meta["options"]["scenario_notes"])


def test_scenario_run_writes_npz_with_a_sidecar_and_osi_bones(capsys, tmp_path, cpna):
    """--out FILE.npz (format from the suffix) with --metadata sidecar; --osi-bones parent writes bone pitches."""
    npz = tmp_path / "cpna.npz"
    status, out, err = _run(capsys, "scenario", "run", "CPNA", "--rate", RATE, "--out", npz, "--metadata", "sidecar")
    assert status == 0 and out.startswith(f"wrote {npz}: "), err
    table = tr.read_npz(npz)
    np.testing.assert_array_equal(table["knee_left_deg"], cpna["knee_left_deg"])
    assert json.loads(Path(str(npz) + ".json").read_text())["options"]["metadata"] == "sidecar"
    bones = tmp_path / "bones.csv"
    assert _run(capsys, "scenario", "run", "CPNA", "--rate", RATE, "--osi-bones", "parent", "--out", bones)[0] == 0
    columns, values, _ = _csv(bones.read_text())
    np.testing.assert_allclose(values[:, columns.index("lower_leg_l_pitch_rad")], np.radians(cpna["knee_left_deg"]),
                               atol=1e-6)


def test_scenario_run_body_size_replaces_the_presets(capsys, tmp_path, model):
    """--height-cm plans that body (its leg length in the plan, the OSI box); --leg-length-m plans that leg."""
    status, out, err = _run(capsys, "scenario", "run", "CPNA", "--rate", RATE, "--height-cm", "160", "--metadata",
                            "header", "--osi-trace", tmp_path / "short.osi")
    assert status == 0, err
    _, _, meta = _csv(out)
    leg = model.leg_length_m(height_cm=160)
    assert meta["plan"]["leg_length_m"]["walk"] == pytest.approx(leg)
    assert "160 cm as given (--height-cm): the run's choice instead of the preset's 1.8 m" in err
    assert read_osi_trace(tmp_path / "short.osi")[0].moving_object[0].base.dimension.height == pytest.approx(1.6)
    status, out, err = _run(capsys, "scenario", "run", "CPNA", "--rate", RATE, "--leg-length-m", "0.8", "--metadata",
                            "header")
    assert status == 0 and _csv(out)[2]["plan"]["leg_length_m"]["walk"] == pytest.approx(0.8), err
    assert "derived: the height whose leg length by the model's rule is the leg length given (0.8 m)" in err
    line = _one_error(capsys, "scenario", "run", "CPNA", "--height-cm", "170", "--leg-length-m", "0.9")
    assert "--leg-length-m" in line and "--height-cm" in line


def test_scenario_run_steady_distance_and_duration(capsys, model):
    """--steady-m D holds the speed for D m; --duration S makes the whole run S s; each named in the notes."""
    def run(*extra):
        status, out, err = _run(capsys, "scenario", "run", "CPNA", "--rate", RATE, *extra)
        assert status == 0, err
        columns, values, _ = _csv(out)
        return values[:, columns.index("time_s")], values[:, columns.index("speed_mps")], err

    time_s, speed, _ = run()
    plain_at_speed = np.isclose(speed, 5 / 3.6, atol=1e-6).sum()
    time_s, speed, err = run("--steady-m", "10")
    at_speed = np.isclose(speed, 5 / 3.6, atol=1e-6).sum()
    # 10 m at 5 km/h is 7.2 s at the speed, the preset's own 3.6 s: 3.6 s more at the speed
    assert at_speed - plain_at_speed == pytest.approx((10 - 5.0) / (5 / 3.6) * RATE, abs=2)
    assert "steady phase 10 m at the speed (7.2 s): --steady-m, the run's choice" in err
    time_s, _, err = run("--duration", "12")
    assert time_s[-1] + 1 / RATE == pytest.approx(12.0) and "--duration 12 s for the whole run" in err
    status, out, err = _run(capsys, "scenario", "run", "CPRA/Cs", "--rate", RATE, "--duration", "2")
    assert status == 0 and len(out.splitlines()) == 1 + 2 * RATE
    assert "not allowed with argument --steady-m" in _one_error(capsys, "scenario", "run", "CPNA", "--steady-m", "3",
                                                                "--duration", "9")
    assert "standing, start and stop take" in _one_error(capsys, "scenario", "run", "CPNA", "--duration", "2")
    assert "stands (no speed to hold)" in _one_error(capsys, "scenario", "run", "CPRA/Cs", "--steady-m", "2")


def test_preset_length_and_size_in_the_library(model):
    """`Preset.with_length` and `Preset.resized`: the phases and the plan's body follow; both at once refused."""
    preset = sc.get_preset("CPNA")
    longer = preset.with_length(duration_s=preset.duration_s + 2.5)
    assert longer.steady_s == pytest.approx(preset.steady_s + 2.5) and longer.profile()[1]["stop_s"] is not None
    assert preset.with_length(steady_m=7.0).steady_s == pytest.approx(7.0 / preset.speed_mps)
    resized = preset.resized(model, leg_length_m=0.8)
    assert resized.plan_request(model=model).leg_length_m == 0.8 and resized.plan_request().height_cm is None
    assert model.leg_length_m(height_cm=resized.height_m * 100) == pytest.approx(0.8, abs=1e-6)
    with pytest.raises(sc.InputValueError, match="not both"):
        preset.with_length(steady_m=1.0, duration_s=9.0)
    run = sc.run_preset(model, "CPNA", rate_hz=50, leg_length_m=0.8, duration_s=10.0)
    assert run.trajectory.plan["leg_length_m"]["walk"] == pytest.approx(0.8) and len(run.trajectory) == 500
    assert run.preset.height_m == resized.height_m


def test_trajectory_writes_an_osi_trace(capsys, tmp_path, model):
    """`trajectory --format osi --out FILE.osi`: GroundTruth per sample, read back with osi3; thigh pitch = -hip."""
    out = tmp_path / "walk.trace"
    status, _, err = _run(capsys, "trajectory", "--speed-kmh", "5", "--duration", "2", "--rate", "50",
                          "--height-cm", "175", "--format", "osi", "--out", out)
    assert status == 0, err
    planned = tr.plan_trajectory(model, 5 / 3.6, 50, duration_s=2.0, height_cm=175)
    messages = read_osi_trace(out)
    assert len(messages) == len(planned) == 100
    assert messages[0].moving_object[0].base.dimension.height == pytest.approx(1.75)
    pitch = [next(b.orientation.pitch for b in m.moving_object[0].pedestrian_attributes.skeleton_bone
                  if b.type == BONE_TYPES["UPPER_LEG_L"]) for m in messages]
    np.testing.assert_allclose(pitch, -np.radians(planned["hip_left_deg"]), atol=1e-6)
    assert "OSI trace: the pedestrian's height 175 cm as given" in err
    status, _, err = _run(capsys, "trajectory", "--speed-kmh", "5", "--duration", "1", "--rate", "50",
                          "--out", tmp_path / "ref.osi")   # the format from the suffix; the height derived
    assert status == 0 and "169 cm, derived" in err
    assert read_osi_trace(tmp_path / "ref.osi")[0].moving_object[0].base.dimension.height == pytest.approx(1.69)


@pytest.mark.parametrize("args, fragment", [
    (["--format", "osi"], "--format osi writes a binary file, not text for stdout: give --out FILE.osi"),
    (["--format", "mcap"], "give --out FILE.mcap"),
    (["--format", "osi", "--out", "x.osi", "--units", "rad", "--derivatives"], "it takes no --units, --derivatives"),
    (["--out", "x.osi", "--metadata", "header"], "it takes no --metadata header (--metadata sidecar writes"),
])
def test_trace_format_refusals_are_one_line(capsys, tmp_path, monkeypatch, args, fragment):
    """A trace to stdout, or with options of columns: one line, exit 2, nothing written."""
    monkeypatch.chdir(tmp_path)
    assert fragment in _one_error(capsys, "trajectory", "--speed", "1.3", "--duration", "1", "--rate", "10", *args)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("module, extra", [("osi3", "osi"), ("osi_utilities", "mcap")])
def test_trace_format_without_its_extra_is_one_line(capsys, tmp_path, monkeypatch, module, extra):
    """Without the bindings (or the MCAP writer) `--format` says what to install, before planning, exit 1."""
    import importlib

    real = importlib.import_module
    monkeypatch.setattr("gaitdata._optional.importlib.import_module",
                        lambda name, *a: (_ for _ in ()).throw(ImportError(name)) if name.startswith(module)
                        else real(name, *a))
    fmt = "osi" if extra == "osi" else "mcap"
    status, _, err = _run(capsys, "trajectory", "--speed", "1.3", "--duration", "1", "--rate", "10", "--out",
                          tmp_path / f"x.{fmt}")
    assert status == 1 and err.strip().count("\n") == 0 and f"pip install 'gaitdata[{extra}]'" in err
    assert not (tmp_path / f"x.{fmt}").exists()
    status, _, err = _run(capsys, "scenario", "run", "CPNA", "--rate", "10", "--out", tmp_path / "x.csv",
                          "--osi-trace", tmp_path / f"x.{fmt}")
    assert status == 1 and err.strip().count("\n") == 0 and f"pip install 'gaitdata[{extra}]'" in err
    assert list(tmp_path.iterdir()) == []   # refused before the plan: neither file


def test_mcap_traces_read_back_with_osi3(capsys, tmp_path, cpna):
    """`trajectory --format mcap` and `scenario run --osi-trace FILE.mcap`: osi3trace reads the same messages
    the binary trace holds, in one GroundTruth channel with OSI's trace metadata; two runs, the same bytes.
    """
    from mcap.reader import make_reader

    osi, mcap = tmp_path / "cpna.osi", tmp_path / "cpna.mcap"
    assert _run(capsys, "scenario", "run", "CPNA", "--rate", RATE, "--format", "osi", "--out", osi)[0] == 0
    status, _, err = _run(capsys, "scenario", "run", "CPNA", "--rate", RATE, "--osi-trace", mcap, "--out",
                          tmp_path / "cpna.csv")
    assert status == 0, err
    binary, container = read_osi_trace(osi), read_mcap_trace(mcap)
    assert len(container) == len(binary) == len(cpna) and container[-1] == binary[-1] and container[7] == binary[7]
    with mcap.open("rb") as handle:
        reader = make_reader(handle)
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
        channels = reader.get_summary().channels
    assert metadata["net.asam.osi.trace"]["min_osi_version"].startswith("3.")
    assert [c.topic for c in channels.values()] == ["GroundTruth"]
    again = tmp_path / "again.mcap"
    status, _, err = _run(capsys, "trajectory", "--speed-kmh", "5", "--duration", "1", "--rate", "50", "--out", again)
    assert status == 0 and len(read_mcap_trace(again)) == 50, err
    first = again.read_bytes()
    assert _run(capsys, "trajectory", "--speed-kmh", "5", "--duration", "1", "--rate", "50", "--out", again)[0] == 0
    assert again.read_bytes() == first


def test_from_xosc_writes_each_run_with_the_output_options(capsys, tmp_path):
    """`from-xosc --out DIR --format npz --metadata sidecar`, and `--format osi`: one file per run, as asked."""
    path = NCAP / "CA-FC_2026" / "Variations" / "StandardRange" / "CPNCO.xosc"
    status, _, err = _run(capsys, "scenario", "from-xosc", path, "--out", tmp_path, "--rate", "50", "--format", "npz",
                          "--metadata", "sidecar", "--units", "rad")
    assert status == 0, err
    written = sorted(tmp_path.glob("*.npz"))
    assert len(written) == 12 and len(list(tmp_path.glob("*.npz.json"))) == 12
    table = tr.read_npz(written[0])
    assert "knee_left_rad" in table.columns and table["speed_mps"].max() == pytest.approx(5 / 3.6, abs=1e-6)
    traces = tmp_path / "osi"
    traces.mkdir()
    assert _run(capsys, "scenario", "from-xosc", path, "--out", traces, "--rate", "25", "--format", "osi")[0] == 0
    first = sorted(traces.glob("*.osi"))[0]
    assert first.name == "CPNCO-1.osi"
    assert read_osi_trace(first)[0].moving_object[0].base.dimension.height == pytest.approx(1.154)
    status, _, err = _run(capsys, "scenario", "from-xosc", path, "--units", "rad")
    assert status == 2 and "--units shapes the files --out DIR writes" in err
