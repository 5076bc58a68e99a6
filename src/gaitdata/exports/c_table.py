"""The compact table (`CompactTable`) as C: its numbers and the table-read functions, in a ``.c`` and a ``.h``.

The data are defined once, in the ``.c`` file (``const`` arrays: flash on a microcontroller); the
``.h`` declares them and the functions, so any number of translation units may include it. The
functions compute exactly what `CompactReader` computes (the same stored numbers, the same
slopes, the same series), in ``gd_real``: ``float`` by default, ``double`` with ``-DGD_DOUBLE``.
Every entry point takes any input: a NaN speed is read as 0, a speed outside the table is clipped
to it, a NaN or infinite phase is read as 0, so every output is finite and inside the table's
range (no input reaches an array index except through the clipped speed).

`table_header` and `table_source` give the two texts; `gaitdata.exports.c_controller` adds the
controller after them.
"""

from __future__ import annotations

import numpy as np

from ..controller.compact import ENVELOPE_STEP_DEG, CompactTable
from ..controller.table import TABLE_JOINTS
from ..trajectory.control_points import STANDING_POSE_DEG
from .c_source import comment_block, fill, float_array, float_literal, guard_name, int_array

__all__ = ["table_header", "table_source", "c_files", "describe", "TABLE_FUNCTIONS", "REAL_TYPES_H",
           "REAL_MACROS_C"]

#: The entry points the ``.h`` declares (every one takes any input).
TABLE_FUNCTIONS = ("gd_table_top_speed_mps", "gd_table_angles", "gd_table_motion", "gd_table_stride_frequency_hz",
                   "gd_table_stride_length_m", "gd_table_envelope", "gd_angles_deg", "gd_stride_frequency_hz")

#: The arithmetic type, chosen at compile time (the header part).
REAL_TYPES_H = r"""#include <stdint.h>

/* Arithmetic: float by default (a single-precision FPU); compile every file with -DGD_DOUBLE for
   double. The table's numbers are float32 and int16 in both builds. */
#ifdef GD_DOUBLE
typedef double gd_real;
#else
typedef float gd_real;
#endif

/* Setpoints, deg, flexion / forward positive (hip = thigh to the vertical, knee flexion, shoulder =
   upper arm to the vertical), always in this order: */
#define GD_JOINTS 6
#define GD_HIP_LEFT 0
#define GD_HIP_RIGHT 1
#define GD_KNEE_LEFT 2
#define GD_KNEE_RIGHT 3
#define GD_SHOULDER_LEFT 4
#define GD_SHOULDER_RIGHT 5
"""

#: The math of either build (the source part).
REAL_MACROS_C = r"""#ifdef GD_DOUBLE
#define GD_FLOOR floor
#define GD_SIN sin
#define GD_COS cos
#define GD_SQRT sqrt
#define GD_EXP exp
#define GD_FABS fabs
#define GD_R(x) (x)
#else
#define GD_FLOOR floorf
#define GD_SIN sinf
#define GD_COS cosf
#define GD_SQRT sqrtf
#define GD_EXP expf
#define GD_FABS fabsf
#define GD_R(x) (x##f)
#endif
#define GD_TWO_PI GD_R(6.28318530717958647692)
"""

_HEADER_TABLE = r"""
/* The compact table (defined once, in the .c file): @NODES@ speed nodes, harmonics hip @K_HIP@,
   knee @K_KNEE@, shoulder @K_SHOULDER@; coefficient c of joint J at node n is
   gd_J_code[n * GD_J_COEFFICIENTS + c] * gd_J_scale[c] (deg; a0, a1, b1, ..., aK, bK). */
#define GD_SPEED_NODES @NODES@
#define GD_LOWEST_NODE @LOWEST_NODE@
#define GD_MAX_HARMONIC @K_MAX@
#define GD_HIP_COEFFICIENTS @C_HIP@
#define GD_KNEE_COEFFICIENTS @C_KNEE@
#define GD_SHOULDER_COEFFICIENTS @C_SHOULDER@
extern const float gd_speed_mps[GD_SPEED_NODES];
extern const float gd_stride_hz[GD_SPEED_NODES];
extern const uint8_t gd_break_node[GD_SPEED_NODES];
extern const float gd_hip_scale[GD_HIP_COEFFICIENTS];
extern const float gd_knee_scale[GD_KNEE_COEFFICIENTS];
extern const float gd_shoulder_scale[GD_SHOULDER_COEFFICIENTS];
extern const int16_t gd_hip_code[GD_SPEED_NODES * GD_HIP_COEFFICIENTS];
extern const int16_t gd_knee_code[GD_SPEED_NODES * GD_KNEE_COEFFICIENTS];
extern const int16_t gd_shoulder_code[GD_SPEED_NODES * GD_SHOULDER_COEFFICIENTS];
/* The envelope per speed interval and joint (hip, knee, shoulder), deg: code x GD_ENVELOPE_STEP_DEG. */
#define GD_ENVELOPE_STEP_DEG @ENVELOPE_STEP@
extern const int16_t gd_envelope_low_code[(GD_SPEED_NODES - 1) * 3];
extern const int16_t gd_envelope_high_code[(GD_SPEED_NODES - 1) * 3];

/* Table reads. Any input is taken: speed NaN or < 0 -> 0, above the top -> the top; phase NaN or
   infinite -> 0 (only its fraction is used). */
gd_real gd_table_top_speed_mps(void);                      /* m/s */
void gd_table_angles(gd_real speed_mps, gd_real phase, gd_real out_deg[GD_JOINTS]);
/* The angles and their partial derivatives (the feed-forward's chain rule): out[GD_ANGLE] deg,
   [GD_D_PHASE] deg/cycle, [GD_D_PHASE2] deg/cycle^2, [GD_D_SPEED] deg/(m/s), [GD_D_PHASE_SPEED]
   deg/(cycle m/s), [GD_D_SPEED2] deg/(m/s)^2; each GD_JOINTS in joint order. */
#define GD_MOTION_TERMS 6
#define GD_ANGLE 0
#define GD_D_PHASE 1
#define GD_D_PHASE2 2
#define GD_D_SPEED 3
#define GD_D_PHASE_SPEED 4
#define GD_D_SPEED2 5
void gd_table_motion(gd_real speed_mps, gd_real phase, gd_real out[GD_MOTION_TERMS][GD_JOINTS]);
gd_real gd_table_stride_frequency_hz(gd_real speed_mps);   /* Hz */
gd_real gd_table_stride_length_m(gd_real speed_mps);       /* m; v_lo / f(v_lo) below v_lo */
void gd_table_envelope(gd_real speed_mps, gd_real low_deg[GD_JOINTS], gd_real high_deg[GD_JOINTS]);

/* The reference functions of table format 1.x, kept (double in, double out). */
void gd_angles_deg(double speed_mps, double phase, double out[6]);
double gd_stride_frequency_hz(double speed_mps);
"""

_SOURCE_TABLE = r"""
/* ---- the table's numbers ---------------------------------------------------------------- */
static const float gd_lowest_mps = @LOWEST@;   /* v_lo: amplitude and stride rule below it, m/s */
static const float gd_stand_deg[3] = {@STAND@};   /* standing pose, hip / knee / shoulder, deg */
@ARRAYS@
/* ---- table reads -------------------------------------------------------------------------- */
static gd_real gd_clip_speed(gd_real speed_mps) {
    gd_real top = (gd_real)gd_speed_mps[GD_SPEED_NODES - 1];
    if (!(speed_mps > GD_R(0.0))) return GD_R(0.0);      /* NaN and negatives */
    return speed_mps > top ? top : speed_mps;
}

/* The interval [i, i + 1] holding a clipped speed, and the fraction s in it. */
static int gd_locate(gd_real v, gd_real *s) {
    int lo = 0, hi = GD_SPEED_NODES - 1;
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if ((gd_real)gd_speed_mps[mid] <= v) lo = mid; else hi = mid;
    }
    *s = (v - (gd_real)gd_speed_mps[lo]) / ((gd_real)gd_speed_mps[lo + 1] - (gd_real)gd_speed_mps[lo]);
    return lo;
}

static gd_real gd_width(int j) { return (gd_real)gd_speed_mps[j + 1] - (gd_real)gd_speed_mps[j]; }

/* w[k] holds the value at node i - 2 + k (k = 0..5; nodes outside the table are never read). */
static gd_real gd_secant(const gd_real *w, int i, int j) { return (w[j + 1 - i + 2] - w[j - i + 2]) / gd_width(j); }

/* The slope at node n of the planner's rule (gaitdata.trajectory.hermite.centred_slopes): the
   three-point derivative, one-sided at the ends, the mean of the one-sided ones at a break node. */
static gd_real gd_node_slope(const gd_real *w, int i, int n, int corner) {
    gd_real h_left, h_right, left, right, from_right;
    if (n == 0) return gd_secant(w, i, 0);
    if (n == GD_SPEED_NODES - 1) return gd_secant(w, i, n - 1);
    h_left = gd_width(n - 1);
    h_right = gd_width(n);
    left = gd_secant(w, i, n - 1);
    right = gd_secant(w, i, n);
    if (n == corner || (gd_break_node[n] && n >= 2 && n <= GD_SPEED_NODES - 3)) {
        from_right = right - (gd_secant(w, i, n + 1) - right) * h_right / (h_right + gd_width(n + 1));
        if (n == corner) return from_right;   /* a corner (the stride frequency at v_lo): from above only */
        return GD_R(0.5) * (left + (left - gd_secant(w, i, n - 2)) / (h_left + gd_width(n - 2)) * h_left
                            + from_right);
    }
    return (left * h_right + right * h_left) / (h_left + h_right);
}

/* The cubic Hermite in speed on [i, i + 1] at fraction s, from the window w (corner: see gd_node_slope): its
   value, and its first and second derivative per m/s (out[0..2]); the value is returned. */
static gd_real gd_cubic_terms(const gd_real *w, int i, gd_real s, int corner, gd_real out[3]) {
    gd_real h = gd_width(i), y0 = w[2], d = w[3] - w[2];
    gd_real m0 = gd_node_slope(w, i, i, corner) * h, m1 = gd_node_slope(w, i, i + 1, corner) * h;
    gd_real a = GD_R(3.0) * d - GD_R(2.0) * m0 - m1, b = m0 + m1 - GD_R(2.0) * d;
    out[0] = y0 + s * (m0 + s * (a + s * b));
    out[1] = (m0 + s * (GD_R(2.0) * a + GD_R(3.0) * s * b)) / h;
    out[2] = (GD_R(2.0) * a + GD_R(6.0) * s * b) / (h * h);
    return out[0];
}

/* The cubic is linear in the window's values: its weights on the six nodes around [i, i + 1] at s (and those of
   its first and second derivative in speed, per m/s), found once per read (the cubic of each unit window), serve
   every coefficient. */
static void gd_weights(int i, gd_real s, gd_real weight[3][6]) {
    gd_real unit[6], terms[3];
    int k, m;
    for (k = 0; k < 6; ++k) {
        for (m = 0; m < 6; ++m) unit[m] = m == k ? GD_R(1.0) : GD_R(0.0);
        gd_cubic_terms(unit, i, s, -1, terms);
        for (m = 0; m < 3; ++m) weight[m][k] = terms[m];
    }
}

static gd_real gd_coefficient(const int16_t *code, const float *scale, int width, int column, int i,
                              const gd_real *weight) {
    gd_real sum = GD_R(0.0);
    int k;
    for (k = 0; k < 6; ++k) {
        int node = i - 2 + k;
        if (node >= 0 && node < GD_SPEED_NODES) sum += weight[k] * (gd_real)code[node * width + column];
    }
    return sum * (gd_real)scale[column];
}

/* One joint's Fourier series and its derivatives: right side at the phase (out[term][right]), left side half a
   cycle later ((-1)^k, out[term][right - 1]). Each coefficient is found once per derivative order in speed m
   (weight[m]); its terms in phase follow: d/d phase of a cos + b sin (2 pi k phase) is 2 pi k (b cos - a sin),
   d^2/d phase^2 is -(2 pi k)^2 (a cos + b sin). The terms of order m in speed start at GD_MOTION_TERMS index
   m (7 - m) / 2 (0, 3, 5: angle, d/d speed, d^2/d speed^2), 3 - m of them (0, 1, 2 in phase). */
static void gd_series(const int16_t *code, const float *scale, int harmonics, int i, gd_real weight[3][6],
                      const gd_real *amplitude, const gd_real *cs, const gd_real *sn, int right,
                      gd_real out[GD_MOTION_TERMS][GD_JOINTS]) {
    int width = 2 * harmonics + 1, k, m, j;
    gd_real stand = (gd_real)gd_stand_deg[right / 2], r[GD_MOTION_TERMS], l[GD_MOTION_TERMS];
    for (j = 0; j < GD_MOTION_TERMS; ++j) r[j] = GD_R(0.0);
    for (m = 0; m < 3; ++m) {      /* the mean, and the standing pose's share: stand (1 - a) and its derivatives */
        r[m * (7 - m) / 2] = gd_coefficient(code, scale, width, 0, i, weight[m])
                           + stand * ((m == 0 ? GD_R(1.0) : GD_R(0.0)) - amplitude[m]);
    }
    for (j = 0; j < GD_MOTION_TERMS; ++j) l[j] = r[j];
    for (k = 1; k <= harmonics; ++k) {
        gd_real turn = GD_TWO_PI * (gd_real)k;
        for (m = 0; m < 3; ++m) {
            gd_real a = gd_coefficient(code, scale, width, 2 * k - 1, i, weight[m]);
            gd_real b = gd_coefficient(code, scale, width, 2 * k, i, weight[m]);
            gd_real t[3];
            t[0] = a * cs[k] + b * sn[k];
            t[1] = turn * (b * cs[k] - a * sn[k]);
            t[2] = -turn * turn * t[0];
            for (j = 0; j < 3 - m; ++j) {
                r[m * (7 - m) / 2 + j] += t[j];
                l[m * (7 - m) / 2 + j] += (k & 1) ? -t[j] : t[j];
            }
        }
    }
    for (j = 0; j < GD_MOTION_TERMS; ++j) {
        out[j][right - 1] = l[j];
        out[j][right] = r[j];
    }
}

gd_real gd_table_top_speed_mps(void) { return (gd_real)gd_speed_mps[GD_SPEED_NODES - 1]; }

void gd_table_angles(gd_real speed_mps, gd_real phase, gd_real out_deg[GD_JOINTS]) {
    gd_real motion[GD_MOTION_TERMS][GD_JOINTS];
    int k;
    gd_table_motion(speed_mps, phase, motion);
    for (k = 0; k < GD_JOINTS; ++k) out_deg[k] = motion[GD_ANGLE][k];
}

void gd_table_motion(gd_real speed_mps, gd_real phase, gd_real out[GD_MOTION_TERMS][GD_JOINTS]) {
    gd_real v = gd_clip_speed(speed_mps), s, weight[3][6], cs[GD_MAX_HARMONIC + 1], sn[GD_MAX_HARMONIC + 1];
    gd_real amplitude[3] = {GD_R(1.0), GD_R(0.0), GD_R(0.0)};
    int i = gd_locate(v, &s), k;
    gd_weights(i, s, weight);
    if (v < (gd_real)gd_lowest_mps) {
        /* below v_lo the angle is stand + a (series - stand), a = 6x^5 - 15x^4 + 10x^3, x = v / v_lo: a and its
           derivatives in speed go into the coefficients' weights (the product rule), the stand's share into
           gd_series */
        gd_real lowest = (gd_real)gd_lowest_mps, x = v / lowest;
        amplitude[0] = x * x * x * (x * (GD_R(6.0) * x - GD_R(15.0)) + GD_R(10.0));
        amplitude[1] = GD_R(30.0) * x * x * (x - GD_R(1.0)) * (x - GD_R(1.0)) / lowest;
        amplitude[2] = GD_R(60.0) * x * (x - GD_R(1.0)) * (GD_R(2.0) * x - GD_R(1.0)) / (lowest * lowest);
        for (k = 0; k < 6; ++k) {
            gd_real w0 = weight[0][k], w1 = weight[1][k];
            weight[2][k] = amplitude[2] * w0 + GD_R(2.0) * amplitude[1] * w1 + amplitude[0] * weight[2][k];
            weight[1][k] = amplitude[1] * w0 + amplitude[0] * w1;
            weight[0][k] = amplitude[0] * w0;
        }
    }
    if (!isfinite(phase)) phase = GD_R(0.0);
    phase -= GD_FLOOR(phase);
    cs[0] = GD_R(1.0);
    sn[0] = GD_R(0.0);
    cs[1] = GD_COS(GD_TWO_PI * phase);
    sn[1] = GD_SIN(GD_TWO_PI * phase);
    for (k = 2; k <= GD_MAX_HARMONIC; ++k) {   /* cos / sin of k theta by the angle-sum rule */
        cs[k] = cs[k - 1] * cs[1] - sn[k - 1] * sn[1];
        sn[k] = sn[k - 1] * cs[1] + cs[k - 1] * sn[1];
    }
    gd_series(gd_hip_code, gd_hip_scale, @K_HIP@, i, weight, amplitude, cs, sn, 1, out);
    gd_series(gd_knee_code, gd_knee_scale, @K_KNEE@, i, weight, amplitude, cs, sn, 3, out);
    gd_series(gd_shoulder_code, gd_shoulder_scale, @K_SHOULDER@, i, weight, amplitude, cs, sn, 5, out);
}

gd_real gd_table_stride_frequency_hz(gd_real speed_mps) {
    gd_real v = gd_clip_speed(speed_mps), s, w[6], terms[3];
    int i, k;
    if (v < (gd_real)gd_lowest_mps) return (gd_real)gd_stride_hz[GD_LOWEST_NODE] * v / (gd_real)gd_lowest_mps;
    i = gd_locate(v, &s);
    for (k = 0; k < 6; ++k) {
        int node = i - 2 + k;
        w[k] = (node >= 0 && node < GD_SPEED_NODES) ? (gd_real)gd_stride_hz[node] : GD_R(0.0);
    }
    return gd_cubic_terms(w, i, s, GD_LOWEST_NODE, terms);
}

gd_real gd_table_stride_length_m(gd_real speed_mps) {
    gd_real v = gd_clip_speed(speed_mps), rest = (gd_real)gd_lowest_mps / (gd_real)gd_stride_hz[GD_LOWEST_NODE], f;
    if (v < (gd_real)gd_lowest_mps) return rest;
    f = gd_table_stride_frequency_hz(v);
    return f > GD_R(0.0) ? v / f : rest;
}

void gd_table_envelope(gd_real speed_mps, gd_real low_deg[GD_JOINTS], gd_real high_deg[GD_JOINTS]) {
    gd_real s;
    int i = gd_locate(gd_clip_speed(speed_mps), &s), k;
    for (k = 0; k < GD_JOINTS; ++k) {
        low_deg[k] = (gd_real)gd_envelope_low_code[i * 3 + k / 2] * (gd_real)GD_ENVELOPE_STEP_DEG;
        high_deg[k] = (gd_real)gd_envelope_high_code[i * 3 + k / 2] * (gd_real)GD_ENVELOPE_STEP_DEG;
    }
}

/* A double as gd_real without overflow (beyond +-1e30 it is held there; NaN stays NaN). */
static gd_real gd_from_double(double x) {
    if (x > 1e30) return GD_R(1e30);
    if (x < -1e30) return GD_R(-1e30);
    return (gd_real)x;
}

void gd_angles_deg(double speed_mps, double phase, double out[6]) {
    gd_real angles[GD_JOINTS];
    int k;
    if (!isfinite(phase)) phase = 0.0;
    gd_table_angles(gd_from_double(speed_mps), (gd_real)(phase - floor(phase)), angles);
    for (k = 0; k < GD_JOINTS; ++k) out[k] = (double)angles[k];
}

double gd_stride_frequency_hz(double speed_mps) {
    return (double)gd_table_stride_frequency_hz(gd_from_double(speed_mps));
}
"""


def _stems(table: CompactTable) -> dict:
    harmonics = table.harmonics
    return {"K_HIP": harmonics["hip"], "K_KNEE": harmonics["knee"], "K_SHOULDER": harmonics["shoulder"]}


def table_header(table: CompactTable) -> str:
    """The ``.h`` part of the table: sizes, ``extern`` declarations of the data, the read functions."""
    harmonics = table.harmonics
    return fill(_HEADER_TABLE, NODES=table.speeds_mps.size, LOWEST_NODE=_lowest_node(table),
                ENVELOPE_STEP=f"{ENVELOPE_STEP_DEG!r}",
                K_MAX=max(harmonics.values()), **_stems(table),
                **{f"C_{j.upper()}": 2 * harmonics[j] + 1 for j in TABLE_JOINTS})


def table_source(table: CompactTable) -> str:
    """The ``.c`` part of the table: the arrays (defined once) and the read functions."""
    nodes = table.speeds_mps.size
    flags = np.zeros(nodes, dtype=int)
    flags[list(table.break_nodes)] = 1
    arrays = [float_array("gd_speed_mps[GD_SPEED_NODES]", table.speeds_mps),
              float_array("gd_stride_hz[GD_SPEED_NODES]", table.stride_frequency_hz),
              int_array("uint8_t", "gd_break_node[GD_SPEED_NODES]", flags)]
    for joint in TABLE_JOINTS:
        name = joint.upper()
        arrays.append(float_array(f"gd_{joint}_scale[GD_{name}_COEFFICIENTS]", table.scales[joint]))
        arrays.append(int_array("int16_t", f"gd_{joint}_code[GD_SPEED_NODES * GD_{name}_COEFFICIENTS]",
                                table.codes[joint]))
    low, high = table.envelope_codes()
    arrays.append(int_array("int16_t", "gd_envelope_low_code[(GD_SPEED_NODES - 1) * 3]", low.ravel()))
    arrays.append(int_array("int16_t", "gd_envelope_high_code[(GD_SPEED_NODES - 1) * 3]", high.ravel()))
    stand = ", ".join(float_literal(STANDING_POSE_DEG.get(j, 0.0)) for j in TABLE_JOINTS)
    return fill(_SOURCE_TABLE, LOWEST=float_literal(table.lowest_speed_mps), STAND=stand, ARRAYS="".join(arrays),
                **_stems(table))


def _lowest_node(table: CompactTable) -> int:
    return int(np.flatnonzero(table.speeds_mps == table.lowest_speed_mps)[0])


def describe(table: CompactTable) -> list:
    """The lines every compact C file's comment starts with: what it is, its error and size."""
    info = table.info
    coefficients = info.get("coefficients") or {}
    return [
        f"Compact table: {table.speeds_mps.size} speed nodes (0-{table.top_speed_mps:.4f} m/s), harmonics "
        + ", ".join(f"{j} {table.harmonics[j]}" for j in TABLE_JOINTS) + ", 16-bit codes.",
        f"Largest error against the planner: {info.get('max_error_deg', float('nan')):.4f} deg (plan_angles on the "
        "table's SpeedPlan, both sides, every joint, 1024 phases at every node, 7 points inside every speed "
        "interval and 2000 even speeds).",
        f"Table data: {table.data_bytes} bytes (int16 codes and envelope, float32 nodes, scales, stride frequencies).",
        f"values_version {coefficients.get('values_version')}, content_sha256 {coefficients.get('content_sha256')}",
    ]


def c_files(table: CompactTable, metadata: dict, header_name: str, stem: str) -> tuple[str, str]:
    """The ``.c`` and ``.h`` texts of the compact table alone (data and table reads)."""
    head = comment_block(["gaitdata compact gait table for a mannequin controller. Generated; do not edit.",
                          *describe(table)], metadata)
    guard = guard_name(stem)
    header = (head + f"#ifndef {guard}\n#define {guard}\n\n" + REAL_TYPES_H + table_header(table)
              + f"\n#endif /* {guard} */\n")
    source = (head + "#include <math.h>\n" + f'#include "{header_name}"\n\n' + REAL_MACROS_C
              + table_source(table))
    return source, header
