"""The lookup-table export: CSV, JSON and C files (.c and .h) whose reference functions reproduce the controller."""

from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest

from gaitdata.controller import GaitController, build_table
from gaitdata.exports import REFERENCE_C, max_error_deg, stride_path, table_metadata, write_table
from gaitdata.exports import table as table_module
from gaitdata.exports.c_source import C_FLAGS
from gaitdata.trajectory import plan_angles

MAIN_C = r"""
#include <stdio.h>
#include "table.h"
int main(void) {
    double v, p, out[6];
    while (scanf("%lf %lf", &v, &p) == 2) {
        gd_angles_deg(v, p, out);
        printf("%.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", out[0], out[1], out[2], out[3], out[4], out[5],
               gd_stride_frequency_hz(v));
    }
    return 0;
}
"""


#: The CSV's columns: those of format 1.0.0, then the shoulder's (format 1.1.0).
COLUMNS = ["speed_mps", "phase", "hip_deg", "knee_deg", "hip_slope_dpc", "knee_slope_dpc", "shoulder_deg",
           "shoulder_slope_dpc"]


@pytest.fixture(scope="module")
def table(model):
    return build_table(model, population="child", height_cm=115, shoulder_factor=0.8)


@pytest.fixture(scope="module")
def error_deg(table):
    """The table's largest error against the planner (`max_error_deg`), computed once: 1.5 CPU-s a call."""
    return max_error_deg(table)


def _known_error(table, error_deg):
    """`max_error_deg` answering ``error_deg`` for ``table`` (what it computed once) and computing any other's."""
    return lambda asked: error_deg if asked is table else max_error_deg(asked)


@pytest.fixture(scope="module")
def written(table, error_deg, tmp_path_factory):
    """The table written once as the C pair, the CSV pair and JSON, for the tests that read them.

    Each `write_table` computes the error its files state; here the module's `error_deg` answers (the same call on
    the same table), which spared five more computations of it.
    """
    directory = tmp_path_factory.mktemp("table")
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(table_module, "max_error_deg", _known_error(table, error_deg))
        return {"directory": directory, "c": write_table(table, directory / "table.h", "c"),
                "csv": write_table(table, directory / "table.csv", "csv"),
                "json": write_table(table, directory / "table.json", "json")}


def test_c_header_compiles_and_reproduces_the_controller(cc, table, written, tmp_path):
    """Compiled with the export's strict flags (-Wconversion too); within 0.05 deg of GaitController over a sweep."""
    source, header = written["c"]
    assert (source.name, header.name) == ("table.c", "table.h")
    (tmp_path / "main.c").write_text(MAIN_C)
    build = subprocess.run([cc.compiler(), *C_FLAGS, "-O2", f"-I{header.parent}", "-o", str(tmp_path / "gd"),
                            str(tmp_path / "main.c"), str(source), "-lm"], capture_output=True, text=True, timeout=300)
    assert build.returncode == 0 and not build.stderr, build.stderr[-3000:]
    rng = np.random.default_rng(5)
    speeds = np.concatenate([np.linspace(0.0, table.top_speed_mps, 400), rng.uniform(0, table.top_speed_mps, 400),
                             [table.top_speed_mps + 1.0]])
    phases = np.concatenate([rng.uniform(0.0, 1.0, 800), [0.999999999]])
    lines = "".join(f"{v!r} {p!r}\n" for v, p in zip(speeds.tolist(), phases.tolist()))
    run = subprocess.run([str(tmp_path / "gd")], input=lines, capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    from_c = np.loadtxt(run.stdout.splitlines(), ndmin=2)
    assert from_c.shape == (speeds.size, 7)
    controller = GaitController(table=table)
    names = ("hip_left_deg", "hip_right_deg", "knee_left_deg", "knee_right_deg", "shoulder_left_deg",
             "shoulder_right_deg")
    from_python = np.array([[controller.angles_at(v, p)[n] for n in names] + [controller.stride_frequency_hz(v)]
                            for v, p in zip(speeds, phases)])
    assert np.abs(from_c[:, :6] - from_python[:, :6]).max() < 0.05
    np.testing.assert_allclose(from_c[:, 6], from_python[:, 6], rtol=1e-5)
    # the C shoulders are the planner's (the measured arm at the table's factor), not a factor x hip
    inside = speeds <= table.top_speed_mps
    exact = plan_angles(table.plan, phases[inside], speeds[inside], shoulder_factor=0.8)
    for k, name in ((4, "shoulder_left_deg"), (5, "shoulder_right_deg")):
        assert np.abs(from_c[inside, k] - exact[name]).max() < 0.01
    assert np.abs(from_c[:, 4] - 0.8 * from_c[:, 1]).max() > 1.0
    # float32 tables against float64: far closer than the 0.05 deg asked for.
    assert np.abs(from_c[:, :6] - from_python[:, :6]).max() < 1e-3


def test_c_header_states_units_version_and_hash(model, table, written):
    """Both files open with the version, hash and units; the data are defined in the .c, declared in the .h."""
    source, header = written["c"]
    for path in (source, header):
        text = path.read_text()
        head = text[:text.index("*/")]
        assert f"values_version {model.values_version}" in head and model.content_sha256 in head
        assert "deg" in head and "m/s" in head and "phase" in head
    assert "\nconst float GD_HIP_DEG[GD_SPEED_NODES][GD_PHASE_POINTS] = {" in source.read_text()
    assert "extern const float GD_HIP_DEG[GD_SPEED_NODES][GD_PHASE_POINTS]" in header.read_text()
    assert f"#define GD_SPEED_NODES {table.speeds_mps.size}" in header.read_text()
    assert "static const" not in header.read_text()
    code_lines = [line for line in REFERENCE_C.strip().splitlines() if line.strip()]
    assert len(code_lines) <= 40


def test_csv_pair_and_json_hold_the_same_table(table, written):
    tmp_path, pair = written["directory"], written["csv"]
    assert pair == [tmp_path / "table.csv", tmp_path / "table.stride.csv"] == [pair[0], stride_path(pair[0])]
    lines = (tmp_path / "table.csv").read_text().splitlines()
    meta = json.loads("\n".join(line[2:] for line in lines[1:] if line.startswith("# ")))
    assert meta["coefficients"]["values_version"] and meta["interpolation"].startswith("angle(speed, phase)")
    data = _read(tmp_path / "table.csv")
    points = table.phase_points
    np.testing.assert_allclose(data["hip_deg"].reshape(-1, points), table.angles_deg["hip"], rtol=1e-8, atol=1e-9)
    np.testing.assert_allclose(data["knee_slope_dpc"].reshape(-1, points), table.slopes_dpc["knee"], rtol=1e-8,
                               atol=1e-6)
    np.testing.assert_allclose(data["phase"][:points], np.arange(points) / points)
    np.testing.assert_allclose(data["shoulder_deg"].reshape(-1, points), table.angles_deg["shoulder"], rtol=1e-8,
                               atol=1e-9)
    stride = _read(tmp_path / "table.stride.csv")
    np.testing.assert_allclose(stride["stride_frequency_hz"], table.stride_frequency_hz, rtol=1e-8)
    assert written["json"] == [tmp_path / "table.json"]
    document = json.loads((tmp_path / "table.json").read_text())
    np.testing.assert_allclose(document["knee_deg"], table.angles_deg["knee"], atol=1e-8)
    np.testing.assert_allclose(document["stride"]["frequency_hz"], table.stride_frequency_hz, atol=1e-8)
    assert document["speed_nodes"] == table.speeds_mps.size and document["phase_points"] == points
    assert document["max_error_deg"] < 0.01


def _read(path):
    """Columns of a CSV after its '#' comment lines, by name."""
    lines = [line for line in path.read_text().splitlines() if not line.startswith("#")]
    names = lines[0].split(",")
    values = np.loadtxt(lines[1:], delimiter=",", ndmin=2)
    return dict(zip(names, values.T))


def test_csv_reads_with_pandas_comment_option(table, written):
    tmp_path = written["directory"]
    try:
        import pandas
    except ImportError:  # the runtime needs no pandas: numpy reads it the same way
        data = np.loadtxt(tmp_path / "table.csv", delimiter=",", comments="#", skiprows=0, dtype=str)
        assert list(data[0]) == COLUMNS
        return
    frame = pandas.read_csv(tmp_path / "table.csv", comment="#")
    assert list(frame.columns) == COLUMNS
    assert len(frame) == table.speeds_mps.size * table.phase_points


def test_table_is_within_its_stated_error_of_the_planner(table, error_deg):
    error = error_deg    # max_error_deg(table), computed once for the module
    assert 0 < error < 0.01
    meta = table_metadata(table, error_deg=error)
    assert meta["max_error_deg"] == error and meta["table"]["population"] == "child"


def test_a_failed_csv_write_leaves_both_previous_files(table, error_deg, tmp_path, monkeypatch):
    # the metadata (and the error it states) come before the write that fails: the error computed once answers
    monkeypatch.setattr(table_module, "max_error_deg", _known_error(table, error_deg))
    (tmp_path / "t.csv").write_text("old\n")
    (tmp_path / "t.stride.csv").write_text("old stride\n")

    def broken(*args, **kwargs):
        raise OSError("disk full")
    monkeypatch.setattr(table_module, "_csv_stride", broken)
    with pytest.raises(OSError):
        write_table(table, tmp_path / "t.csv", "csv")
    assert (tmp_path / "t.csv").read_text() == "old\n" and (tmp_path / "t.stride.csv").read_text() == "old stride\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.csv", "t.stride.csv"]


def test_the_lookup_and_compact_tables_share_one_metadata_layout(table, compact_adult):
    """Both exports' metadata: the same shared fields in the same order, each export's own fields between."""
    from gaitdata.exports import compact_metadata

    lookup, compact = table_metadata(table, options={"x": 1}), compact_metadata(compact_adult, options={"x": 1})
    head = ["format", "format_version", "gaitdata_version", "coefficients", "table", "units", "angles", "phase"]
    for metadata in (lookup, compact):
        assert list(metadata)[:len(head)] == head and list(metadata)[-2:] == ["options", "plan"]
        assert list(metadata["units"])[:3] == ["speed", "phase", "angle"] and list(metadata["units"])[-1] == \
            "stride_frequency"
        assert metadata["options"] == {"x": 1} and metadata["angles"].startswith("hip = thigh to the vertical")
    assert lookup["phase"] == compact["phase"] and lookup["coefficients"] == compact["coefficients"]
    assert "interpolation" in lookup and "rule" in compact and "max_error_deg" not in compact["plan"]


def test_the_error_is_checked_at_every_phase_interval_middle_of_every_speed_node_and_speed_interval_middle(table):
    """`check_points` (where `max_error_deg` and the metadata's ``max_error_checked`` say): for each speed node and
    each middle of two nodes, the phases (k + 1/2) / P, k < P (with the planner's angles at each).
    """
    speeds, phases, exact = table_module.check_points(table)
    points, nodes = table.phase_points, table.speeds_mps
    middles = (nodes[1:] + nodes[:-1]) / 2.0
    assert speeds.shape == phases.shape == ((2 * nodes.size - 1) * points,)
    assert np.array_equal(speeds.reshape(-1, points)[:, 0], np.concatenate([nodes, middles]))
    assert (speeds.reshape(-1, points) == speeds.reshape(-1, points)[:, :1]).all()
    middles_of_intervals = (np.arange(points) + 0.5) / points
    assert np.array_equal(phases.reshape(-1, points), np.tile(middles_of_intervals, (2 * nodes.size - 1, 1)))
    assert all(values.shape == speeds.shape for values in exact.values())
