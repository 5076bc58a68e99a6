"""The C controller: `GaitController`'s algorithm and the compact table, in a ``.c`` and a small ``.h``.

The C follows `gaitdata.controller.loop` step by step (its module docstring: input checks and
faults, carrier distance, tracker, standstill detector, phase from distance, shape speed,
targets and limits; `stop`, `emergency_stop`, `reset`), with the constants of the Python modules
written in (each named once, there): C99, no heap, no globals but the ``const`` table, every
state in one `gd_controller` struct the caller owns. ``float`` by default, ``double`` with
``-DGD_DOUBLE``.

Some choices are the C's own; none acts in the test histories, where Python and C agree tick by tick:

- the carrier's distance is kept as the tracker's and the legs' offsets from it (every step of
  the algorithm uses only their differences), so that a float32 build does not lose the
  millimetres of a tick's increment after a long run; the distances since the reset are
  reported separately;
- the phase fraction is a compensated (Kahan) sum, so that a float32 build keeps it to an ulp;
- a motor limit so small that ``A dt^2`` underflows leaves no braking room (instead of a NaN).

Like the Python controller (`gaitdata.controller.emergency.keep_in_range`), every setpoint is kept
inside `JOINT_RANGE_DEG` (a hold braking at a low emergency acceleration from a fast swing would
otherwise leave it).

`c_files` gives both texts for a `CompactTable`; `write_table(..., "c")` writes them together.
"""

from __future__ import annotations

import math

from ..controller import band as band_module
from ..controller import emergency as emergency_module
from ..controller import limits as limits_module
from ..controller import loop
from ..controller.compact import CompactTable
from ..controller.standstill import StandstillThresholds
from ..errors import InputValueError
from ..trajectory import stop as stop_module
from ..trajectory.control_points import JOINT_RANGE_DEG
from ..trajectory.output import JOINTS
from ..trajectory.profiles import MAX_ACCEL_MPS2
from .c_blocks import C_BAND, C_BLOCKS, C_EMERGENCY, C_READINGS, HEADER_CONTROLLER
from .c_joint_map import joint_map_header, joint_map_source
from .c_source import comment_block, fill, float_literal, guard_name
from .c_table import REAL_MACROS_C, REAL_TYPES_H, describe, table_header, table_source

__all__ = ["c_files", "CONTROLLER_FUNCTIONS", "real_literal"]

#: The controller's entry points the ``.h`` declares (every one takes any input).
CONTROLLER_FUNCTIONS = ("gd_default_config", "gd_gnss_10hz_config", "gd_init", "gd_reset", "gd_update_speed",
                        "gd_update_distance", "gd_update", "gd_stop", "gd_stop_shaped", "gd_stop_held", "gd_resume",
                        "gd_emergency_stop", "gd_setpoints_now")


_SOURCE_CONTROLLER = r"""
/* ---- the controller (gaitdata.controller.loop.GaitController, step by step) --------------- */
#define GD_MAX_DT_S @MAX_DT_S@
#define GD_MIN_DT_S @MIN_DT_S@
#define GD_SPEED_JUMP_MPS @SPEED_JUMP_MPS@
#define GD_DISTANCE_JUMP_M @DISTANCE_JUMP_M@
#define GD_START_BLEND_S @START_BLEND_S@
#define GD_RESUME_ACCEL_MPS2 @RESUME_ACCEL_MPS2@
#define GD_SLOPE_FADE_S @SLOPE_FADE_S@
#define GD_SETTLE_S @SETTLE_S@
#define GD_STAND_TIME_S @STAND_TIME_S@
#define GD_MAX_PHASE_CYCLES @MAX_PHASE_CYCLES@
#define GD_STAND_MARGIN @STAND_MARGIN@
#define GD_STAND_ITERATIONS @STAND_ITERATIONS@
#define GD_MAX_ACCEL_MPS2 @MAX_ACCEL_MPS2@
#define GD_MIN_STOP_S @MIN_STOP_S@
#define GD_STAND_AFTER_S @STAND_AFTER_S@
#define GD_EASING_JERK_MPS3 @EASING_JERK_MPS3@
#define GD_EASING_S @EASING_S@
#define GD_BAND @BAND@                            /* the table has a walk -> run band (BandSlew) */
#define GD_BAND_LOW_MPS @BAND_LOW_MPS@
#define GD_BAND_HIGH_MPS @BAND_HIGH_MPS@
#define GD_BAND_STRIDE_S @BAND_STRIDE_S@         /* one stride at the band's top */
#define GD_BAND_STOP_SHARE @BAND_STOP_SHARE@
#define GD_BAND_PROFILE_STOP_SHARE @BAND_PROFILE_STOP_SHARE@
#define GD_BAND_EASE_SHARE @BAND_EASE_SHARE@
#define GD_BAND_RATE_CHANGE_MPS3 @BAND_RATE_CHANGE_MPS3@
#define GD_BAND_APPROACH_MPS @BAND_APPROACH_MPS@
#define GD_BAND_CATCH_UP_PER_S @BAND_CATCH_UP_PER_S@
#define GD_BAND_SNAP_MPS @BAND_SNAP_MPS@
#define GD_BAND_EDGE_SLOPE @BAND_EDGE_SLOPE@
#define GD_INF ((gd_real)INFINITY)
#ifdef GD_DOUBLE
#define GD_ASIN asin
#else
#define GD_ASIN asinf
#endif
static const float gd_joint_low_deg[GD_JOINTS] = {@JOINT_LOW@};     /* JOINT_RANGE_DEG */
static const float gd_joint_high_deg[GD_JOINTS] = {@JOINT_HIGH@};

static gd_real gd_min(gd_real a, gd_real b) { return a < b ? a : b; }
static gd_real gd_max(gd_real a, gd_real b) { return a > b ? a : b; }
static gd_real gd_smoothstep(gd_real x) {
    if (x >= GD_R(1.0)) return GD_R(1.0);
    return x > GD_R(0.0) ? x * x * (GD_R(3.0) - GD_R(2.0) * x) : GD_R(0.0);
}
static gd_real gd_copysign(gd_real magnitude, gd_real sign) { return sign < GD_R(0.0) ? -magnitude : magnitude; }

void gd_default_config(gd_config *config) {
    int k;
    config->speed_filter_hz = @SPEED_FILTER_HZ@;
    for (k = 0; k < GD_JOINTS; ++k) {
        config->max_velocity_dps[k] = GD_INF;
        config->max_accel_dps2[k] = GD_INF;
        config->emergency_velocity_dps[k] = GD_R(0.0);
        config->emergency_accel_dps2[k] = GD_R(0.0);
    }
    config->start_drift_mps = @START_DRIFT_MPS@;
    config->start_distance_m = @START_DISTANCE_M@;
    config->clean_start_distance_m = @CLEAN_START_DISTANCE_M@;
    config->quiet_s = @QUIET_S@;
    config->stop_drift_mps = @STOP_DRIFT_MPS@;
    config->stop_distance_m = @STOP_DISTANCE_M@;
    config->zero_dwell_s = @ZERO_DWELL_S@;
    config->band_slew = 1;
}

void gd_gnss_10hz_config(gd_config *config) {      /* StandstillThresholds.gnss_10hz() */
    gd_default_config(config);
    config->start_drift_mps = @GNSS_START_DRIFT_MPS@;
    config->start_distance_m = @GNSS_START_DISTANCE_M@;
}

static int gd_positive(gd_real x) { return x > GD_R(0.0) && x <= GD_INF; }          /* inf allowed */
static int gd_finite_positive(gd_real x) { return x > GD_R(0.0) && x < GD_INF; }

@BLOCKS@/* ---- state ---------------------------------------------------------------------------------- */
static void gd_split_phase(gd_real phase, long long *whole, gd_real *fraction) {
    gd_real floor_value = GD_FLOOR(phase);
    *whole = (long long)floor_value;
    *fraction = phase - floor_value;
    if (*fraction >= GD_R(1.0)) {
        *whole += 1;
        *fraction = GD_R(0.0);
    }
}

static void gd_fill(const gd_controller *c, gd_real measured, int limited, int clipped, gd_setpoints *out) {
    int k;
    if (out == 0) return;
    out->time_s = c->time;
    out->phase_cycles = c->whole;
    out->phase_fraction = c->fraction;
    out->speed_mps = c->shape;
    for (k = 0; k < GD_JOINTS; ++k) {
        out->angles_deg[k] = c->output[k];
        out->velocity_dps[k] = c->velocity[k];
        out->accel_dps2[k] = c->accel[k];
    }
    out->measured_speed_mps = measured;
    out->limited = limited;
    out->clipped = clipped;
    out->stopping = c->stopping;
    out->standing = c->standing;
    out->emergency = c->emergency != 0;
    out->fault = c->fault;
}

static void gd_remember(gd_controller *c, gd_real measured, int limited, int clipped, gd_setpoints *out) {
    c->last_measured = measured;
    c->last_limited = limited;
    c->last_clipped = clipped;
    gd_fill(c, measured, limited, clipped, out);
}

void gd_setpoints_now(const gd_controller *c, gd_setpoints *out) {
    gd_fill(c, c->last_measured, c->last_limited, c->last_clipped, out);
}

/* The C's safety net: every setpoint inside its joint's range (JOINT_RANGE_DEG); a joint held there stops. */
static void gd_keep_in_range(gd_controller *c) {
    int k;
    for (k = 0; k < GD_JOINTS; ++k) {
        gd_real low = (gd_real)gd_joint_low_deg[k], high = (gd_real)gd_joint_high_deg[k];
        if (c->output[k] < low || c->output[k] > high) {
            c->output[k] = c->output[k] < low ? low : high;
            c->velocity[k] = c->limiter_velocity[k] = c->accel[k] = GD_R(0.0);
        }
    }
}

/* Step 8: the targets' velocity and acceleration by the chain rule from the table's partials and the rates of the
   phase (cycles/s, cycles/s^2) and of the shape speed (m/s^2, m/s^3). */
static void gd_target_motion(gd_controller *c, gd_real motion[GD_MOTION_TERMS][GD_JOINTS], gd_real phase_rate,
                             gd_real shape_rate, gd_real phase_accel, gd_real shape_accel) {
    gd_real p2 = phase_rate * phase_rate, pv = GD_R(2.0) * phase_rate * shape_rate, v2 = shape_rate * shape_rate;
    int k;
    for (k = 0; k < GD_JOINTS; ++k) {
        c->velocity[k] = motion[GD_D_PHASE][k] * phase_rate + motion[GD_D_SPEED][k] * shape_rate;
        c->accel[k] = motion[GD_D_PHASE2][k] * p2 + motion[GD_D_PHASE_SPEED][k] * pv + motion[GD_D_SPEED2][k] * v2
                    + motion[GD_D_PHASE][k] * phase_accel + motion[GD_D_SPEED][k] * shape_accel;
    }
}

/* The standing pose (the table at speed 0: its amplitude is 0 there), deg. */
static gd_real gd_standing(int k) { return (gd_real)gd_stand_deg[k / 2]; }

static int gd_at_standing_pose(const gd_controller *c) {
    int k;
    for (k = 0; k < GD_JOINTS; ++k) if (c->output[k] != gd_standing(k)) return 0;
    return 1;
}

int gd_init(gd_controller *c, const gd_config *config, gd_real start_phase) {
    gd_config k = *config;
    int j;
    if (!(k.speed_filter_hz == GD_R(0.0) || gd_finite_positive(k.speed_filter_hz))) return GD_E_CONFIG;
    for (j = 0; j < GD_JOINTS; ++j) {
        if (!gd_positive(k.max_velocity_dps[j]) || !gd_positive(k.max_accel_dps2[j])) return GD_E_CONFIG;
        if (k.emergency_velocity_dps[j] == GD_R(0.0)) k.emergency_velocity_dps[j] = k.max_velocity_dps[j];
        if (k.emergency_accel_dps2[j] == GD_R(0.0)) k.emergency_accel_dps2[j] = k.max_accel_dps2[j];
        if (!gd_positive(k.emergency_velocity_dps[j]) || !gd_positive(k.emergency_accel_dps2[j])) return GD_E_CONFIG;
    }
    if (!gd_finite_positive(k.start_drift_mps) || !gd_finite_positive(k.start_distance_m)
        || !gd_finite_positive(k.clean_start_distance_m) || !gd_finite_positive(k.quiet_s)
        || !gd_finite_positive(k.stop_drift_mps) || !gd_finite_positive(k.stop_distance_m)
        || !gd_finite_positive(k.zero_dwell_s) || (k.band_slew != 0 && k.band_slew != 1)) return GD_E_CONFIG;
    if (!(GD_FABS(start_phase) <= GD_MAX_PHASE_CYCLES)) return GD_E_CONFIG;
    c->config = k;
    c->limiter = 0;
    for (j = 0; j < GD_JOINTS; ++j) {
        if (k.max_velocity_dps[j] < GD_INF || k.max_accel_dps2[j] < GD_INF) c->limiter = 1;
    }
    gd_split_phase(start_phase, &c->whole, &c->fraction);
    c->fraction_error = GD_R(0.0);
    c->trk_dt = GD_R(-1.0);
    return gd_reset(c, GD_R(0.0), (gd_real)NAN);
}

int gd_reset(gd_controller *c, gd_real speed_mps, gd_real phase) {
    gd_real speed = speed_mps > GD_R(0.0) ? gd_min(speed_mps, gd_table_top_speed_mps()) : GD_R(0.0);   /* NaN: 0 */
    int k;
    if (GD_FABS(phase) <= GD_MAX_PHASE_CYCLES) {
        gd_split_phase(phase, &c->whole, &c->fraction);
        c->fraction_error = GD_R(0.0);
    }
    c->time = c->carrier = c->legs_walked = c->tracked_offset = c->legs_offset = GD_R(0.0);
    c->previous_speed = speed;
    c->has_distance = 0;
    c->previous_distance = GD_R(0.0);
    c->previous_increment = GD_R(0.0);
    c->mode = 0;
    c->shape = speed;
    gd_band_reset(c, speed);
    c->inverse_length = GD_R(1.0) / gd_table_stride_length_m(speed);
    c->since_start = GD_START_BLEND_S;
    c->settle_from = GD_R(0.0);
    c->since_stop = GD_SETTLE_S;
    c->stopping = 0;
    c->stop_nodes = 0;
    c->stop_elapsed = GD_R(0.0);
    gd_resume_end(c);
    c->emergency = 0;
    c->fault = 0;
    c->emergency_time = GD_R(0.0);
    c->limit_delay = GD_R(0.0);
    c->has_stood_at = 0;
    c->stood_at = GD_R(0.0);
    c->trk_v = speed;
    c->trk_a = c->trk_j = GD_R(0.0);
    c->moving = speed > GD_R(0.0);
    c->rise = c->fall = c->covered = c->quiet = c->zero = GD_R(0.0);
    c->clean = 0;
    c->waiting = 0;
    c->previous_dt = GD_R(0.0);
    gd_table_angles(speed, c->fraction, c->output);
    for (k = 0; k < GD_JOINTS; ++k) {
        c->velocity[k] = c->accel[k] = c->limiter_velocity[k] = c->stand_accel[k] = GD_R(0.0);
        c->previous_target[k] = c->output[k];
    }
    /* the feed-forward of a carrier moving steadily at the speed (the limiter starts at rest) */
    c->phase_rate = speed > GD_R(0.0) ? gd_table_stride_frequency_hz(speed) : GD_R(0.0);
    c->shape_rate = GD_R(0.0);
    if (!c->limiter && speed > GD_R(0.0)) {
        gd_real motion[GD_MOTION_TERMS][GD_JOINTS];
        gd_table_motion(speed, c->fraction, motion);
        gd_target_motion(c, motion, c->phase_rate, GD_R(0.0), GD_R(0.0), GD_R(0.0));
    }
    c->standing = speed == GD_R(0.0) && gd_at_standing_pose(c);
    gd_remember(c, speed, 0, 0, 0);
    return GD_OK;
}

gd_real gd_stop(gd_controller *c, gd_real stop_time_s) { return gd_stop_shaped(c, stop_time_s, -1); }
gd_real gd_stop_shaped(gd_controller *c, gd_real stop_s, int eased) { return gd_stop_held(c, stop_s, eased, 0); }

gd_real gd_stop_held(gd_controller *c, gd_real stop_time_s, int eased, gd_real hold_s) {
    gd_real v0 = c->shape, frequency, shortest, length;
    int ease = 0, held = 0;
    gd_real a0 = c->config.speed_filter_hz > GD_R(0.0) ? c->trk_a : GD_R(0.0);
    a0 = v0 > GD_R(0.0) ? gd_min(gd_max(a0, -GD_MAX_ACCEL_MPS2), GD_MAX_ACCEL_MPS2) : GD_R(0.0);
    frequency = gd_table_stride_frequency_hz(v0);
    shortest = gd_shortest_stop_s(v0, a0);
    if (gd_finite_positive(stop_time_s)) length = stop_time_s;
    else length = frequency > GD_R(0.0) ? GD_R(1.0) / frequency : shortest;
    length = gd_max(length, shortest);
    held = a0 < GD_R(0.0) && gd_held_stop_fits(v0, a0, length, hold_s);     /* hold_s <= 0 or NaN: no hold */
    if (a0 < GD_R(0.0) && !held) {  /* slowing: the cubic where it lasts, else eased where it fits (the Python stop) */
        int lasts = -a0 * length <= GD_R(3.0) * v0 * (GD_R(1.0) + GD_R(1e-9));
        int fits = gd_falling_easing_fits(v0, a0, length);
        ease = fits && (eased < 0 ? !lasts : eased > 0);
        if (!ease && !lasts) a0 = GD_R(-3.0) * v0 / length;   /* a longer cubic would dip below 0 */
    }
    c->stop_nodes = 0;
    if (v0 > GD_R(0.0)) {
        int n = 0;
        c->stop_a0 = a0;
        c->stop_t[n] = GD_R(0.0); c->stop_v[n] = v0; ++n;
        if (held) {     /* the held stop: eased off with a falling jerk to v0 + a0 tau / 3, held hold_s */
            gd_real tau = gd_easing_s(-a0), level = v0 + a0 * tau / GD_R(3.0);
            c->stop_t[n] = tau; c->stop_v[n] = level; ++n;
            c->stop_t[n] = tau + hold_s; c->stop_v[n] = level; ++n;
        } else if (a0 > GD_R(0.0) || ease) {  /* still speeding up, or an eased slowing: level off first */
            gd_real tau = gd_easing_s(GD_FABS(a0));
            c->stop_t[n] = tau; c->stop_v[n] = v0 + GD_R(0.5) * a0 * tau; ++n;
        }
        c->stop_t[n] = length; c->stop_v[n] = GD_R(0.0); ++n;
        c->stop_t[n] = length + GD_STAND_AFTER_S; c->stop_v[n] = GD_R(0.0); ++n;
        c->stop_nodes = (signed char)n;
    }
    c->stop_elapsed = GD_R(0.0);
    c->stopping = 1;
    gd_resume_end(c);
    gd_band_reset(c, v0);     /* the stop profile starts at the read speed: no lag behind it */
    return length;
}

@EMERGENCY@@READINGS@/* Step 6 standing: the shape speed from its value at the stop to 0 over GD_SETTLE_S, then 0. */
static gd_real gd_settle(gd_controller *c, gd_real dt) {
    if (c->since_stop >= GD_SETTLE_S) return GD_R(0.0);
    c->since_stop += dt;
    if (c->since_stop >= GD_SETTLE_S) return GD_R(0.0);
    return c->settle_from * (GD_R(1.0) - gd_smoothstep(c->since_stop / GD_SETTLE_S));
}

/* Steps 5 and 6: the shape speed (the read speed through the walk -> run band), the legs' gain (*gained, m). */
static gd_real gd_advance(gd_controller *c, gd_real dt, gd_real estimate, gd_real tracked, gd_real *gained) {
    gd_real shape, fresh;
    int resuming;
    *gained = GD_R(0.0);
    if (c->waiting && tracked >= c->legs_offset) {
        c->waiting = 0;
        c->since_start = GD_R(0.0);
    }
    if (!c->moving || c->waiting) {      /* standing, or behind the furthest distance reached */
        shape = gd_settle(c, dt);
        gd_band_reset(c, shape);
        return shape;
    }
    shape = estimate < GD_R(0.0) ? GD_R(0.0) : gd_min(estimate, gd_table_top_speed_mps());
    if (c->since_start < GD_START_BLEND_S) {
        c->since_start += dt;
        shape *= gd_smoothstep(c->since_start / GD_START_BLEND_S);
    }
    resuming = gd_resuming(c);
    if (resuming) shape = gd_resume_shape(c, shape, dt);
    if (c->config.speed_filter_hz > GD_R(0.0)) {
        fresh = tracked + (c->legs_offset + estimate * dt - tracked) * c->trk_rho;   /* rho = exp(-omega dt) */
    } else {
        fresh = tracked;
    }
    *gained = fresh > c->legs_offset ? fresh - c->legs_offset : GD_R(0.0);
    c->legs_offset += *gained;
    if (c->stopping) {
        gd_real before = gd_stop_speed(c), after;
        c->stop_elapsed += dt;
        after = gd_stop_speed(c);
        shape = gd_min(shape, after);
        *gained = gd_min(*gained, GD_R(0.5) * (before + after) * dt);
    }
    if (GD_BAND && c->config.band_slew) {     /* what the table is read at: through the band, the read speed */
        gd_real left = c->stopping && c->stop_nodes > 0 ? c->stop_t[c->stop_nodes - 2] - c->stop_elapsed : GD_INF;
        shape = gd_band_read(c, shape, dt, left);
    }
    if (resuming) *gained = gd_min(*gained, GD_R(0.5) * (c->shape + shape) * dt);   /* the legs at the (read) speed */
    return shape;
}

/* Keep the setpoints and their velocities; whether the legs stand (and how late the limits made it). */
static void gd_finish(gd_controller *c, const gd_real *targets, gd_real dt, gd_real shape) {
    int k, was = c->standing, targets_stand;
    for (k = 0; k < GD_JOINTS; ++k) c->output[k] = targets[k];
    c->previous_dt = dt;
    gd_keep_in_range(c);
    if (shape == GD_R(0.0) && gd_at_standing_pose(c)) {     /* standing: no motion */
        for (k = 0; k < GD_JOINTS; ++k) c->velocity[k] = c->accel[k] = GD_R(0.0);
    }
    targets_stand = shape == GD_R(0.0) && (c->stopping || c->waiting || !c->moving);
    if (targets_stand && !c->has_stood_at) {
        c->has_stood_at = 1;
        c->stood_at = c->time;
    } else if (!targets_stand) {
        c->has_stood_at = 0;
    }
    c->standing = targets_stand && gd_at_standing_pose(c);
    if (c->standing && !was && c->has_stood_at) c->limit_delay = c->time - c->stood_at;
}

static int gd_tick(gd_controller *c, gd_real dt, int kind, gd_real value, gd_setpoints *out) {
    gd_reading r;
    gd_real tracked, estimate, shape, gained, inverse, advance, phase_rate, shape_rate, targets[GD_JOINTS];
    gd_real motion[GD_MOTION_TERMS][GD_JOINTS];
    int limited = 0, k;
    if (dt >= GD_R(0.0) && dt < GD_MIN_DT_S) {      /* a zero (or sub-microsecond) tick reads them again */
        gd_setpoints_now(c, out);
        return GD_OK;
    }
    if (kind != 0) {                      /* keep to one kind of input until the reset */
        if (c->mode == 0) c->mode = (signed char)kind;
        else if (c->mode != kind) return GD_E_INPUT;
    } else if (!c->stopping && c->emergency == 0) {
        return GD_E_INPUT;
    }
    if (!(dt >= GD_MIN_DT_S && dt <= GD_MAX_DT_S)) {    /* NaN, infinite, negative or too long: a fault, no time */
        gd_raise_fault(c, GD_R(0.0), out);
        return GD_OK;
    }
    if (c->emergency != 0) {
        gd_emergency_tick(c, dt, out);
        return GD_OK;
    }
    if (kind == 1) {
        if (!gd_from_speed(c, dt, value, &r)) { gd_raise_fault(c, dt, out); return GD_OK; }
    } else if (kind == 2) {
        if (!gd_from_distance(c, dt, value, &r)) { gd_raise_fault(c, dt, out); return GD_OK; }
    } else {
        gd_from_stop(c, dt, &r);
    }
    /* step 2: the carrier's distance; the tracker's and the legs' are kept as offsets from it */
    c->carrier += r.increment;
    c->tracked_offset -= r.increment;
    c->legs_offset -= r.increment;
    if (c->config.speed_filter_hz > GD_R(0.0)) {           /* step 3 */
        gd_tracker_update(c, dt);
        estimate = c->trk_v;
        tracked = c->tracked_offset;
    } else {
        estimate = r.measured;
        tracked = GD_R(0.0);
    }
    if (gd_detector_update(c, r.increment, r.exact_zero, dt)) {      /* step 4 */
        if (c->moving) {    /* a start: make up the distance the detector needed (never behind the furthest) */
            c->legs_offset = gd_max(c->legs_offset, tracked - c->covered);
            c->since_start = c->clean ? GD_START_BLEND_S : GD_R(0.0);    /* a clean start needs no easing */
            c->waiting = tracked < c->legs_offset;
        } else {
            c->settle_from = c->shape;
            c->since_stop = GD_R(0.0);
            gd_resume_end(c);
            if (c->config.speed_filter_hz > GD_R(0.0)) {
                c->tracked_offset = GD_R(0.0);
                c->trk_v = c->trk_a = c->trk_j = GD_R(0.0);
            }
        }
    }
    shape = gd_advance(c, dt, estimate, tracked, &gained);     /* steps 5 and 6 */
    inverse = GD_R(1.0) / gd_table_stride_length_m(shape);
    advance = gained * GD_R(0.5) * (inverse + c->inverse_length);
    {   /* compensated (Kahan) sum: a float build keeps the fraction to an ulp over any run */
        gd_real step = advance - c->fraction_error;
        gd_real sum = c->fraction + step;
        c->fraction_error = (sum - c->fraction) - step;
        c->fraction = sum;
    }
    c->legs_walked += gained;
    c->inverse_length = inverse;
    if (c->fraction >= GD_R(1.0)) {
        gd_real whole = GD_FLOOR(c->fraction);
        c->whole += (long long)whole;
        c->fraction -= whole;
    }
    phase_rate = advance / dt;                          /* step 8's rates */
    shape_rate = (shape - c->shape) / dt;
    c->shape = shape;
    c->time += dt;
    gd_table_motion(shape, c->fraction, motion);        /* step 7 */
    gd_target_motion(c, motion, phase_rate, shape_rate, (phase_rate - c->phase_rate) / dt,
                     (shape_rate - c->shape_rate) / dt);
    c->phase_rate = phase_rate;
    c->shape_rate = shape_rate;
    for (k = 0; k < GD_JOINTS; ++k) targets[k] = motion[GD_ANGLE][k];
    if (c->limiter) {
        gd_real lows[GD_JOINTS], highs[GD_JOINTS];
        gd_table_envelope(shape, lows, highs);
        for (k = 0; k < GD_JOINTS; ++k) {
            gd_real y = c->output[k], u = c->limiter_velocity[k], target = targets[k];
            if (gd_follow(&y, &u, target, (target - c->previous_target[k]) / dt, c->config.max_velocity_dps[k],
                          c->config.max_accel_dps2[k], dt, lows[k], highs[k])) {
                limited = 1;      /* a limited joint's feed-forward: the follower's motion */
                c->accel[k] = (u - c->limiter_velocity[k]) / dt;
                c->velocity[k] = u;
            }
            c->limiter_velocity[k] = u;
            c->previous_target[k] = target;
            targets[k] = y;
        }
    }
    gd_finish(c, targets, dt, shape);
    gd_remember(c, r.measured, limited, r.clipped, out);
    return GD_OK;
}

int gd_update_speed(gd_controller *c, gd_real dt_s, gd_real speed_mps, gd_setpoints *out) {
    return gd_tick(c, dt_s, 1, speed_mps, out);
}

int gd_update_distance(gd_controller *c, gd_real dt_s, gd_real distance_m, gd_setpoints *out) {
    return gd_tick(c, dt_s, 2, distance_m, out);
}

int gd_update(gd_controller *c, gd_real dt_s, gd_setpoints *out) { return gd_tick(c, dt_s, 0, GD_R(0.0), out); }
"""

#: The whole source part: the band's read speed (`C_BAND`), the tracker, detector, follower and stop profile
#: (`C_BLOCKS`), the emergency stop (`C_EMERGENCY`) and the input's readings (`C_READINGS`, all
#: `gaitdata.exports.c_blocks`) in their places.
_SOURCE_CONTROLLER = (_SOURCE_CONTROLLER.replace("@BLOCKS@", C_BAND + C_BLOCKS, 1)
                      .replace("@EMERGENCY@", C_EMERGENCY, 1).replace("@READINGS@", C_READINGS, 1))


def real_literal(value: float) -> str:
    """A Python float as a ``gd_real`` constant: ``GD_R(0.1)`` (``0.1f`` in a float build, ``0.1`` in a double one)."""
    number = float(value)
    if not math.isfinite(number):
        raise InputValueError(f"cannot write {value!r} as a C constant: not a finite number")
    return f"GD_R({number!r})"


def _constants() -> dict:
    """The Python controller's constants, each written into the C once (from where it is defined)."""
    thresholds = StandstillThresholds()
    stand_margin = emergency_module._STAND_MARGIN
    ranges = [JOINT_RANGE_DEG[joint.split("_")[0]] for joint in JOINTS]
    return {
        "JOINT_LOW": ", ".join(float_literal(lo) for lo, _ in ranges),
        "JOINT_HIGH": ", ".join(float_literal(hi) for _, hi in ranges),
        "MAX_DT_S": real_literal(loop.MAX_DT_S), "MIN_DT_S": real_literal(loop.MIN_DT_S),
        "SPEED_JUMP_MPS": real_literal(loop.SPEED_JUMP_MPS),
        "DISTANCE_JUMP_M": real_literal(loop.DISTANCE_JUMP_M), "START_BLEND_S": real_literal(loop.START_BLEND_S),
        "RESUME_ACCEL_MPS2": real_literal(loop.RESUME_ACCEL_MPS2), "SLOPE_FADE_S": real_literal(loop.SLOPE_FADE_S),
        "SETTLE_S": real_literal(loop.SETTLE_S), "STAND_TIME_S": real_literal(loop.STAND_TIME_S),
        "MAX_PHASE_CYCLES": real_literal(loop.MAX_PHASE_CYCLES), "STAND_MARGIN": real_literal(stand_margin),
        "STAND_ITERATIONS": int(emergency_module._STAND_ITERATIONS), "MAX_ACCEL_MPS2": real_literal(MAX_ACCEL_MPS2),
        "MIN_STOP_S": real_literal(stop_module._MIN_STOP_S), "STAND_AFTER_S": real_literal(stop_module.STAND_AFTER_S),
        "EASING_JERK_MPS3": real_literal(stop_module.EASING_JERK_MPS3), "EASING_S": real_literal(stop_module.EASING_S),
        "SPEED_FILTER_HZ": real_literal(loop.SPEED_FILTER_HZ),
        "GNSS_START_DRIFT_MPS": real_literal(StandstillThresholds.gnss_10hz().start_drift_mps),
        "GNSS_START_DISTANCE_M": real_literal(StandstillThresholds.gnss_10hz().start_distance_m),
        "START_DRIFT_MPS": real_literal(thresholds.start_drift_mps),
        "START_DISTANCE_M": real_literal(thresholds.start_distance_m),
        "CLEAN_START_DISTANCE_M": real_literal(thresholds.clean_start_distance_m),
        "QUIET_S": real_literal(thresholds.quiet_s), "STOP_DRIFT_MPS": real_literal(thresholds.stop_drift_mps),
        "STOP_DISTANCE_M": real_literal(thresholds.stop_distance_m),
        "ZERO_DWELL_S": real_literal(thresholds.zero_dwell_s),
        "BAND_STOP_SHARE": real_literal(band_module.BAND_STOP_SHARE),
        "BAND_PROFILE_STOP_SHARE": real_literal(band_module.PROFILE_STOP_SHARE),
        "BAND_EASE_SHARE": real_literal(band_module.BAND_EASE_SHARE),
        "BAND_RATE_CHANGE_MPS3": real_literal(band_module.BAND_RATE_CHANGE_MPS3),
        "BAND_APPROACH_MPS": real_literal(band_module.BAND_APPROACH_MPS),
        "BAND_CATCH_UP_PER_S": real_literal(band_module.BAND_CATCH_UP_PER_S),
        "BAND_SNAP_MPS": real_literal(band_module.SNAP_MPS),
        "BAND_EDGE_SLOPE": real_literal(band_module.BAND_EDGE_SLOPE),
    }


def _band_constants(table: CompactTable) -> dict:
    """The table's walk -> run band and one stride at its top, as `GaitController` takes them (`loop._band_slew`)."""
    slew = loop._band_slew(table, table.reader(), True)
    if slew is None:
        return {"BAND": 0, "BAND_LOW_MPS": real_literal(0.0), "BAND_HIGH_MPS": real_literal(0.0),
                "BAND_STRIDE_S": real_literal(1.0)}
    return {"BAND": 1, "BAND_LOW_MPS": real_literal(slew.low_mps), "BAND_HIGH_MPS": real_literal(slew.high_mps),
            "BAND_STRIDE_S": real_literal(slew.stride_s)}


def c_files(table: CompactTable, metadata: dict, header_name: str, stem: str, *,
            joint_map=None) -> tuple[str, str]:
    """The ``.c`` and ``.h`` texts: the compact table's data and reads, then the controller.

    ``joint_map`` (a `JointMap`, optional) adds the drives' map after the controller: its constants
    and ``gd_motor`` (`gaitdata.exports.c_joint_map`); without it the texts are those of before.
    """
    assert limits_module.follow is not None     # the follower the C ports (gaitdata.controller.limits.follow)
    lines = ["gaitdata C controller for a mannequin (GaitController's algorithm and its compact table).",
             "Generated; do not edit. C99, no heap; float (default) or double (-DGD_DOUBLE) arithmetic.",
             *describe(table)]
    head = comment_block(lines, metadata)
    guard = guard_name(stem)
    mapped = joint_map is not None
    header = "".join([head, f"#ifndef {guard}\n#define {guard}\n\n", REAL_TYPES_H, table_header(table),
                      HEADER_CONTROLLER, joint_map_header() if mapped else "", f"\n#endif /* {guard} */\n"])
    source = "".join([head, "#include <math.h>\n", f'#include "{header_name}"\n\n', REAL_MACROS_C,
                      table_source(table), fill(_SOURCE_CONTROLLER, **_constants(), **_band_constants(table)),
                      joint_map_source(joint_map) if mapped else ""])
    return source, header
