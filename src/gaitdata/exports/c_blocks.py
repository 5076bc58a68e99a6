"""Parts of the C controller's text (`gaitdata.exports.c_controller` puts them together, in this order).

- `HEADER_CONTROLLER`: the ``.h`` part: return codes, `gd_config`, `gd_setpoints`, `gd_controller`, the entry points;
- `C_BLOCKS`: the carrier tracker (`gaitdata.controller.tracker`), the standstill detector
  (`gaitdata.controller.standstill`), the motor limits' follower (`gaitdata.controller.limits.follow`) and
  the stop profile (`gaitdata.trajectory.stop`) and the resume's easing (`gaitdata.controller.resume`), each a
  port of the Python, step by step;
- `C_EMERGENCY`: the emergency stop (`GaitController.emergency_stop`: hold, stand and a fault's hold).

The ``@NAME@`` marks are the constants `c_controller` fills in (each named once, in the Python).
"""

from __future__ import annotations

__all__ = ["HEADER_CONTROLLER", "C_BLOCKS", "C_EMERGENCY", "C_READINGS", "C_BAND"]

HEADER_CONTROLLER = r"""
/* ---- the controller (gaitdata.controller.GaitController, step by step) ------------------- */
#define GD_OK 0
#define GD_E_CONFIG 1   /* a configuration value out of range: nothing was set */
#define GD_E_INPUT 2    /* speed after distance input (or back) without gd_reset, or no input while
                           neither stopping nor in an emergency stop: nothing changed */
#define GD_HOLD 1       /* gd_emergency_stop: every joint's velocity to 0, no overshoot */
#define GD_STAND 2      /* gd_emergency_stop: every joint to standing within the stand time */

typedef struct {
    gd_real speed_filter_hz;                       /* tracker poles, Hz (> 0); 0: unfiltered */
    gd_real max_velocity_dps[GD_JOINTS];           /* motor limits (> 0; INFINITY: none) */
    gd_real max_accel_dps2[GD_JOINTS];
    gd_real emergency_velocity_dps[GD_JOINTS];     /* emergency stop's limits; 0: the motor limits */
    gd_real emergency_accel_dps2[GD_JOINTS];
    gd_real start_drift_mps;                       /* standstill detector (all > 0) */
    gd_real start_distance_m;
    gd_real clean_start_distance_m;
    gd_real quiet_s;
    gd_real stop_drift_mps;
    gd_real stop_distance_m;
    gd_real zero_dwell_s;
    int band_slew;                                 /* 1 (default): the read speed slews through the walk -> run band */
} gd_config;

typedef struct {
    gd_real time_s;                 /* since the reset */
    long long phase_cycles;         /* right-leg phase: whole cycles ... */
    gd_real phase_fraction;         /* ... and the fraction, [0, 1) */
    gd_real speed_mps;              /* the shape speed: the speed whose gait the legs show */
    gd_real angles_deg[GD_JOINTS];  /* setpoints, deg, GD_HIP_LEFT .. GD_SHOULDER_RIGHT */
    gd_real measured_speed_mps;     /* the measured speed clipped to [0, top] */
    int limited, clipped, stopping, standing, emergency, fault;
    gd_real velocity_dps[GD_JOINTS];  /* feed-forward: each setpoint's velocity, deg/s (0 standing) ... */
    gd_real accel_dps2[GD_JOINTS];    /* ... and acceleration, deg/s^2 (the limited motion where a limit acted) */
} gd_setpoints;

typedef struct {                    /* the whole state; the caller owns it (no heap) */
    gd_config config;
    gd_real time, carrier, legs_walked, tracked_offset, legs_offset, band_previous, band_lag, band_rate;
    gd_real trk_v, trk_a, trk_j, trk_dt, trk_rho, trk_g[4];
    gd_real rise, fall, covered, quiet, zero, previous_dt;
    gd_real previous_speed, previous_distance, previous_increment;
    gd_real shape, inverse_length, since_start, settle_from, since_stop;
    gd_real resume_from, resume_slope, resume_x, resume_rate;    /* resume_from: from its first tick, the time since */
    gd_real stop_t[5], stop_v[5], stop_a0, stop_elapsed, emergency_time, limit_delay, stood_at;
    gd_real fraction, fraction_error, last_measured, phase_rate, shape_rate;
    gd_real output[GD_JOINTS], velocity[GD_JOINTS], limiter_velocity[GD_JOINTS], previous_target[GD_JOINTS];
    gd_real stand_accel[GD_JOINTS], accel[GD_JOINTS];   /* velocity, accel: the feed-forward (and an emergency's) */
    long long whole;
    signed char mode, stop_nodes, emergency;      /* input kind 0-2, stop profile nodes 0-5, emergency mode 0-2 */
    _Bool moving, clean, has_distance, stopping, fault, standing, limiter, has_stood_at, last_limited, last_clipped;
    _Bool waiting;
} gd_controller;

void gd_default_config(gd_config *config);          /* the Python controller's defaults */
void gd_gnss_10hz_config(gd_config *config);        /* the defaults, standstill="gnss-10hz" (a speed held at 10 Hz) */
int gd_init(gd_controller *c, const gd_config *config, gd_real start_phase);
int gd_reset(gd_controller *c, gd_real speed_mps, gd_real phase);   /* phase NaN: keep the current one */
int gd_update_speed(gd_controller *c, gd_real dt_s, gd_real speed_mps, gd_setpoints *out);
int gd_update_distance(gd_controller *c, gd_real dt_s, gd_real distance_m, gd_setpoints *out);
int gd_update(gd_controller *c, gd_real dt_s, gd_setpoints *out);   /* no input: stopping or emergency */
gd_real gd_stop(gd_controller *c, gd_real stop_time_s);   /* s; <= 0 or NaN: one stride; returns the time used */
gd_real gd_stop_shaped(gd_controller *c, gd_real stop_time_s, int eased);   /* slowing: -1 gd_stop, 0 cubic, 1 eased */
gd_real gd_stop_held(gd_controller *c, gd_real stop_time_s, int eased, gd_real hold_s);   /* + SafeStop.hold_s, s */
void gd_resume(gd_controller *c);                          /* after gd_stop: the gait eased in as a start */
gd_real gd_emergency_stop(gd_controller *c, int mode, gd_real stand_time_s);   /* returns the time it takes, s */
void gd_setpoints_now(const gd_controller *c, gd_setpoints *out);
"""

C_BLOCKS = r"""/* ---- the carrier tracker (gaitdata.controller.tracker.CarrierTracker) -------------------- */
static void gd_tracker_update(gd_controller *c, gd_real dt) {
    gd_real v = c->trk_v, a = c->trk_a, j = c->trk_j, d, r;
    if (dt != c->trk_dt) {
        gd_real rho = GD_EXP(-GD_TWO_PI * c->config.speed_filter_hz * dt), q = GD_R(1.0) - rho, rho2 = rho * rho;
        c->trk_rho = rho;                    /* also the legs' decay toward the tracked distance (step 5) */
        c->trk_g[0] = GD_R(1.0) - rho2 * rho2;
        c->trk_g[1] = q * q * (GD_R(11.0) * rho2 + GD_R(14.0) * rho + GD_R(11.0)) / GD_R(6.0);
        c->trk_g[2] = GD_R(2.0) * q * q * q * (GD_R(1.0) + rho);
        c->trk_g[3] = q * q * q * q;
        c->trk_dt = dt;
    }
    d = c->tracked_offset + dt * (v + dt * (GD_R(0.5) * a + dt * j / GD_R(6.0)));
    v = v + dt * (a + GD_R(0.5) * dt * j);
    a = a + dt * j;
    r = -d;                                  /* the carrier's distance minus the prediction */
    c->tracked_offset = d + c->trk_g[0] * r;
    c->trk_v = v + c->trk_g[1] * r / dt;
    c->trk_a = a + c->trk_g[2] * r / (dt * dt);
    c->trk_j = j + c->trk_g[3] * r / (dt * dt * dt);
}

/* ---- the standstill detector (gaitdata.controller.standstill.StandstillDetector) --------- */
static int gd_detector_update(gd_controller *c, gd_real increment, int exact_zero, gd_real dt) {
    const gd_config *k = &c->config;
    gd_real drift, threshold;
    c->zero = exact_zero ? c->zero + dt : GD_R(0.0);
    if (!c->moving) {
        if (exact_zero) {
            c->quiet += dt;
        } else {
            if (c->rise == GD_R(0.0)) c->clean = c->quiet >= k->quiet_s;
            c->quiet = GD_R(0.0);
        }
        drift = c->clean ? GD_R(0.0) : k->start_drift_mps;
        c->rise = gd_max(GD_R(0.0), c->rise + increment - drift * dt);
        c->covered = c->rise > GD_R(0.0) ? c->covered + increment : GD_R(0.0);
        if (c->rise == GD_R(0.0)) c->clean = 0;
        threshold = c->clean ? k->clean_start_distance_m : k->start_distance_m;
        if (c->rise >= threshold) {
            c->moving = 1;
            c->fall = GD_R(0.0);
            return 1;
        }
        return 0;
    }
    c->fall = gd_max(GD_R(0.0), c->fall + k->stop_drift_mps * dt - increment);
    if (c->zero >= k->zero_dwell_s || c->fall >= k->stop_distance_m) {
        c->moving = 0;
        c->rise = c->covered = GD_R(0.0);
        c->clean = 0;
        c->quiet = c->zero;
        return 1;
    }
    return 0;
}

/* ---- the motor limits (gaitdata.controller.limits.follow) -------------------------------- */
static gd_real gd_braking_speed(gd_real distance, gd_real accel, gd_real dt) {
    gd_real step, usable;
    if (accel == GD_INF) return distance > GD_R(0.0) ? GD_INF : GD_R(0.0);
    step = accel * dt;
    if (!(step * dt > GD_R(0.0))) return GD_R(0.0);     /* a limit so small it underflows: no braking room */
    usable = distance - GD_R(0.125) * step * dt;       /* the discrete braking's rounding, A dt^2 / 8 */
    if (!(usable > GD_R(0.0))) return GD_R(0.0);
    return step * (GD_SQRT(GD_R(0.25) + GD_R(2.0) * usable / (step * dt)) - GD_R(0.5));
}

/* One tick of the follower: the new setpoint in *y, its velocity in *u; 1 if a limit acted. */
static int gd_follow(gd_real *y, gd_real *u, gd_real target, gd_real target_velocity, gd_real v_max,
                     gd_real a_max, gd_real dt, gd_real lo, gd_real hi) {
    gd_real wanted = (target - *y) / dt, step = a_max * dt, error, chosen, top, bottom, band_top, band_bottom;
    /* reachable exactly, arriving within a tick's acceleration of the target's own velocity, and braking from
       there can still stop inside the band (a tick's slack): the gait is followed unchanged */
    if (-v_max <= wanted && wanted <= v_max && -step <= wanted - *u && wanted - *u <= step
        && -step <= wanted - target_velocity && wanted - target_velocity <= step
        && -gd_braking_speed(target - lo, a_max, dt) - step <= wanted
        && wanted <= gd_braking_speed(hi - target, a_max, dt) + step) {
        *y = target;
        *u = wanted;
        return 0;
    }
    error = target - target_velocity * dt - *y;     /* the gap the relative motion closes */
    chosen = target_velocity + gd_copysign(gd_braking_speed(GD_FABS(error), a_max, dt), error);
    if (chosen != chosen) chosen = wanted;
    top = gd_min(v_max, *u + step);
    bottom = gd_max(-v_max, *u - step);
    band_top = gd_braking_speed(hi - *y, a_max, dt);
    band_bottom = -gd_braking_speed(*y - lo, a_max, dt);
    if (top < band_bottom) chosen = top;            /* the band moved away faster than the limits allow */
    else if (bottom > band_top) chosen = bottom;
    else chosen = gd_min(gd_min(gd_max(gd_max(chosen, bottom), band_bottom), top), band_top);
    *y = *y + chosen * dt;
    *u = chosen;
    return 1;
}

/* ---- the stop profile (gaitdata.trajectory.stop.stop_profile) ---------------------------- */
/* scurves.easing_s: jerk-limited, or the geometric mean of that and GD_EASING_S below; 0 as a0 goes to 0 */
static gd_real gd_easing_s(gd_real a0) {
    gd_real jerk_limited = a0 / GD_EASING_JERK_MPS3;
    return gd_max(jerk_limited, GD_SQRT(jerk_limited * GD_EASING_S));
}

/* scurves.falling_easing_fits: a slowing state's easing ends above standing and leaves the S-curve its time */
static int gd_falling_easing_fits(gd_real v0, gd_real a0, gd_real length) {
    gd_real tau, level;
    if (a0 >= GD_R(0.0)) return 0;
    tau = gd_easing_s(-a0);
    level = v0 + GD_R(0.5) * a0 * tau;
    return level > GD_R(0.0) && length - tau >= GD_R(1.5) * level / GD_MAX_ACCEL_MPS2;
}

static int gd_held_stop_fits(gd_real v0, gd_real a0, gd_real length, gd_real hold_s) {   /* scurves.held_stop_fits */
    gd_real tau, level;
    if (a0 >= GD_R(0.0) || !(hold_s > GD_R(0.0))) return 0;
    tau = gd_easing_s(-a0);
    level = v0 + a0 * tau / GD_R(3.0);
    return level > GD_R(0.0) && length - tau - hold_s >= GD_R(1.5) * level / GD_MAX_ACCEL_MPS2;
}

static gd_real gd_shortest_stop_s(gd_real v0, gd_real a0) {
    /* the cubic starts from the top of the easing when the speed still rises (shortest_stop_s) */
    gd_real easing = a0 > GD_R(0.0) ? gd_easing_s(a0) : GD_R(0.0);
    gd_real top = v0 + GD_R(0.5) * a0 * easing;
    return gd_max(GD_R(1.5) * top / GD_MAX_ACCEL_MPS2 * (GD_R(1.0) + GD_R(1e-9)), GD_MIN_STOP_S) + easing;
}

static gd_real gd_stop_speed(const gd_controller *c) {
    gd_real t = c->stop_elapsed, h, s, value;
    const gd_real *times = c->stop_t, *speeds = c->stop_v;
    int k = 0;
    gd_real slope0, slope1;
    if (c->stop_nodes == 0 || t >= times[c->stop_nodes - 1]) return GD_R(0.0);
    while (t >= times[k + 1]) ++k;
    h = times[k + 1] - times[k];
    s = (t - times[k]) / h;
    slope0 = k == 0 ? c->stop_a0 : GD_R(0.0);       /* the profile's slope is a0 at its start, 0 at every other node */
    slope1 = GD_R(0.0);
    value = ((GD_R(2.0) * s - GD_R(3.0)) * s * s + GD_R(1.0)) * speeds[k]
          + ((s - GD_R(2.0)) * s + GD_R(1.0)) * s * h * slope0
          + (GD_R(3.0) - GD_R(2.0) * s) * s * s * speeds[k + 1] + (s - GD_R(1.0)) * s * s * h * slope1;
    return value > GD_R(0.0) ? value : GD_R(0.0);
}

/* ---- the resume (gaitdata.controller.resume.ResumeEasing) -------------------------------------- */
static gd_real gd_inverse_smoothstep(gd_real y) {      /* the x in [0, 1] of smoothstep(x) = y, y in [0, 1] */
    return GD_R(0.5) - GD_SIN(GD_ASIN(GD_R(1.0) - GD_R(2.0) * y) / GD_R(3.0));
}

/* No easing (ResumeEasing.end): a stop, the carrier's stop, a reset. */
static void gd_resume_end(gd_controller *c) {
    c->resume_x = GD_R(1.0);
    c->resume_from = GD_SLOPE_FADE_S;
    c->resume_slope = c->resume_rate = GD_R(0.0);
}

/* ResumeEasing.active: easing while x < 1 or the slope still fades (resume_from is the time since then). */
static int gd_resuming(const gd_controller *c) {
    return c->resume_x < GD_R(1.0) || c->resume_from < GD_SLOPE_FADE_S;
}

/* After a stop: the rest of a start from standing (gaitdata.controller.resume); nothing without a stop. */
void gd_resume(gd_controller *c) {
    if (!c->stopping) return;
    c->stopping = 0;
    c->resume_from = c->shape;
    c->resume_slope = c->shape_rate;
    c->resume_x = c->resume_rate = GD_R(0.0);
    gd_band_reset(c, c->shape);     /* the easing starts at the read speed: no lag behind it */
}

/* ResumeEasing.shape_mps: the shape speed of a tick of the resume, from the clipped tracked speed. */
static gd_real gd_resume_shape(gd_controller *c, gd_real target, gd_real dt) {
    gd_real shape, rest;
    if (c->resume_rate == GD_R(0.0)) {     /* the first tick after the resume: where in a start the shape speed is */
        if (target <= c->resume_from) {
            gd_resume_end(c);
            return target;
        }
        c->resume_x = gd_inverse_smoothstep(c->resume_from / target);
        c->resume_rate = GD_RESUME_ACCEL_MPS2 / target;
        c->resume_slope -= GD_R(6.0) * GD_RESUME_ACCEL_MPS2 * c->resume_x * (GD_R(1.0) - c->resume_x);    /* k */
        c->resume_from = GD_R(0.0);
    }
    c->resume_x += dt * c->resume_rate;
    c->resume_from += dt;
    shape = target * gd_smoothstep(c->resume_x);
    if (c->resume_from < GD_SLOPE_FADE_S) {
        rest = GD_R(1.0) - c->resume_from / GD_SLOPE_FADE_S;
        shape += c->resume_slope * c->resume_from * rest * rest;
        return shape < GD_R(0.0) ? GD_R(0.0) : gd_min(shape, target);
    }
    return shape;
}

"""

C_EMERGENCY = r"""/* Shortest time to cover `error` (>= 0) from `toward` deg/s (positive toward) to rest at `accel`. */
static gd_real gd_time_to_stand(gd_real error, gd_real toward, gd_real accel, gd_real v_max) {
    gd_real t0 = GD_R(0.0), peak, cruise;
    if (toward < GD_R(0.0)) {
        t0 = -toward / accel;
        error += toward * toward / (GD_R(2.0) * accel);
        toward = GD_R(0.0);
    }
    toward = gd_min(toward, v_max);
    peak = GD_SQRT(accel * error + GD_R(0.5) * toward * toward);
    if (peak <= v_max) return t0 + (GD_R(2.0) * peak - toward) / accel;
    cruise = error - (v_max * v_max - toward * toward) / (GD_R(2.0) * accel) - v_max * v_max / (GD_R(2.0) * accel);
    return t0 + (v_max - toward) / accel + cruise / v_max + v_max / accel;
}

/* The gentlest acceleration (<= a_max) that stands within target_s; its time in *time. */
static gd_real gd_stand_accel(gd_real error, gd_real toward, gd_real v_max, gd_real a_max, gd_real target_s,
                              gd_real dt, gd_real *time) {
    gd_real distance = GD_FABS(error), floor_accel, top = a_max < GD_INF ? a_max : GD_R(1e12), low, high;
    int k;
    *time = GD_R(0.0);
    if (distance == GD_R(0.0) && toward == GD_R(0.0)) return top;
    if (toward > GD_R(0.0) && distance <= toward * dt) {
        *time = gd_time_to_stand(distance, toward, top, v_max);
        return top;
    }
    floor_accel = toward > GD_R(0.0) ? toward * toward / (GD_R(2.0) * (distance - toward * dt)) : GD_R(0.0);
    if (distance == GD_R(0.0) || gd_time_to_stand(distance, toward, top, v_max) > target_s || floor_accel >= top) {
        *time = gd_time_to_stand(distance, toward, top, v_max);     /* (or the least overshoot the limit allows) */
        return top;
    }
    low = gd_max(floor_accel, GD_R(1e-6));
    if (gd_time_to_stand(distance, toward, low, v_max) <= target_s) {
        *time = gd_time_to_stand(distance, toward, low, v_max);
        return low;
    }
    high = top;
    for (k = 0; k < GD_STAND_ITERATIONS; ++k) {
        gd_real middle = GD_SQRT(low * high);
        if (gd_time_to_stand(distance, toward, middle, v_max) <= target_s) high = middle; else low = middle;
    }
    *time = gd_time_to_stand(distance, toward, high, v_max);
    return high;
}

gd_real gd_emergency_stop(gd_controller *c, int mode, gd_real stand_time_s) {
    int k;
    gd_real longest = GD_R(0.0);
    if (mode != GD_STAND) mode = GD_HOLD;
    /* the joints' velocities now: the feed-forward's (c->velocity) */
    if (mode == GD_HOLD) {
        for (k = 0; k < GD_JOINTS; ++k)
            longest = gd_max(longest, GD_FABS(c->velocity[k]) / c->config.emergency_accel_dps2[k]);
        c->emergency_time = longest;
    } else {
        gd_real target = GD_STAND_MARGIN * (gd_finite_positive(stand_time_s) ? stand_time_s : GD_STAND_TIME_S);
        for (k = 0; k < GD_JOINTS; ++k) {
            gd_real rest = gd_standing(k), y = c->output[k], u = c->velocity[k], time;
            c->stand_accel[k] = gd_stand_accel(rest - y, rest >= y ? u : -u, c->config.emergency_velocity_dps[k],
                                               c->config.emergency_accel_dps2[k], target,
                                               c->previous_dt > GD_R(0.0) ? c->previous_dt : GD_R(0.001), &time);
            longest = gd_max(longest, time);
        }
        c->emergency_time = longest <= target ? longest / GD_STAND_MARGIN : longest;
    }
    c->emergency = (signed char)mode;
    return c->emergency_time;
}

static void gd_emergency_tick(gd_controller *c, gd_real dt, gd_setpoints *out) {
    int k;
    for (k = 0; k < GD_JOINTS; ++k) {
        gd_real y = c->output[k], u = c->velocity[k], before = u;
        if (c->emergency == GD_HOLD) {
            gd_real step = c->config.emergency_accel_dps2[k] * dt;
            u = GD_FABS(u) <= step ? GD_R(0.0) : u - gd_copysign(step, u);
            y += u * dt;
        } else {
            gd_follow(&y, &u, gd_standing(k), GD_R(0.0), c->config.emergency_velocity_dps[k], c->stand_accel[k],
                      dt, -GD_INF, GD_INF);
        }
        c->output[k] = y;
        c->velocity[k] = u;
        c->accel[k] = (u - before) / dt;
    }
    gd_keep_in_range(c);
    c->time += dt;
    c->shape = GD_R(0.0);
    c->standing = gd_at_standing_pose(c);
    gd_remember(c, GD_R(0.0), 0, 0, out);
}

static void gd_raise_fault(gd_controller *c, gd_real dt, gd_setpoints *out) {
    c->fault = 1;
    gd_emergency_stop(c, GD_HOLD, GD_STAND_TIME_S);
    if (dt > GD_R(0.0)) gd_emergency_tick(c, dt, out);
    else gd_remember(c, GD_R(0.0), 0, 0, out);
}

"""


#: One tick's reading of the input (a speed, a distance, or the stop profile without one): ``gd_from_speed``,
#: ``gd_from_distance``, ``gd_from_stop`` (`gaitdata.controller.inputs`).
C_READINGS = r"""/* One tick's reading: increment (m), exact zero, measured speed (clipped), clipped; 0 for a fault. */
typedef struct { gd_real increment, measured; int exact_zero, clipped; } gd_reading;

static int gd_from_speed(gd_controller *c, gd_real dt, gd_real value, gd_reading *r) {
    gd_real previous = c->previous_speed;
    if (!isfinite(value) || GD_FABS(value - previous) > GD_SPEED_JUMP_MPS + GD_MAX_ACCEL_MPS2 * dt) return 0;
    c->previous_speed = value;
    r->clipped = value < GD_R(0.0) || value > gd_table_top_speed_mps();
    r->measured = value < GD_R(0.0) ? GD_R(0.0) : gd_min(value, gd_table_top_speed_mps());
    r->increment = GD_R(0.5) * (value + previous) * dt;
    r->exact_zero = value == GD_R(0.0);
    return 1;
}

static int gd_from_distance(gd_controller *c, gd_real dt, gd_real distance, gd_reading *r) {
    gd_real increment, speed;
    if (!isfinite(distance)) return 0;
    if (!c->has_distance) {
        c->has_distance = 1;
        c->previous_distance = distance;
        r->increment = r->measured = GD_R(0.0);
        r->exact_zero = 1;
        r->clipped = 0;
        return 1;
    }
    increment = distance - c->previous_distance;
    if (GD_FABS(increment - c->previous_increment) > GD_DISTANCE_JUMP_M + GD_MAX_ACCEL_MPS2 * dt * dt) return 0;
    c->previous_distance = distance;
    c->previous_increment = increment;
    speed = increment / dt;
    r->increment = increment;
    r->exact_zero = increment == GD_R(0.0);
    r->measured = speed < GD_R(0.0) ? GD_R(0.0) : gd_min(speed, gd_table_top_speed_mps());
    r->clipped = increment < c->legs_offset - GD_R(1e-12) || speed > gd_table_top_speed_mps();   /* behind the legs */
    return 1;
}

static void gd_from_stop(gd_controller *c, gd_real dt, gd_reading *r) {
    gd_real before = gd_stop_speed(c), t = c->stop_elapsed, after;
    c->stop_elapsed = t + dt;
    after = gd_stop_speed(c);
    c->stop_elapsed = t;
    r->increment = GD_R(0.5) * (before + after) * dt;
    r->exact_zero = after == GD_R(0.0);
    r->measured = after;
    r->clipped = 0;
}

"""

#: The read speed through the walk -> run band (``gd_band_read``, `gaitdata.controller.band.BandSlew`), before
#: `C_BLOCKS` (its ``gd_resume`` and the state's functions use it).
C_BAND = r"""/* ---- the walk -> run band (gaitdata.controller.band.BandSlew): what the table is read at ---- */
/* The read speed's largest rate (m/s^2) at read, moving up (rising) or down: inside the band its width over a stride
   (or a share of the time to standing while the carrier slows, or of a stop profile's time left), moving down it
   divided by the weight's slope, so that the style changes at an even rate; approaching it, braking into it. */
static gd_real gd_band_cap(gd_real read, int rising, gd_real shape, gd_real rate, gd_real stop_left, gd_real *jerk) {
    gd_real crossing = GD_BAND_STRIDE_S, inside, distance;
    if (rate < GD_R(0.0) && GD_BAND_STOP_SHARE * shape < crossing * -rate) {
        crossing = GD_BAND_STOP_SHARE * shape / -rate;
    }
    if (GD_BAND_PROFILE_STOP_SHARE * stop_left < crossing) crossing = GD_BAND_PROFILE_STOP_SHARE * stop_left;
    inside = (GD_BAND_HIGH_MPS - GD_BAND_LOW_MPS) / crossing;
    *jerk = GD_BAND_RATE_CHANGE_MPS3;
    if (GD_BAND_LOW_MPS <= read && read <= GD_BAND_HIGH_MPS) {
        *jerk = gd_min(GD_BAND_RATE_CHANGE_MPS3, inside / (GD_BAND_EASE_SHARE * crossing));
        if (!rising) {      /* moving down the band: the style at an even rate (divided by the weight's slope) */
            gd_real x = (read - GD_BAND_LOW_MPS) / (GD_BAND_HIGH_MPS - GD_BAND_LOW_MPS);
            inside /= gd_max(GD_R(30.0) * x * x * (GD_R(1.0) - x) * (GD_R(1.0) - x), GD_BAND_EDGE_SLOPE);
        }
        return inside;
    }
    distance = rising ? GD_BAND_LOW_MPS - read : read - GD_BAND_HIGH_MPS;
    if (distance <= GD_R(0.0) || distance >= GD_BAND_APPROACH_MPS) return GD_INF;
    return GD_SQRT(inside * inside + GD_R(2.0) * GD_BAND_RATE_CHANGE_MPS3 * distance);
}

/* Start again at a shape speed with no lag. */
static void gd_band_reset(gd_controller *c, gd_real speed) {
    c->band_previous = speed;
    c->band_lag = c->band_rate = GD_R(0.0);
}

/* A step of the read speed (m/s) whose rate grows by at most step (m/s^2) beyond the last (m/s^2). */
static gd_real gd_band_eased(gd_real move, gd_real last_rate, gd_real step, gd_real dt) {
    gd_real rate = move / dt;
    gd_real falling = gd_min(last_rate, GD_R(0.0)) - step, rising = gd_max(last_rate, GD_R(0.0)) + step;
    if (rate < GD_R(0.0) && rate < falling) return dt * falling;
    if (rate > GD_R(0.0) && rate > rising) return dt * rising;
    return move;
}

/* This tick's read speed from the shape speed (m/s): the shape speed itself unless it lags or is near the band. The
   last shape speed, the lag and the read speed's rate are carried exactly (never from the rounded read speed). */
static gd_real gd_band_read(gd_controller *c, gd_real shape, gd_real dt, gd_real stop_left) {
    gd_real previous = c->band_previous, lag = c->band_lag, read = c->shape, last_rate, change, free, move, cap, jerk;
    int limited;
    c->band_previous = shape;
    if (lag == GD_R(0.0) && (shape < GD_BAND_LOW_MPS - GD_BAND_APPROACH_MPS
                             || shape > GD_BAND_HIGH_MPS + GD_BAND_APPROACH_MPS)) return shape;
    if (shape == GD_R(0.0)) {
        c->band_lag = c->band_rate = GD_R(0.0);
        return GD_R(0.0);
    }
    last_rate = lag != GD_R(0.0) ? c->band_rate : c->shape_rate;
    change = shape - previous;
    free = previous > GD_R(0.0) ? lag * (shape / previous) * GD_EXP(-GD_BAND_CATCH_UP_PER_S * dt) : GD_R(0.0);
    move = change + (free - lag);             /* the read speed's step if nothing limits it */
    cap = gd_band_cap(read, move > GD_R(0.0), shape, change / dt, stop_left, &jerk) * dt;
    limited = move > cap || -move > cap;
    if (limited) move = move > GD_R(0.0) ? cap : -cap;
    if (limited || lag != GD_R(0.0) || (GD_BAND_LOW_MPS <= read && read <= GD_BAND_HIGH_MPS)) {
        gd_real eased = gd_band_eased(move, last_rate, jerk * dt, dt);
        limited = limited || eased != move;
        move = eased;
    }
    lag = limited ? (lag - change) + move : free;
    if (GD_FABS(lag) <= GD_BAND_SNAP_MPS && !(GD_BAND_LOW_MPS < shape + lag && shape + lag < GD_BAND_HIGH_MPS)
        && !(GD_BAND_LOW_MPS < shape && shape < GD_BAND_HIGH_MPS)) lag = GD_R(0.0);
    c->band_lag = lag;
    c->band_rate = move / dt;
    return shape + lag;
}

"""
