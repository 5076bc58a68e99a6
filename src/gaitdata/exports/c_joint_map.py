"""The drives' map in the C controller (``gaitdata table --format c --joint-map FILE.csv``): `gd_motor`.

A `JointMap` (sign, offset, gear ratio, encoder counts per joint; ``--joint-map``'s CSV, read by
`read_joint_map`) becomes four constant arrays and one function, ``gd_motor(&setpoints, &motor)``:
each joint's drive position, velocity and acceleration from a tick's `gd_setpoints`, the numbers
`GaitController(joint_map=...).motor()` gives for the same tick (`MotorSetpoints`). The C
repeats the one definition, `JointMap.position` and `JointMap.rate_scale`, operation for
operation (in double: the same roundings):

- position = (sign x angle + offset_deg) x gear_ratio, then x (counts_per_rev / 360) for a joint
  in counts;
- scale = sign x gear_ratio, then x counts_per_rev / 360 for a joint in counts; velocity =
  scale x velocity_dps, acceleration = scale x accel_dps2.

Without a map nothing of this is written (the C files are byte for byte those of before).
"""

from __future__ import annotations

from ..trajectory.joint_map import JointMap, map_rule
from ..trajectory.output import JOINTS
from .c_source import fill

__all__ = ["MOTOR_FUNCTIONS", "joint_map_record", "joint_map_header", "joint_map_source"]

#: What the ``.h`` of a C export with a joint map declares beyond the controller's entry points.
MOTOR_FUNCTIONS = ("gd_motor",)

_HEADER = r"""
/* ---- the drives' map (--joint-map; gaitdata JointMap.position, JointMap.rate_scale) --------- */
#define GD_JOINT_MAP 1
typedef struct {                    /* one tick's setpoints on the drives' side, GD_HIP_LEFT .. GD_SHOULDER_RIGHT */
    gd_real position[GD_JOINTS];    /* counts where gd_motor_in_counts[k], else motor deg */
    gd_real velocity[GD_JOINTS];    /* counts/s or motor deg/s */
    gd_real accel[GD_JOINTS];       /* counts/s^2 or motor deg/s^2 */
} gd_motor_setpoints;
extern const int gd_motor_in_counts[GD_JOINTS];   /* 1: the drive takes encoder counts; 0: motor deg */
/* The drives' position, velocity and acceleration of a tick's setpoints (GaitController.motor()). */
void gd_motor(const gd_setpoints *s, gd_motor_setpoints *out);
"""

_SOURCE = r"""
/* ---- the drives' map (@SOURCE@) ---- */
static const gd_real gd_map_sign[GD_JOINTS] = {@SIGN@};
static const gd_real gd_map_offset_deg[GD_JOINTS] = {@OFFSET@};
static const gd_real gd_map_gear_ratio[GD_JOINTS] = {@GEAR@};
static const gd_real gd_map_counts_per_rev[GD_JOINTS] = {@COUNTS@};   /* 0: motor deg */
const int gd_motor_in_counts[GD_JOINTS] = {@IN_COUNTS@};

void gd_motor(const gd_setpoints *s, gd_motor_setpoints *out) {
    int k;
    for (k = 0; k < GD_JOINTS; ++k) {
        gd_real position = (gd_map_sign[k] * s->angles_deg[k] + gd_map_offset_deg[k]) * gd_map_gear_ratio[k];
        gd_real scale = gd_map_sign[k] * gd_map_gear_ratio[k];
        if (gd_motor_in_counts[k]) {      /* JointMap.position's x (c / 360), rate_scale's x c / 360 */
            position = position * (gd_map_counts_per_rev[k] / GD_R(360.0));
            scale = scale * gd_map_counts_per_rev[k] / GD_R(360.0);
        }
        out->position[k] = position;
        out->velocity[k] = scale * s->velocity_dps[k];
        out->accel[k] = scale * s->accel_dps2[k];
    }
}
"""


def joint_map_record(mapping: JointMap, *, applied: str) -> dict:
    """The map as a table's metadata records it: its joints and source, the rule, and where it is applied."""
    return dict(mapping.to_dict(), rule=map_rule(mapping), applied=applied)


def joint_map_header() -> str:
    """The ``.h`` part: `gd_motor_setpoints`, `gd_motor_in_counts` and `gd_motor`'s declaration."""
    return _HEADER


def joint_map_source(mapping: JointMap) -> str:
    """The ``.c`` part: the map's constants (`JOINTS` order) and `gd_motor`."""
    from .c_controller import real_literal  # the controller's literal rule (c_controller imports this module)

    def row(values) -> str:
        return ", ".join(real_literal(v) for v in values)

    return fill(_SOURCE, SOURCE=_comment_safe(mapping.source or "a JointMap"),
                SIGN=row(mapping.sign.get(j, 1.0) for j in JOINTS),
                OFFSET=row(mapping.offset_deg.get(j, 0.0) for j in JOINTS),
                GEAR=row(mapping.gear_ratio.get(j, 1.0) for j in JOINTS),
                COUNTS=row(mapping.counts_per_rev.get(j, 0.0) for j in JOINTS),
                IN_COUNTS=", ".join("1" if mapping.in_counts(j) else "0" for j in JOINTS))


def _comment_safe(text: str) -> str:
    """A path inside a C comment: no ``*/`` or line break can end it early."""
    return str(text).replace("*/", "* /").replace("\n", " ").replace("\r", " ")
