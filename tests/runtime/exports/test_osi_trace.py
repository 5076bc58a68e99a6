"""OSI traces read back with the ASAM OSI bindings: complete chains, pitches, positions, base pose (issue 19 item 3)."""

from __future__ import annotations

import math
import struct

import numpy as np
import pytest

from gaitdata import GaitModel
from gaitdata import scenarios as sc
from gaitdata.errors import InputValueError, OptionalDependencyError
from gaitdata.exports.osi_trace import read_osi_trace, write_osi_trace
from gaitdata.exports.skeleton import BONE_TYPES, TREE
from gaitdata.scaling import trapezoid

pytestmark = pytest.mark.filterwarnings("ignore::gaitdata.errors.ExtrapolationWarning")
RATE = 100.0


@pytest.fixture(scope="module")
def planned():
    return sc.run_preset(GaitModel.load(), "CPNA", rate_hz=RATE).trajectory


@pytest.fixture(scope="module")
def trace(planned, tmp_path_factory):
    path = tmp_path_factory.mktemp("osi") / "cpna.osi"
    write_osi_trace(path, planned, height_m=1.8, start_xy_m=(10.0, -4.0), heading_rad=math.pi / 2)
    return path


def _bones(message):
    names = {v: k for k, v in BONE_TYPES.items()}
    return {names[b.type]: b for b in message.moving_object[0].pedestrian_attributes.skeleton_bone}


def _rotation(yaw, pitch, roll):
    """z-y'-x'' rotation matrix, written out independently of the writer."""
    cz, sz, cy, sy = math.cos(yaw), math.sin(yaw), math.cos(pitch), math.sin(pitch)
    cx, sx = math.cos(roll), math.sin(roll)
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    return rz @ ry @ rx


def test_the_official_reader_reads_every_message(trace, planned):
    """osi3trace's OSITrace reads the file as a single-channel binary trace: one GroundTruth per sample."""
    from osi3trace.osi_trace import OSITrace

    messages = list(OSITrace(str(trace), "GroundTruth"))
    assert len(messages) == len(planned) == len(read_osi_trace(trace))
    data = trace.read_bytes()
    (first,) = struct.unpack_from("<I", data, 0)
    assert messages[0].SerializeToString() == data[4:4 + first]  # length prefix: little-endian uint32
    assert messages[0].version.version_major == 3 and messages[0].moving_object[0].type == 3  # TYPE_PEDESTRIAN


def test_every_chain_is_complete_back_to_the_root(trace):
    """Every bone OSI defines is there, and each one's chain of parents reaches the root."""
    for message in read_osi_trace(trace)[::50]:
        bones = _bones(message)
        assert set(bones) == set(BONE_TYPES)
        for bone in bones:
            chain, parent = [bone], TREE[bone][0]
            while parent is not None:
                assert parent in bones, (bone, parent)
                chain.append(parent)
                parent = TREE[parent][0]
            assert chain[-1] == "ROOT"


def test_leg_and_arm_pitches_are_the_trajectory_angles(trace, planned):
    """Upper leg -hip, lower leg knee - hip, upper arm -shoulder (rad), within 1e-6 rad, every sample."""
    worst = 0.0
    for k, message in enumerate(read_osi_trace(trace)):
        bones = _bones(message)
        for side, s in (("left", "L"), ("right", "R")):
            hip, knee = math.radians(planned[f"hip_{side}_deg"][k]), math.radians(planned[f"knee_{side}_deg"][k])
            shoulder = math.radians(planned[f"shoulder_{side}_deg"][k])
            worst = max(worst, abs(bones[f"UPPER_LEG_{s}"].orientation.pitch + hip),
                        abs(bones[f"LOWER_LEG_{s}"].orientation.pitch - (knee - hip)),
                        abs(bones[f"UPPER_ARM_{s}"].orientation.pitch + shoulder))
    assert worst < 1e-6 and max(abs(planned["hip_left_deg"])) > 10  # the legs do swing


def test_a_bone_starts_where_its_parent_ends(trace):
    """Each bone's position is its parent's position plus the parent's length along its oriented rest axis."""
    worst = 0.0
    for message in read_osi_trace(trace)[::7]:
        bones = _bones(message)
        for bone, (parent, _, _) in TREE.items():
            if parent is None or bone.startswith("UPPER_LEG"):
                continue  # the root; the legs start at the hip joints, beside the root (see the skeleton module)
            p = bones[parent]
            rest = np.array(TREE[parent][1])
            o = p.orientation
            expected = np.array([p.position.x, p.position.y, p.position.z]) + p.length * (
                _rotation(o.yaw, o.pitch, o.roll) @ rest)
            got = np.array([bones[bone].position.x, bones[bone].position.y, bones[bone].position.z])
            worst = max(worst, float(np.abs(got - expected).max()))
    assert worst < 1e-6  # lengths are float32 in OSI


def test_orientation_rate_and_base_pose_follow_the_plan(trace, planned):
    """Pitch rates match the change of pitch; the base walks the heading at the planned speed."""
    messages = read_osi_trace(trace)
    pitch = np.array([_bones(m)["LOWER_LEG_R"].orientation.pitch for m in messages])
    rate = np.array([_bones(m)["LOWER_LEG_R"].orientation_rate.pitch for m in messages])
    central = (pitch[2:] - pitch[:-2]) * RATE / 2
    assert np.abs(central - rate[1:-1]).max() < 0.05 * np.abs(rate).max()
    base = [m.moving_object[0].base for m in messages]
    y = np.array([b.position.y for b in base])
    assert base[0].position.x == pytest.approx(10.0) and y[0] == pytest.approx(-4.0)
    walked = float(trapezoid(planned.speed_mps, planned.time_s))
    assert y[-1] - y[0] == pytest.approx(walked, rel=1e-9) and np.ptp([b.position.x for b in base]) < 1e-9
    assert [b.velocity.y for b in base] == pytest.approx(list(planned.speed_mps), abs=1e-12)
    assert base[0].orientation.yaw == pytest.approx(math.pi / 2) and base[0].position.z == pytest.approx(0.9)
    assert messages[1].timestamp.nanos == 10_000_000


def test_rate_option_and_errors(planned, tmp_path, monkeypatch):
    """A trace rate that divides the setpoint rate keeps every k-th sample; others, and no osi3, are one line."""
    path = write_osi_trace(tmp_path / "t.osi", planned, height_m=1.8, rate_hz=25)
    assert len(read_osi_trace(path)) == len(range(0, len(planned), 4))
    with pytest.raises(InputValueError, match="must divide the setpoint rate 100 Hz"):
        write_osi_trace(tmp_path / "u.osi", planned, height_m=1.8, rate_hz=30)
    (tmp_path / "cut.osi").write_bytes(path.read_bytes()[:-3])
    with pytest.raises(InputValueError, match="cut off"):
        read_osi_trace(tmp_path / "cut.osi")
    import importlib

    real = importlib.import_module
    monkeypatch.setattr("gaitdata._optional.importlib.import_module",
                        lambda name, *a: (_ for _ in ()).throw(ImportError(name)) if name.startswith("osi3")
                        else real(name, *a))
    with pytest.raises(OptionalDependencyError, match=r"pip install 'gaitdata\[osi\]'"):
        write_osi_trace(tmp_path / "v.osi", planned, height_m=1.8)
