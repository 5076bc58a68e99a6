"""Joint torques with gravity and the thigh-shank coupling against independent closed forms (issue 19 item 5)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from gaitdata import GaitModel
from gaitdata import scenarios as sc
from gaitdata.errors import InputValueError
from gaitdata.trajectory.duty import SeriesRun, duty_over_runs
from gaitdata.trajectory.dynamics import (
    LimbSegments,
    Link,
    arm_torque_nm,
    leg_torques_nm,
    read_segments,
    segments_from_anthropometry,
)
from gaitdata.trajectory.sizing import motor_sizing

pytestmark = pytest.mark.filterwarnings("ignore::gaitdata.errors.ExtrapolationWarning")
G = 9.80665
LEG = LimbSegments(Link(8.0, 0.44, 0.18, 0.15), Link(3.5, 0.45, 0.20, 0.06), Link(3.0, 0.75, 0.33, 0.12), "test")


def _moment(r, f):
    """Moment of a force f at r in the direction of increasing angle (x forward, z up, angle from -z toward +x)."""
    return r[0] * f[1] - r[1] * f[0]


def test_static_double_pendulum():
    """Held still at any angles: hip = g [(m1 a1 + m2 L1) sin phi1 + m2 a2 sin phi2], knee = -m2 g a2 sin phi2."""
    t, s = LEG.thigh, LEG.shank
    rng = np.random.default_rng(3)
    for _ in range(20):
        hip, knee = rng.uniform(-0.8, 0.8), rng.uniform(0, 1.2)
        phi2 = hip - knee
        h, k = leg_torques_nm(LEG, hip, knee, 0, 0, 0, 0, g_mps2=G)
        assert h == pytest.approx(G * ((t.mass_kg * t.com_m + s.mass_kg * t.length_m) * math.sin(hip)
                                       + s.mass_kg * s.com_m * math.sin(phi2)), rel=1e-12, abs=1e-12)
        assert k == pytest.approx(-s.mass_kg * G * s.com_m * math.sin(phi2), rel=1e-12, abs=1e-12)


def test_locked_knee_is_one_rigid_pendulum():
    """Knee held at 0: the hip drives one body, I_hip phi'' + M g c sin phi, its inertia by parallel axes."""
    t, s = LEG.thigh, LEG.shank
    inertia = t.inertia_kgm2 + t.mass_kg * t.com_m ** 2 + s.inertia_kgm2 + s.mass_kg * (t.length_m + s.com_m) ** 2
    moment = t.mass_kg * t.com_m + s.mass_kg * (t.length_m + s.com_m)
    time = np.linspace(0, 2, 401)
    w = 2 * math.pi * 0.9
    phi, rate, accel = 0.5 * np.sin(w * time), 0.5 * w * np.cos(w * time), -0.5 * w * w * np.sin(w * time)
    zero = np.zeros_like(time)
    h, _ = leg_torques_nm(LEG, phi, zero, rate, zero, accel, zero, g_mps2=G)
    assert np.abs(h - (inertia * accel + moment * G * np.sin(phi))).max() < 1e-10
    # at its natural frequency and a small amplitude the pendulum swings by itself: almost no torque
    w0 = math.sqrt(moment * G / inertia)
    eps = 1e-3
    phi = eps * np.sin(w0 * time)
    h, _ = leg_torques_nm(LEG, phi, zero, eps * w0 * np.cos(w0 * time), zero, -eps * w0 ** 2 * np.sin(w0 * time), zero,
                          g_mps2=G)
    assert np.abs(h).max() < 1e-6 * moment * G


def test_shank_swinging_from_a_held_thigh_newton_euler():
    """Thigh held, shank swinging: hip and knee torques equal a Newton-Euler balance of each link."""
    t, s = LEG.thigh, LEG.shank
    hip = 0.3
    time = np.linspace(0, 1, 101)
    w = 5.0
    phi2 = hip - (0.6 + 0.5 * np.sin(w * time))  # knee = 0.6 + 0.5 sin(w t)
    d2, dd2 = -0.5 * w * np.cos(w * time), 0.5 * w * w * np.sin(w * time)
    knee, knee_rate, knee_accel = hip - phi2, -d2, -dd2
    h, k = leg_torques_nm(LEG, np.full_like(time, hip), knee, 0 * time, knee_rate, 0 * time, knee_accel, g_mps2=G)
    knee_at = t.length_m * np.array([math.sin(hip), -math.cos(hip)])
    for i in range(time.size):
        p, v, a = phi2[i], d2[i], dd2[i]
        centre = knee_at + s.com_m * np.array([math.sin(p), -math.cos(p)])
        acc = s.com_m * (a * np.array([math.cos(p), math.sin(p)]) + v * v * np.array([-math.sin(p), math.cos(p)]))
        force = s.mass_kg * acc + np.array([0.0, s.mass_kg * G])  # on the shank, from the thigh
        on_shank = s.inertia_kgm2 * a - _moment(knee_at - centre, force)
        hip_torque = -_moment(t.com_m * np.array([math.sin(hip), -math.cos(hip)]), [0.0, -t.mass_kg * G]) \
            - _moment(knee_at, -force) + on_shank
        assert k[i] == pytest.approx(-on_shank, abs=1e-9) and h[i] == pytest.approx(hip_torque, abs=1e-9)


def test_carriage_acceleration_and_the_arm():
    """A hanging leg on an accelerating carriage needs M c A; the arm is a pendulum from the shoulder."""
    t, s = LEG.thigh, LEG.shank
    h, k = leg_torques_nm(LEG, 0.0, 0.0, 0, 0, 0, 0, carriage_accel_mps2=2.0, g_mps2=G)
    assert h == pytest.approx(2.0 * (t.mass_kg * t.com_m + s.mass_kg * (t.length_m + s.com_m)))
    assert k == pytest.approx(-2.0 * s.mass_kg * s.com_m)
    arm = LEG.arm
    assert arm_torque_nm(LEG, 0.4, 1.0, 3.0, g_mps2=G) == pytest.approx(
        (arm.inertia_kgm2 + arm.mass_kg * arm.com_m ** 2) * 3.0 + arm.mass_kg * arm.com_m * G * math.sin(0.4))


def test_anthropometric_links_and_the_other_arm_reading():
    """De Leva's fractions scaled: the thigh's mass and centre of mass; the arm's two readings bracket each other."""
    links = segments_from_anthropometry(1.8, 80.0)
    assert links.thigh.mass_kg == pytest.approx(0.1416 * 80) and links.thigh.length_m == pytest.approx(0.245 * 1.8)
    assert links.thigh.com_m == pytest.approx(0.4095 * 0.245 * 1.8)
    assert links.shank.mass_kg == pytest.approx((0.0433 + 0.0137) * 80)
    distal = segments_from_anthropometry(1.8, 80.0, arm_com_from="distal")
    assert distal.arm.mass_kg == links.arm.mass_kg and distal.arm.com_m < links.arm.com_m
    with pytest.raises(InputValueError, match="sex"):
        segments_from_anthropometry(1.8, 80.0, sex="other")


def test_segments_file(tmp_path):
    """The mannequin's own links from JSON; a bad file is one line naming the problem."""
    data = {name: vars(getattr(LEG, name)) for name in ("thigh", "shank", "arm")}
    path = tmp_path / "m.json"
    path.write_text(json.dumps(data))
    assert read_segments(path).thigh == LEG.thigh
    data["arm"]["com_m"] = 2.0
    path.write_text(json.dumps(data))
    with pytest.raises(InputValueError, match="beyond its length"):
        read_segments(path)
    path.write_text('{"thigh": 1}')
    with pytest.raises(InputValueError, match="give an object with thigh, shank, arm"):
        read_segments(path)


def test_sizing_gear_and_series():
    """The gear divides the torque and multiplies the speed; a series' RMS and duty combine its runs exactly."""
    model = GaitModel.load()
    preset = sc.get_preset("CPNA")
    profile, phases = preset.profile()
    links = segments_from_anthropometry(preset.height_m, 75.0)
    sizing = motor_sizing(model, profile, duration_s=phases["duration_s"], rate_hz=1000, segments=links,
                          gear_ratio=40, gear_efficiency=0.8, **preset.plan_options())
    row = sizing.row("hip_right")
    assert row["peak_motor_torque_nm"] == pytest.approx(row["peak_torque_nm"] / (40 * 0.8))
    assert row["peak_motor_speed_rpm"] == pytest.approx(row["peak_velocity_dps"] * 40 / 6)
    plain = motor_sizing(model, profile, duration_s=phases["duration_s"], rate_hz=1000, **preset.plan_options())
    assert plain.row("hip_right")["peak_velocity_dps"] == row["peak_velocity_dps"]
    said = plain.plan.get("notes", [])    # the links' note and theirs follow the plan's own notes
    own = sizing.plan["notes"][len(said)]
    assert sizing.plan["notes"] == [*said, own, *links.notes]
    assert own.startswith("torque with gravity") and links.source in own
    assert row["peak_torque_nm"] > 20  # gravity and the shank: far above a bare inertia
    run = SeriesRun(preset.name, profile, phases["duration_s"], preset.plan_options())
    series = duty_over_runs(model, [run, run], rest_s=10.0, rate_hz=1000, segments=links)
    length = row["duration_s"]
    hip = series.joint("hip_right")
    assert series.total_s == pytest.approx(2 * (length + 10))
    assert hip["rms_torque_nm"] == pytest.approx(row["rms_torque_nm"] * math.sqrt(length / (length + 10)))
    standing = sizing.row("hip_right", "standing")["duration_s"]
    assert hip["duty"] == pytest.approx((length - standing) / (length + 10))
    with pytest.raises(InputValueError, match="not both"):
        motor_sizing(model, profile, duration_s=phases["duration_s"], rate_hz=1000, segments=links,
                     inertia_kgm2="0.1", **preset.plan_options())


def test_links_and_limb_segments_are_frozen():
    """A Link and a LimbSegments cannot be changed once made (a sized motor's inputs stay as given)."""
    import dataclasses

    with pytest.raises(dataclasses.FrozenInstanceError):
        LEG.thigh.mass_kg = 1.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        LEG.source = "changed"


def test_a_thigh_s_inertia_is_its_mass_times_the_square_of_its_radius_of_gyration():
    """The thigh of a 1.8 m, 80 kg man (de Leva 1996): I = m (r L)^2 about its centre of mass (r: gyration)."""
    from gaitdata.trajectory.dynamics import DE_LEVA_1996, PROPORTIONS

    segments = segments_from_anthropometry(1.8, 80.0)
    thigh = segments.thigh
    fraction, com, radius = DE_LEVA_1996["male"]["thigh"]
    assert thigh.length_m == pytest.approx((PROPORTIONS["hip_height"] - PROPORTIONS["knee_height"]) * 1.8, rel=1e-12)
    assert segments.shank.length_m == pytest.approx((PROPORTIONS["knee_height"] - PROPORTIONS["ankle_height"]) * 1.8,
                                                    rel=1e-12)
    assert thigh.mass_kg == pytest.approx(fraction * 80.0, rel=1e-12)
    assert thigh.com_m == pytest.approx(com * thigh.length_m, rel=1e-12)
    assert thigh.inertia_kgm2 == pytest.approx(thigh.mass_kg * (radius * thigh.length_m) ** 2, rel=1e-12)


def test_the_sizing_torques_are_the_leg_dynamics_of_the_planned_angles():
    """Walking 1.2 m/s at 1 kHz: the sized hip and knee peak torques are leg_torques_nm of the angles' derivatives."""
    from gaitdata import trajectory as tr

    model = GaitModel.load()
    links = segments_from_anthropometry(1.75, 75.0)
    sizing = motor_sizing(model, 1.2, duration_s=2.0, rate_hz=1000, segments=links)
    run = tr.plan_trajectory(model, 1.2, 1000, duration_s=2.0)
    dt = 1e-3
    rad = {j: np.radians(run[f"{j}_right_deg"]) for j in ("hip", "knee")}
    rate = {j: np.gradient(v, dt) for j, v in rad.items()}
    accel = {j: np.gradient(v, dt) for j, v in rate.items()}
    hip, knee = leg_torques_nm(links, rad["hip"], rad["knee"], rate["hip"], rate["knee"], accel["hip"],
                               accel["knee"], 0.0)
    inner = slice(3, -3)   # the sizing's stencils need 3 samples each side
    for joint, torque in (("hip_right", hip), ("knee_right", knee)):
        assert sizing.row(joint)["peak_torque_nm"] == pytest.approx(np.abs(torque[inner]).max(), rel=0.01)
