"""The opt-in approximating shape path (`gaitdata.trajectory.shape_grid`): within its tolerance of the exact path."""

from __future__ import annotations

import contextlib
import io
import json
import warnings

import numpy as np
import pytest

from gaitdata import trajectory as tr
from gaitdata.cli import main
from gaitdata.controller import GaitController, build_table
from gaitdata.errors import InputValueError
from gaitdata.trajectory import shape_grid
from gaitdata.trajectory.output import ANGLE_COLUMNS
from gaitdata.trajectory.request import PlanRequest

#: Who walks: the default adult (data shoulder rule), the NCAP child (1.154 m) and a 1.80 m adult, and the
#: paper's shoulder rule with the arm, cadence and amplitude scaled (what is applied on top of the grid).
PEOPLE = {
    "adult": PlanRequest(),
    "child 1.154 m": PlanRequest(population="child", height_cm=115.4),
    "adult 1.80 m": PlanRequest(height_cm=180.0, lead="right"),
    "paper rule, scaled": PlanRequest(shoulder="paper", shoulder_factor=0.5, cadence_factor=0.9,
                                      amplitude_factor=0.8),
}


def _quiet(function, *args, **kwargs):
    """``function(...)`` with the model's extrapolation warnings (the arm data's range) silenced."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return function(*args, **kwargs)


def _through_the_band(model, request: PlanRequest) -> tuple[np.ndarray, np.ndarray]:
    """A start from standing, fast through the walk -> run band to the top of running, back down, and a stop."""
    info = _quiet(tr.plan_trajectory, model, 1.0, 10.0, duration_s=0.2, request=request).plan
    band_low, band_high = info["transition_band_mps"]
    top = info["speed_domains_mps"]["run"][1]
    times = np.array([0.0, 1.5, 3.0, 3.3, 5.0, 7.0, 8.0, 9.5, 11.0, 12.5, 14.0])
    speeds = np.array([0.0, 0.5 * band_low, band_low - 0.1, band_high + 0.1, top, top, 0.5 * (band_low + top),
                       band_high, band_low, 0.3 * band_low, 0.0])
    return times, speeds


#: The rate of the comparison, Hz: labs size motors from the plan's acceleration at their controller's rate.
RATE_HZ = 1000.0


@pytest.mark.parametrize("who", list(PEOPLE))
def test_the_grid_path_is_within_its_tolerance_of_the_exact_path(model, who):
    """Angles within `TOLERANCE_DEG`, accelerations within theirs, through a start, the band both ways and a stop."""
    request = PEOPLE[who]
    profile = _through_the_band(model, request)
    exact = _quiet(tr.plan_trajectory, model, profile, RATE_HZ, request=request)
    grid = _quiet(tr.plan_trajectory, model, profile, RATE_HZ, request=request.replace(shapes="grid"))
    assert np.array_equal(grid["time_s"], exact["time_s"]) and np.array_equal(grid["phase"], exact["phase"])
    assert np.array_equal(grid["speed_mps"], exact["speed_mps"])
    errors = {name: float(np.abs(grid[name] - exact[name]).max()) for name in ANGLE_COLUMNS}
    assert max(errors.values()) <= shape_grid.TOLERANCE_DEG, errors
    assert max(errors.values()) > 1e-9, "the grid was not read: every sample was evaluated exactly"
    # second differences: a step of the velocity at a grid node shows whole in one sample
    accelerations = {name: float(np.abs(np.diff(grid[name], 2) - np.diff(exact[name], 2)).max()) * RATE_HZ ** 2
                     for name in ANGLE_COLUMNS}
    assert max(accelerations.values()) <= shape_grid.ACCELERATION_TOLERANCE_DPS2, accelerations
    assert grid.plan["gaits_used"] == exact.plan["gaits_used"] == ["walk", "run"]
    assert grid.plan["shapes"] == "grid" and grid.plan["shapes_tolerance_deg"] == shape_grid.TOLERANCE_DEG
    assert grid.plan["shapes_acceleration_tolerance_dps2"] == shape_grid.ACCELERATION_TOLERANCE_DPS2
    _assert_motor_peaks_close(exact, grid)


def _assert_motor_peaks_close(exact, grid) -> None:
    """Each joint's peak acceleration (`motor_requirements`) within `PEAK_ACCELERATION_TOLERANCE_PCT`, velocity 0.1 %"""
    exact_peaks, grid_peaks = (tr.motor_requirements(plan).table for plan in (exact, grid))
    assert list(grid_peaks["joint"]) == list(exact_peaks["joint"])
    for column, tolerance_pct in (("peak_accel_dps2", shape_grid.PEAK_ACCELERATION_TOLERANCE_PCT),
                                  ("peak_velocity_dps", 0.1)):
        off_pct = 100.0 * np.abs(np.asarray(grid_peaks[column]) / np.asarray(exact_peaks[column]) - 1.0)
        assert off_pct.max() <= tolerance_pct, (column, dict(zip(exact_peaks["joint"], off_pct)))


@pytest.mark.parametrize("options", [{"gait": "walk"}, {"model_set": "yi2013"}], ids=["walk only", "yi2013"])
def test_a_one_gait_plan_is_within_the_tolerance_too(model, options):
    """A plan of one gait (an explicit walk, the published set's walking) reads its one grid within `TOLERANCE_DEG`."""
    profile = ([0.0, 3.0, 6.0], [0.0, 1.8, 0.6])
    exact = _quiet(tr.plan_trajectory, model, profile, 250.0, **options)
    grid = _quiet(tr.plan_trajectory, model, profile, 250.0, shapes="grid", **options)
    error = max(float(np.abs(grid[name] - exact[name]).max()) for name in ANGLE_COLUMNS)
    assert 1e-9 < error <= shape_grid.TOLERANCE_DEG


def test_a_constant_speed_and_the_default_are_the_exact_path(model):
    """A constant speed plans exactly with either path; the default records no ``shapes`` (its bytes are kept)."""
    exact = tr.plan_trajectory(model, 1.4, 200.0, duration_s=2.0)
    grid = tr.plan_trajectory(model, 1.4, 200.0, duration_s=2.0, shapes="grid")
    assert np.array_equal(np.array([grid[c] for c in tr.COLUMNS]), np.array([exact[c] for c in tr.COLUMNS]))
    assert "shapes" not in exact.plan and grid.plan["shapes_phase_cells"] == shape_grid.PHASE_CELLS


def test_the_grids_are_kept_for_the_next_plan_and_bounded(model):
    """A second plan of the same request reads the grids built by the first; at most `CACHE_SIZE` are kept."""
    profile = ([0.0, 2.0], [1.0, 1.6])
    first = tr.plan_trajectory(model, profile, 100.0, shapes="grid", stream=True)
    second = tr.plan_trajectory(model, profile, 100.0, shapes="grid", stream=True)
    assert first._fill.__self__.grids is second._fill.__self__.grids
    for k in range(shape_grid.CACHE_SIZE + 1):
        tr.plan_trajectory(model, profile, 100.0, shapes="grid", shoulder_factor=0.1 * (k + 1), stream=True)
    assert len(shape_grid._grids) <= shape_grid.CACHE_SIZE
    grids = tr.plan_trajectory(model, profile, 100.0, shapes="grid", stream=True)._fill.__self__
    assert 0 < grids.memory_bytes < 60e6


@pytest.mark.parametrize(("options", "fragment"), [
    ({"shapes": "bilinear"}, "shapes 'bilinear' is not known; choose one of exact, grid"),
    ({"shapes": "grid", "method": "smootherstep"}, "not method 'smootherstep'"),
])
def test_the_planner_refuses_what_the_grid_path_cannot_do(model, options, fragment):
    """An unknown ``shapes``, or the grid with a method it does not sample, is refused naming it."""
    with pytest.raises(InputValueError, match=fragment):
        tr.plan_trajectory(model, ([0.0, 2.0], [1.0, 1.6]), 100.0, **options)


def test_the_controller_and_its_table_refuse_the_grid(model):
    """The controller reads its own table of the exact shapes: ``shapes="grid"`` is refused, not ignored."""
    with pytest.raises(InputValueError, match="GaitController takes no shapes"):
        GaitController(model, shapes="grid")
    with pytest.raises(InputValueError, match="takes no shapes"):
        build_table(model, shapes="grid")


def _cli(*args) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            status = main(list(args))
        except SystemExit as exc:   # argparse's usage errors
            status = exc.code
    return status, out.getvalue(), err.getvalue()


def test_the_command_line_plans_with_the_grid_and_says_so(tmp_path):
    """``gaitdata trajectory --shapes grid`` writes the path and its tolerance in the file's metadata."""
    profile = tmp_path / "profile.csv"
    profile.write_text("time_s,speed_mps\n0,1.0\n2,1.6\n", encoding="utf-8")
    out = tmp_path / "run.csv"
    status, _, err = _cli("trajectory", "--speed-profile", str(profile), "--rate", "100", "--shapes", "grid",
                          "--out", str(out), "--metadata", "header")
    assert status == 0, err
    header = "\n".join(line[1:] for line in out.read_text(encoding="utf-8").splitlines() if line.startswith("#"))
    metadata = json.loads(header[header.index("{"):header.rindex("}") + 1])
    plan = metadata.get("plan", metadata)
    assert plan["shapes"] == "grid" and plan["shapes_tolerance_deg"] == shape_grid.TOLERANCE_DEG


@pytest.mark.parametrize(("args", "fragment"), [
    (["--shapes", "fast"], "invalid choice: 'fast'"),
    (["--shapes", "grid", "--method", "smootherstep"], "not method 'smootherstep'"),
])
def test_the_command_line_refuses_a_bad_shapes_in_one_line(tmp_path, args, fragment):
    """A bad ``--shapes`` (or one the method cannot take) is one line naming it, and nothing is written."""
    out = tmp_path / "run.csv"
    status, _, err = _cli("trajectory", "--speed", "1.4", "--duration", "1", "--rate", "100", "--out", str(out),
                          *args)
    lines = [line for line in err.splitlines() if line.strip()]
    assert status == 2 and fragment in lines[-1] and "Traceback" not in err and not out.exists(), err


def test_a_preset_plans_with_the_grid_and_its_sidecar_says_so(tmp_path):
    """``gaitdata scenario run CPFA --shapes grid`` plans the preset with the grid; the sidecar records the path."""
    out = tmp_path / "cpfa.csv"
    status, _, err = _cli("scenario", "run", "CPFA", "--rate", "100", "--shapes", "grid", "--out", str(out),
                          "--metadata", "sidecar")
    assert status == 0, err
    metadata = json.loads((tmp_path / "cpfa.csv.json").read_text(encoding="utf-8"))
    assert metadata["options"]["shapes"] == "grid"
    assert metadata["plan"]["shapes"] == "grid" and metadata["plan"]["gaits_used"] == ["walk", "run"]
    assert metadata["plan"]["shapes_acceleration_tolerance_dps2"] == shape_grid.ACCELERATION_TOLERANCE_DPS2


def test_a_preset_refuses_a_bad_shapes_in_one_line(tmp_path):
    """``scenario run`` with an unknown ``--shapes``: one line naming it and the choices, exit 2, nothing written."""
    out = tmp_path / "cpfa.csv"
    status, _, err = _cli("scenario", "run", "CPFA", "--rate", "100", "--out", str(out), "--shapes", "fast")
    lines = [line for line in err.splitlines() if line.strip()]
    assert status == 2 and "invalid choice: 'fast' (choose from 'exact', 'grid')" in lines[-1], err
    assert "Traceback" not in err and not out.exists()
