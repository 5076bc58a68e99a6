"""The shoulders: the measured arm swing by default (offset + gain x opposite hip at t - lag), the
paper's opposite hip as ``shoulder="paper"``, the factor about the arm's cycle mean, standing, a
changing speed, the fallback for a model set without arm data, and the command-line option.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from gaitdata import trajectory as tr
from gaitdata.cli import main
from gaitdata.errors import InputValueError

RATE_HZ = 1000.0
#: (population, gait, speed m/s, height cm): walking, running, a child, a tall adult.
CONSTANT_CASES = [("adult", "walk", 1.3, None), ("adult", "run", 3.5, None), ("child", "walk", 1.0, 115.0),
                  ("adult", "walk", 1.6, 190.0), ("adult", "run", 4.5, 175.0)]


def _quiet_params(model, speed, **options):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return model.params(speed, **options)


def _cycles(model, speed, options, *, strides=3, **more):
    """A constant-speed trajectory of a few whole strides at 1 kHz, and its stride period (s)."""
    period = 1.0 / tr.stride_frequency_hz(model, speed, **options)
    return tr.plan_trajectory(model, speed, RATE_HZ, duration_s=strides * period, **options, **more), period


def _opposite_hip_at(trajectory, lag_pct: float, hip: str) -> np.ndarray:
    """The trajectory's own ``hip`` column at each sample's phase - lag (periodic interpolation in phase)."""
    phase = trajectory.phase
    one = phase < phase[0] + 1.0        # one whole stride of samples
    at = (phase - lag_pct / 100.0 - phase[0]) % 1.0 + phase[0]
    return np.interp(at, phase[one], trajectory[hip][one], period=1.0)


@pytest.mark.parametrize("population, gait, speed, height", CONSTANT_CASES)
def test_the_default_shoulder_is_the_measured_arm_model(model, population, gait, speed, height):
    """shoulder_left = offset + gain x hip_right(t - lag), right from hip_left, the values from params."""
    options = dict(population=population, gait=gait, height_cm=height)
    params = _quiet_params(model, speed, **options)
    offset, gain, lag = (float(params[n]) for n in ("shoulder_offset_deg", "shoulder_gain_ratio", "shoulder_lag_pct"))
    trajectory, _ = _cycles(model, speed, options)
    for shoulder, hip in (("shoulder_left_deg", "hip_right_deg"), ("shoulder_right_deg", "hip_left_deg")):
        expected = offset + gain * _opposite_hip_at(trajectory, lag, hip)
        assert np.abs(trajectory[shoulder] - expected).max() < 0.01, shoulder
    assert trajectory.plan["shoulder"] == "data" and "measured arm swing" in trajectory.plan["shoulder_rule"]
    # not the paper's rule: the arm is offset (back) and swings less than the hip
    assert np.abs(trajectory["shoulder_left_deg"] - trajectory["hip_right_deg"]).max() > 5.0


@pytest.mark.parametrize("factor", [0.0, 0.6, 1.0, 1.5])
def test_the_paper_option_is_factor_times_the_opposite_hip(model, factor):
    trajectory, _ = _cycles(model, 1.3, {}, shoulder="paper", shoulder_factor=factor)
    np.testing.assert_array_equal(trajectory["shoulder_left_deg"], factor * trajectory["hip_right_deg"])
    np.testing.assert_array_equal(trajectory["shoulder_right_deg"], factor * trajectory["hip_left_deg"])
    assert "Yi et al. 2013" in trajectory.plan["shoulder_rule"] and trajectory.notes == []


@pytest.mark.parametrize("gait, speed", [("walk", 1.3), ("run", 3.5), ("auto", 2.16)])
@pytest.mark.parametrize("factor", [0.0, 0.5, 1.5])
def test_the_factor_scales_the_swing_about_the_cycle_mean(model, gait, speed, factor):
    """The cycle mean (over whole strides, from the samples) is kept; the swing about it is times the factor.

    ``auto`` at 2.16 m/s is inside the walk -> run band (both gaits blended).
    """
    options = dict(gait=gait)
    one, period = _cycles(model, speed, options)
    scaled, _ = _cycles(model, speed, options, shoulder_factor=factor)
    still, _ = _cycles(model, speed, options, shoulder_factor=0.0)   # the arm held at its cycle mean
    whole = one.time_s < 3 * period - 0.5 / RATE_HZ
    for name in ("shoulder_left_deg", "shoulder_right_deg"):
        mean = float(still[name][0])
        assert np.ptp(still[name]) < 1e-9
        # the samples cover whole strides only to within a sample: their mean is that close to the cycle's
        window = np.ptp(one[name]) / whole.sum()
        assert one[name][whole].mean() == pytest.approx(mean, abs=max(2e-3, window))
        np.testing.assert_allclose(scaled[name] - mean, factor * (one[name] - mean), atol=2e-3)
    assert np.ptp(one["shoulder_left_deg"]) > 10.0


@pytest.mark.parametrize("shoulder", ["data", "paper"])
@pytest.mark.parametrize("factor", [0.5, 1.0, 1.5])
def test_standing_is_the_standing_pose(model, shoulder, factor):
    """At speed 0, and wherever a start-and-stop profile stands, every joint is at 0 deg."""
    still = tr.plan_trajectory(model, 0.0, 100, duration_s=1.0, shoulder=shoulder, shoulder_factor=factor)
    assert all((still[c] == 0).all() for c in tr.COLUMNS[3:])
    profile, _ = tr.motion_profile(1.4, duration_s=8.0, start_distance_m=2.0, stop_distance_m=2.0,
                                   stand_before_s=1.0, stand_after_s=1.0)
    run = tr.plan_trajectory(model, profile, 500, shoulder=shoulder, shoulder_factor=factor)
    standing = run.speed_mps == 0
    assert standing.sum() > 500 and (np.vstack([run[c] for c in tr.COLUMNS[3:]])[:, standing] == 0).all()


@pytest.mark.parametrize("factor", [1.0, 0.5])
def test_a_changing_speed_keeps_the_shoulder_velocity_continuous(model, factor):
    """Start, walk -> run crossing, run, stop: no step in the shoulders' velocity (as the scenarios check:
    the largest velocity change between two samples within 1.5 x peak acceleration x dt).
    """
    profile = tr.as_speed_profile(([0, 1, 4, 6, 9, 12, 14], [0, 0, 1.4, 1.4, 3.5, 3.5, 0]))
    dt = 1.0 / RATE_HZ
    run = tr.plan_trajectory(model, profile, RATE_HZ, shoulder_factor=factor)
    assert run.plan["gaits_used"] == ["walk", "run"]
    for name in ("shoulder_left_deg", "shoulder_right_deg"):
        velocity = np.diff(run[name]) / dt
        accel = np.diff(velocity) / dt
        assert np.abs(np.diff(velocity)).max() <= 1.5 * np.abs(accel).max() * dt
        # and the acceleration is bounded as the hip's is (no spike where the style changes)
        hip_accel = np.abs(np.diff(run["hip_right_deg"], 2)).max() / dt**2
        assert np.abs(accel).max() < hip_accel


def test_the_varying_speed_kernel_gives_the_constant_speed_arm(model):
    """plan_angles at one speed (the constant-speed kernel) and at speeds that differ per sample
    (the varying one) give the same shoulders at the same (speed, phase), factor 1 and not.
    """
    speeds = np.array([0.3, 1.3, 2.1, 2.17, 3.5])
    plan = tr.plan_speed_grid(model, speeds)
    phases = np.linspace(0.0, 1.0, 257)
    for factor in (1.0, 0.7):
        mixed = tr.plan_angles(plan, np.tile(phases, speeds.size), np.repeat(speeds, phases.size),
                               shoulder_factor=factor)
        for k, speed in enumerate(speeds):
            alone = tr.plan_angles(plan, phases, speed, shoulder_factor=factor)
            part = slice(k * phases.size, (k + 1) * phases.size)
            for name in ("shoulder_left_deg", "shoulder_right_deg"):
                np.testing.assert_allclose(mixed[name][part], alone[name], atol=1e-3, err_msg=f"{name} {speed}")


def test_a_model_set_without_arm_data_uses_the_paper_rule_and_says_so(model):
    trajectory = tr.plan_trajectory(model, 1.3, 100, duration_s=1.0, model_set="yi2013")
    np.testing.assert_array_equal(trajectory["shoulder_left_deg"], trajectory["hip_right_deg"])
    note = next(n for n in trajectory.notes if n.startswith("shoulder:"))
    assert "no measured arm swing" in note and "paper's proposal" in note
    assert "Yi et al. 2013" in trajectory.plan["shoulder_rule"]
    asked = tr.plan_trajectory(model, 1.3, 100, duration_s=1.0, model_set="yi2013", shoulder="paper")
    assert not any(n.startswith("shoulder:") for n in asked.notes)


def test_a_bad_shoulder_rule_is_one_line(model):
    with pytest.raises(InputValueError) as caught:
        tr.plan_trajectory(model, 1.3, 100, duration_s=1.0, shoulder="hip")
    assert str(caught.value) == "shoulder rule 'hip' is not known; choose one of data, paper"
    with pytest.raises(InputValueError, match="shoulder rule"):
        tr.plan_angles(tr.plan_speed_grid(model, [1.3]), [0.0], 1.3, shoulder=None)


@pytest.mark.parametrize("command", [["trajectory", "--speed", "1.3", "--duration", "1", "--rate", "50"],
                                     ["motors", "--speed", "1.3", "--duration", "1", "--rate", "200"]])
def test_the_command_line_option(capsys, tmp_path, command):
    out = ["--out", str(tmp_path / "out.csv")]
    for rule in ("data", "paper"):
        assert main(command + ["--shoulder", rule] + out) == 0
    capsys.readouterr()
    with pytest.raises(SystemExit) as caught:
        main(command + ["--shoulder", "hip"] + out)
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert caught.value.code == 2 and len(lines) == 1 and lines[0].startswith("gaitdata: error: ")
    assert "--shoulder" in lines[0] and "data" in lines[0] and "paper" in lines[0]


def test_the_trajectory_command_writes_the_rule_asked_for(tmp_path):
    paths = {rule: tmp_path / f"{rule}.csv" for rule in ("data", "paper")}
    for rule, path in paths.items():
        assert main(["trajectory", "--speed", "1.3", "--duration", "2", "--rate", "100", "--shoulder", rule,
                     "--shoulder-factor", "0.8", "--out", str(path)]) == 0
    data, paper = (np.genfromtxt(paths[r], delimiter=",", names=True) for r in ("data", "paper"))
    np.testing.assert_allclose(paper["shoulder_left_deg"], 0.8 * paper["hip_right_deg"], atol=1e-6)
    assert np.abs(data["shoulder_left_deg"] - paper["shoulder_left_deg"]).max() > 5.0


def test_a_changing_speed_in_several_chunks_is_the_arm_of_one_chunk(model, monkeypatch):
    """A shoulder factor other than 1 along a changing speed, evaluated 100 samples at a time: the setpoints
    of one chunk to rounding (the phase is summed chunk by chunk; the arm's centre tables, made for the first
    chunk, serve the others).
    """
    from gaitdata.trajectory import evaluate

    # a narrow speed range (1.0-1.2 m/s) at 200 Hz: the centre tables are one cycle mean per grid node
    # it spans, most of the plan's cost; the property does not depend on the range or the rate
    profile = tr.as_speed_profile(([0, 1, 2], [1.0, 1.2, 1.1]))
    whole = tr.plan_trajectory(model, profile, 200.0, shoulder_factor=0.5)
    monkeypatch.setattr(evaluate, "CHUNK_SAMPLES", 100)
    chunked = tr.plan_trajectory(model, profile, 200.0, shoulder_factor=0.5)
    assert len(whole) > 3 * 100 and chunked.columns == whole.columns
    for name in whole.columns:
        np.testing.assert_allclose(chunked[name], whole[name], rtol=0, atol=1e-9, err_msg=name)
