"""The controller's tables for embedded controllers: CSV, JSON and C (a ``.c`` and a ``.h``).

`write_table` writes a `LookupTable` (below) or a `CompactTable` (`gaitdata.exports.compact`: the
C export's default, with the C controller of `gaitdata.exports.c_controller`).

Every format holds the same numbers: at S speed nodes (m/s) and P phase nodes ``k / P`` (cycles of
the right leg, 0 = right heel contact), the right side's hip, knee and shoulder angles (deg) and
their slopes in phase (deg per cycle), and the planner's stride frequency (Hz) on its own speed
grid. The shoulder column is the planner's right shoulder (with the table's shoulder rule and
factor; `gaitdata.trajectory.arm`). Interpolation (what `GaitController` does and the C function
below repeats): cubic Hermite in phase between two phase nodes (through their values and slopes),
linear in speed between two speed nodes; the left side is the right side at phase + 0.5; the
stride frequency is linear between its nodes, and the phase is its integral over time.

- CSV: ``OUT`` holds one row per (speed, phase) node (``speed_mps, phase, hip_deg, knee_deg,
  hip_slope_dpc, knee_slope_dpc, shoulder_deg, shoulder_slope_dpc``) and ``OUT.stride.csv`` the
  stride table (``speed_mps, stride_frequency_hz``), written together; both begin with ``#``
  comment lines of metadata (``pandas.read_csv(path, comment="#")``).
- JSON: one document, the metadata and both tables.
- C (C files 2.0.0): ``NAME.c`` with the arrays (``const float``, defined once) and the reference
  functions `REFERENCE_C` (``gd_angles_deg``, ``gd_stride_frequency_hz``; any input taken: a NaN
  or infinite phase is read as 0, a NaN speed as 0), and ``NAME.h`` declaring them, written
  together; metadata in their first comment. (1.x wrote one header of ``static const`` arrays
  and ``static inline`` functions: two copies of the data in two translation units, and an
  out-of-bounds read for a NaN phase.)

The metadata records the gaitdata version, the coefficient file (``values_version``,
``content_sha256``, ``values_note``), every option, the plan, the units and the interpolation
rule, and the table's largest deviation from the planner (`max_error_deg`).
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from .._atomic import atomic_pair
from .._checks import check_choice
from .._version import __version__
from ..controller import TABLE_JOINTS, LookupTable
from ..controller.compact import CompactTable
from ..controller.feedforward import FEED_FORWARD_RULE
from ..errors import InputValueError
from ..trajectory import plan_angles
from ..trajectory.writer import check_csv_path, format_rows, header_lines
from .c_source import comment_block, float_array, guard_name
from .compact import export_metadata, write_c_pair, write_compact, write_json_document

__all__ = ["TABLE_FORMATS", "INTERPOLATION", "REFERENCE_C", "C_FORMAT_VERSION", "table_metadata", "table_document",
           "c_header", "c_source", "write_table", "max_error_deg", "check_points", "stride_path"]

TABLE_FORMATS = ("csv", "json", "c")
_FORMAT_ID = "gaitdata-lookup-table"
#: 1.1.0: the shoulder column (the planner's shoulder; it was shoulder factor x opposite hip).
_FORMAT_VERSION = "1.1.0"
#: The interpolation rule, as every format states it.
INTERPOLATION = (
    "angle(speed, phase): u = frac(phase) * P, j = floor(u), t = u - j, h = 1/P; at each of the two speed "
    "nodes i, i+1 around the speed: cubic Hermite H(t) = (2t^3 - 3t^2 + 1) y[j] + (t^3 - 2t^2 + t) h s[j] "
    "+ (-2t^3 + 3t^2) y[j+1] + (t^3 - t^2) h s[j+1] (j+1 taken modulo P); then linear in speed. Left side "
    "(hip, knee, shoulder): the right side at phase + 0.5. Stride frequency: "
    "linear between its nodes; phase = integral of the stride frequency over time. Speeds outside the "
    "table are clipped to it."
)
#: The C files (both tables): 2.0.0 writes a .c (the numbers, defined once, and the functions) and a
#: .h (declarations) instead of one header of ``static const`` arrays and ``static inline`` functions
#: (1.x); the reference functions take any input (NaN or infinite phase: 0; NaN speed: 0).
C_FORMAT_VERSION = "2.0.0"
#: The reference C functions of the accurate table (in its .c file, after the arrays); about 35 lines.
REFERENCE_C = r"""
/* Reference interpolation of the table above (the rule in the first comment). Any input is taken:
   a NaN speed is read as 0, speeds outside the table are clipped to it, a NaN or infinite phase is 0. */
static int gd_locate(const float *x, int n, double v, double *w) {
    int lo = 0, hi = n - 1;
    if (!(v > (double)x[0])) { *w = 0.0; return 0; }          /* NaN too */
    if (v >= (double)x[n - 1]) { *w = 1.0; return n - 2; }
    while (hi - lo > 1) { int mid = (lo + hi) / 2; if ((double)x[mid] <= v) lo = mid; else hi = mid; }
    *w = (v - (double)x[lo]) / ((double)x[lo + 1] - (double)x[lo]);
    return lo;
}
static double gd_hermite(const float *y, const float *s, int j, double t) {
    int k = (j + 1) % GD_PHASE_POINTS;
    double h = 1.0 / GD_PHASE_POINTS, t2 = t * t, t3 = t2 * t;
    return (2 * t3 - 3 * t2 + 1) * (double)y[j] + (t3 - 2 * t2 + t) * h * (double)s[j]
         + (-2 * t3 + 3 * t2) * (double)y[k] + (t3 - t2) * h * (double)s[k];
}
static double gd_joint(const float y[][GD_PHASE_POINTS], const float s[][GD_PHASE_POINTS],
                       int i, double w, double phase) {   /* phase in [0, 2) */
    double u = (phase - floor(phase)) * GD_PHASE_POINTS, a, b;
    int j = (int)u;
    if (j >= GD_PHASE_POINTS) j = GD_PHASE_POINTS - 1;
    a = gd_hermite(y[i], s[i], j, u - j);
    b = gd_hermite(y[i + 1], s[i + 1], j, u - j);
    return a + w * (b - a);
}
double gd_stride_frequency_hz(double speed_mps) {
    double w; int i = gd_locate(GD_STRIDE_SPEED_MPS, GD_STRIDE_NODES, speed_mps, &w);
    return (double)GD_STRIDE_HZ[i] + w * ((double)GD_STRIDE_HZ[i + 1] - (double)GD_STRIDE_HZ[i]);
}
void gd_angles_deg(double speed_mps, double phase, double out[6]) {
    double w; int i = gd_locate(GD_SPEED_MPS, GD_SPEED_NODES, speed_mps, &w);
    phase = isfinite(phase) ? phase - floor(phase) : 0.0;
    out[0] = gd_joint(GD_HIP_DEG, GD_HIP_SLOPE_DPC, i, w, phase + 0.5);
    out[1] = gd_joint(GD_HIP_DEG, GD_HIP_SLOPE_DPC, i, w, phase);
    out[2] = gd_joint(GD_KNEE_DEG, GD_KNEE_SLOPE_DPC, i, w, phase + 0.5);
    out[3] = gd_joint(GD_KNEE_DEG, GD_KNEE_SLOPE_DPC, i, w, phase);
    out[4] = gd_joint(GD_SHOULDER_DEG, GD_SHOULDER_SLOPE_DPC, i, w, phase + 0.5);
    out[5] = gd_joint(GD_SHOULDER_DEG, GD_SHOULDER_SLOPE_DPC, i, w, phase);
}
"""
#: What the accurate table's .h declares after its sizes.
_ACCURATE_DECLARATIONS = """
extern const double GD_SHOULDER_FACTOR;
extern const float GD_SPEED_MPS[GD_SPEED_NODES];
extern const float GD_HIP_DEG[GD_SPEED_NODES][GD_PHASE_POINTS], GD_HIP_SLOPE_DPC[GD_SPEED_NODES][GD_PHASE_POINTS];
extern const float GD_KNEE_DEG[GD_SPEED_NODES][GD_PHASE_POINTS], GD_KNEE_SLOPE_DPC[GD_SPEED_NODES][GD_PHASE_POINTS];
extern const float GD_SHOULDER_DEG[GD_SPEED_NODES][GD_PHASE_POINTS];
extern const float GD_SHOULDER_SLOPE_DPC[GD_SPEED_NODES][GD_PHASE_POINTS];
extern const float GD_STRIDE_SPEED_MPS[GD_STRIDE_NODES], GD_STRIDE_HZ[GD_STRIDE_NODES];

/* Setpoints (deg) at a speed (m/s; clipped to the table, NaN read as 0) and right-leg phase (cycles;
   NaN or infinite read as 0): out[0..5] = hip_left, hip_right, knee_left, knee_right, shoulder_left,
   shoulder_right. */
void gd_angles_deg(double speed_mps, double phase, double out[6]);
/* Stride frequency (Hz) at a speed (m/s): integrate it over time for the phase. */
double gd_stride_frequency_hz(double speed_mps);
"""
_CSV_COLUMNS = ("speed_mps", "phase", "hip_deg", "knee_deg", "hip_slope_dpc", "knee_slope_dpc", "shoulder_deg",
                "shoulder_slope_dpc")
_STRIDE_COLUMNS = ("speed_mps", "stride_frequency_hz")
_OPTIONS = ("population", "gait", "model_set", "height_cm", "leg_length_option_m", "leg_length_m",
            "shoulder_factor", "shoulder", "phase_points", "tolerance_deg", "top_speed_mps", "extrapolate", "method")


def max_error_deg(table: LookupTable) -> float:
    """Largest deviation (deg) of the table's interpolation from the planner it samples.

    Checked at the middle of every phase interval at every speed node and at the middle of every
    speed interval, for every joint. The table is read as `GaitController.angles_at` reads it
    (`TableReader.angles`), at all points at once (`LookupTable.angles_of`, the same bits).
    """
    if table.plan is None:
        raise InputValueError("this lookup table carries no plan to check it against; build it with build_table")
    grid_speed, grid_phase, exact = check_points(table)
    values = table.angles_of(np.clip(grid_speed, 0.0, table.top_speed_mps), grid_phase)   # angles_at's clip
    names = [f"{j}_{side}_deg" for j in TABLE_JOINTS for side in ("left", "right")]    # angles_of's columns
    return float(max(np.abs(values[:, k] - exact[name]).max() for k, name in enumerate(names)))


def check_points(table: LookupTable) -> tuple[np.ndarray, np.ndarray, dict]:
    """Where `max_error_deg` checks a table: speeds (m/s), phases (cycles) and the planner's angles there (deg).

    The middle of every phase interval at every speed node and at the middle of every speed interval.
    """
    points = table.phase_points
    phases = (np.arange(points) + 0.5) / points
    nodes = table.speeds_mps
    speeds = np.concatenate([nodes, 0.5 * (nodes[1:] + nodes[:-1])])
    grid_speed, grid_phase = np.repeat(speeds, points), np.tile(phases, speeds.size)
    exact = plan_angles(table.plan, grid_phase, grid_speed, shoulder_factor=table.shoulder_factor,
                        shoulder=table.shoulder)
    return grid_speed, grid_phase, exact


def table_metadata(table: LookupTable, *, options: dict | None = None, error_deg: float | None = None) -> dict:
    """What made the table and how to read it (JSON-ready; no arrays; the layout of `export_metadata`)."""
    body = {
        "interpolation": INTERPOLATION,
        "feed_forward": FEED_FORWARD_RULE + " Here dA/dphase is the cubic's (from the values and slopes), dA/dspeed "
                        "the linear interpolation's (a step at each node: d2A/dspeed2 is the step to the nearer "
                        "neighbouring interval over the distance between the intervals' middles).",
        "speed_nodes": int(table.speeds_mps.size), "phase_points": int(table.phase_points),
        "stride_nodes": int(table.stride_speeds_mps.size),
        "max_error_deg": None if error_deg is None else float(error_deg),
        "max_error_checked": "against the planner (plan_angles) at the middle of every phase interval at every "
                             "speed node and at every speed-interval middle",
    }
    return export_metadata(table.info, identity=(_FORMAT_ID, _FORMAT_VERSION), table_keys=_OPTIONS,
                           units={"slope": "deg per cycle"}, body=body, options=options)


def table_document(table: LookupTable, metadata: dict) -> dict:
    """The JSON document: the metadata and the tables (nested lists, speed-major)."""
    def rounded(values):
        return np.round(np.asarray(values, dtype=float), 9).tolist()

    return dict(metadata, speeds_mps=rounded(table.speeds_mps),
                **{f"{j}_deg": rounded(table.angles_deg[j]) for j in TABLE_JOINTS},
                **{f"{j}_slope_dpc": rounded(table.slopes_dpc[j]) for j in TABLE_JOINTS},
                stride={"speeds_mps": rounded(table.stride_speeds_mps),
                        "frequency_hz": rounded(table.stride_frequency_hz)})


def _c_comment(metadata: dict) -> str:
    return comment_block([
        "gaitdata lookup table for a mannequin controller. Generated; do not edit.",
        f"values_version {metadata['coefficients']['values_version']}, content_sha256 "
        f"{metadata['coefficients']['content_sha256']}, gaitdata {__version__}",
        "Units: speed m/s, phase cycles of the right leg (0 = right heel contact), angles deg",
        "(hip = thigh to the vertical, knee flexion, shoulder = upper arm to the vertical; flexion /",
        "forward positive), slopes deg per cycle, Hz. GD_SHOULDER_FACTOR: the factor the shoulder",
        "arrays were sampled with (for the record; gd_angles_deg does not use it).",
        f"Largest error against the planner: {metadata.get('max_error_deg')} deg.",
    ], dict(metadata, c_format_version=C_FORMAT_VERSION))


def c_header(table: LookupTable, metadata: dict, *, stem: str = "table") -> str:
    """The accurate table's ``.h``: a comment with the metadata, sizes, ``extern`` declarations, the functions.

    The numbers are defined once, in `c_source`'s ``.c`` file (C files 2.0.0; 1.x had them in the header).
    """
    guard = guard_name(stem)
    return "".join([
        _c_comment(metadata), f"#ifndef {guard}\n#define {guard}\n\n",
        f"#define GD_SPEED_NODES {table.speeds_mps.size}\n#define GD_PHASE_POINTS {table.phase_points}\n"
        f"#define GD_STRIDE_NODES {table.stride_speeds_mps.size}\n",
        _ACCURATE_DECLARATIONS, f"\n#endif /* {guard} */\n"])


def c_source(table: LookupTable, metadata: dict, *, header_name: str = "table.h") -> str:
    """The accurate table's ``.c``: the arrays (``const float``, defined once) and `REFERENCE_C`."""
    arrays = [float_array("GD_SPEED_MPS[GD_SPEED_NODES]", table.speeds_mps)]
    arrays += [float_array(f"GD_{j.upper()}_DEG[GD_SPEED_NODES][GD_PHASE_POINTS]", table.angles_deg[j])
               for j in TABLE_JOINTS]
    arrays += [float_array(f"GD_{j.upper()}_SLOPE_DPC[GD_SPEED_NODES][GD_PHASE_POINTS]", table.slopes_dpc[j])
               for j in TABLE_JOINTS]
    arrays += [float_array("GD_STRIDE_SPEED_MPS[GD_STRIDE_NODES]", table.stride_speeds_mps),
               float_array("GD_STRIDE_HZ[GD_STRIDE_NODES]", table.stride_frequency_hz)]
    return "".join([_c_comment(metadata), f'#include <math.h>\n#include "{header_name}"\n\n',
                    f"const double GD_SHOULDER_FACTOR = {table.shoulder_factor!r};\n", *arrays, REFERENCE_C])


def stride_path(path) -> Path:
    """Where the CSV format writes the stride table beside ``path``: ``<stem>.stride.csv``."""
    return Path(path).with_suffix(".stride.csv")


def write_table(table, path, fmt: str, *, options: dict | None = None) -> list[Path]:
    """Write a `LookupTable` or `CompactTable` as ``fmt`` (`TABLE_FORMATS`) to ``path`` atomically; return the paths.

    The CSV format of a `LookupTable` writes ``path`` and `stride_path` together (both or neither);
    the C format writes ``NAME.c`` and ``NAME.h`` together for ``path`` ``NAME.c``, ``NAME.h`` or
    ``NAME`` (`c_pair_paths`): a `CompactTable` with the C controller, a `LookupTable` with its
    reference functions.
    """
    check_choice("format", fmt, TABLE_FORMATS)
    path = check_csv_path(path, label="output path")
    if isinstance(table, CompactTable):
        from .c_controller import c_files  # the controller's C is generated only when asked for

        return write_compact(table, path, fmt, options=options, c_text=c_files)
    metadata = table_metadata(table, options=options, error_deg=max_error_deg(table))
    if fmt == "json":
        return write_json_document(path, table_document(table, metadata))
    if fmt == "c":
        return write_c_pair(path, lambda header_name, stem: (c_source(table, metadata, header_name=header_name),
                                                             c_header(table, metadata, stem=stem)))
    side = stride_path(path)
    with atomic_pair(path, side, "wb") as (angles, stride):
        angles.write(_csv_angles(table, metadata).encode("utf-8"))
        stride.write(_csv_stride(table, metadata).encode("utf-8"))
    return [path, side]


def _csv_angles(table: LookupTable, metadata: dict) -> str:
    points = table.phase_points
    speeds = np.repeat(table.speeds_mps, points)
    phases = np.tile(np.arange(points) / points, table.speeds_mps.size)
    # the columns of format 1.0.0 first (hip, knee; their slopes), then the shoulder's
    rows = np.column_stack([speeds, phases] + [table.angles_deg[j].ravel() for j in ("hip", "knee")]
                           + [table.slopes_dpc[j].ravel() for j in ("hip", "knee")]
                           + [table.angles_deg["shoulder"].ravel(), table.slopes_dpc["shoulder"].ravel()])
    return _csv(metadata, _CSV_COLUMNS, rows, "%.9g")


def _csv_stride(table: LookupTable, metadata: dict) -> str:
    rows = np.column_stack([table.stride_speeds_mps, table.stride_frequency_hz])
    return _csv(metadata, _STRIDE_COLUMNS, rows, "%.9g")


def _csv(metadata: dict, columns, rows: np.ndarray, number: str) -> str:
    out = io.StringIO()
    out.write(header_lines(dict(metadata, columns=list(columns)), title="gaitdata lookup table"))
    out.write(",".join(columns) + "\n")
    out.write(format_rows(",".join([number] * len(columns)) + "\n", rows))
    return out.getvalue()
