"""The C files of the tables: they fit, compile clean, read what Python reads, and take any input."""

from __future__ import annotations

import re
import subprocess

import numpy as np
import pytest

from gaitdata.controller import build_table
from gaitdata.exports import write_table
from gaitdata.exports.c_table import TABLE_FUNCTIONS
from gaitdata.exports.c_table import c_files as table_files
from gaitdata.exports.compact import compact_metadata
from gaitdata.trajectory import JOINT_RANGE_DEG

#: The issue's flash budget for the default table, bytes (`size` text + data of an -Os object).
FLASH_BUDGET = 16 * 1024

READ_MAIN = r"""
#include <stdio.h>
#include "gait.h"
int main(void) {
    double v, p;
    while (scanf("%lf %lf", &v, &p) == 2) {
        gd_real out[GD_JOINTS], low[GD_JOINTS], high[GD_JOINTS];
        int k;
        gd_table_angles((gd_real)v, (gd_real)p, out);
        gd_table_envelope((gd_real)v, low, high);
        for (k = 0; k < GD_JOINTS; ++k) printf("%.17g ", (double)out[k]);
        for (k = 0; k < GD_JOINTS; ++k) printf("%.17g %.17g ", (double)low[k], (double)high[k]);
        printf("%.17g %.17g\n", (double)gd_table_stride_frequency_hz((gd_real)v),
               (double)gd_table_stride_length_m((gd_real)v));
    }
    return 0;
}
"""

#: Feeds every entry point every hostile value (and pairs of them); prints what came out.
HOSTILE_MAIN = r"""
#include <float.h>
#include <math.h>
#include <stdio.h>
#include "gait.h"
static void show(const char *what, double value) { printf("%s %.17g\n", what, value); }
int main(void) {
    const double values[] = {0.0, -0.0, 1.0, -1.0, 0.5, 1e-310, -1e-310, 4.9e-324, DBL_MIN, FLT_MIN, 1e-45,
                             1e30, -1e30, 1e38, 3.4e38, 1e300, -1e300, DBL_MAX, -DBL_MAX, HUGE_VAL, -HUGE_VAL,
                             NAN, -NAN, 0.999999999, 1.0 - DBL_EPSILON, -DBL_EPSILON, 2.0, 123456.789, -7.25};
    const int n = (int)(sizeof values / sizeof values[0]);
    int a, b, k;
    for (a = 0; a < n; ++a) {
        for (b = 0; b < n; ++b) {
            gd_real out[GD_JOINTS], low[GD_JOINTS], high[GD_JOINTS];
            double d_out[6];
            gd_real v = (gd_real)(values[a] > 1e30 ? 1e30 : (values[a] < -1e30 ? -1e30 : values[a]));
            gd_real p = (gd_real)(values[b] > 1e30 ? 1e30 : (values[b] < -1e30 ? -1e30 : values[b]));
            if (isnan(values[a])) v = (gd_real)NAN;
            if (isnan(values[b])) p = (gd_real)NAN;
            if (isinf(values[a])) v = (gd_real)values[a];
            if (isinf(values[b])) p = (gd_real)values[b];
            gd_table_angles(v, p, out);
            gd_angles_deg(values[a], values[b], d_out);
            for (k = 0; k < GD_JOINTS; ++k) { show("angle", (double)out[k]); show("angle", d_out[k]); }
            if (b == 0) {
                gd_table_envelope(v, low, high);
                for (k = 0; k < GD_JOINTS; ++k) { show("low", (double)low[k]); show("high", (double)high[k]); }
                show("stride", (double)gd_table_stride_frequency_hz(v));
                show("stride", gd_stride_frequency_hz(values[a]));
                show("length", (double)gd_table_stride_length_m(v));
            }
        }
    }
    show("top", (double)gd_table_top_speed_mps());
    /* the controller's entry points: every hostile value as a configuration field, a reset, a tick's dt,
       speed and distance, a stop time, a stand time */
    for (a = 0; a < n; ++a) {
        static gd_controller c;
        gd_config config;
        gd_setpoints s;
        gd_real x = (gd_real)(values[a] > 1e30 ? 1e30 : (values[a] < -1e30 ? -1e30 : values[a]));
        gd_real *fields[] = {&config.speed_filter_hz, &config.max_velocity_dps[1], &config.max_accel_dps2[2],
                             &config.emergency_velocity_dps[3], &config.emergency_accel_dps2[4],
                             &config.start_drift_mps, &config.start_distance_m, &config.clean_start_distance_m,
                             &config.quiet_s, &config.stop_drift_mps, &config.stop_distance_m, &config.zero_dwell_s};
        int f;
        if (isnan(values[a])) x = (gd_real)NAN;
        if (isinf(values[a])) x = (gd_real)values[a];
        for (f = 0; f < (int)(sizeof fields / sizeof fields[0]); ++f) {
            gd_default_config(&config);
            *fields[f] = x;
            show("init", (double)(gd_init(&c, &config, x) != GD_OK ? 1 : 0));
        }
        gd_default_config(&config);
        for (k = 0; k < GD_JOINTS; ++k) {
            config.max_velocity_dps[k] = (gd_real)400;
            config.max_accel_dps2[k] = (gd_real)8000;
        }
        if (gd_init(&c, &config, (gd_real)0.25) != GD_OK) return 1;
        for (b = 0; b < 400; ++b) gd_update_speed(&c, (gd_real)0.001, (gd_real)1.4 * (gd_real)b / (gd_real)400, &s);
        for (b = 0; b < n; ++b) {
            gd_real y = (gd_real)(values[b] > 1e30 ? 1e30 : (values[b] < -1e30 ? -1e30 : values[b]));
            if (isnan(values[b])) y = (gd_real)NAN;
            if (isinf(values[b])) y = (gd_real)values[b];
            gd_update_speed(&c, x, y, &s);
            for (k = 0; k < GD_JOINTS; ++k) show("angle", (double)s.angles_deg[k]);
            gd_reset(&c, y, x);
            gd_update_distance(&c, (gd_real)0.001, y, &s);
            gd_update_distance(&c, x, y, &s);
            for (k = 0; k < GD_JOINTS; ++k) show("angle", (double)s.angles_deg[k]);
            gd_reset(&c, (gd_real)1.2, (gd_real)NAN);
            gd_update_speed(&c, (gd_real)0.001, (gd_real)1.2, &s);
            show("stop", (double)(gd_stop(&c, y) > 0 ? 1 : 0));
            gd_update(&c, x, &s);
            gd_update(&c, (gd_real)0.001, &s);
            for (k = 0; k < GD_JOINTS; ++k) show("angle", (double)s.angles_deg[k]);
            show("stand", (double)(gd_emergency_stop(&c, b % 3, y) >= 0 ? 1 : 0));
            gd_update(&c, x, &s);
            gd_update_speed(&c, (gd_real)0.001, y, &s);
            for (k = 0; k < GD_JOINTS; ++k) show("angle", (double)s.angles_deg[k]);
            gd_setpoints_now(&c, &s);
            show("speed", (double)s.speed_mps);
            show("fraction", (double)s.phase_fraction);
            gd_reset(&c, (gd_real)0.0, (gd_real)0.25);
        }
    }
    return 0;
}
"""

#: The accurate table's reference functions with the same hostile values (double API only).
HOSTILE_ACCURATE_MAIN = r"""
#include <float.h>
#include <math.h>
#include <stdio.h>
#include "gait.h"
int main(void) {
    const double values[] = {0.0, -0.0, 1.0, -1.0, 0.5, 1e-310, 4.9e-324, DBL_MIN, 1e30, -1e30, 1e300, -1e300,
                             DBL_MAX, -DBL_MAX, HUGE_VAL, -HUGE_VAL, NAN, -NAN, 0.999999999, 1.0 - DBL_EPSILON,
                             -DBL_EPSILON, 2.0, 123456.789};
    const int n = (int)(sizeof values / sizeof values[0]);
    int a, b, k;
    for (a = 0; a < n; ++a) {
        for (b = 0; b < n; ++b) {
            double out[6];
            gd_angles_deg(values[a], values[b], out);
            for (k = 0; k < 6; ++k) printf("angle %.17g\n", out[k]);
        }
        printf("stride %.17g\n", gd_stride_frequency_hz(values[a]));
    }
    return 0;
}
"""

SANITIZE = ("-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-fno-omit-frame-pointer", "-g")


def _pair(table, directory, name="gait"):
    source, header = write_table(table, directory / f"{name}.c", "c")
    return source, header


def _size(cc, table, directory, *, double):
    """Flash of the table alone (its numbers and reads, without the controller): an -Os object's text + data."""
    source, header = table_files(table, compact_metadata(table), "gait.h", "gait")
    (directory / "table.c").write_text(source.replace('#include "gait.h"', '#include "table.h"'))
    (directory / "table.h").write_text(header)
    return cc.object_size(directory / "table.c", directory / ("table64.o" if double else "table32.o"), double=double)


@pytest.mark.parametrize("which", ["compact_adult", "compact_child"])
def test_default_c_table_fits_16_kb_of_flash_and_says_its_error_and_size(cc, which, request, tmp_path):
    """`size` of the table's -Os object, float and double, is <= 16 KB; the files state the error and data size."""
    table = request.getfixturevalue(which)
    for double in (False, True):
        assert _size(cc, table, tmp_path, double=double) <= FLASH_BUDGET
    source, _ = _pair(table, tmp_path)
    whole = cc.object_size(source, tmp_path / "gait.o")
    assert FLASH_BUDGET < whole < 2 * FLASH_BUDGET       # the controller's code comes on top (about 9 KB on x86-64)
    text = (tmp_path / "gait.c").read_text()
    head = text[:text.index("*/")]
    error = float(re.search(r"Largest error against the planner: ([0-9.]+) deg", head).group(1))
    assert error == pytest.approx(table.info["max_error_deg"], abs=1e-4) and error <= 0.1
    assert f"Table data: {table.data_bytes} bytes" in head
    header = (tmp_path / "gait.h").read_text()
    assert header[header.index("*/"):].count("\n") < 160       # a small header (after its comment)


def test_the_1_80_m_adult_s_c_table_with_the_feed_forward_fits_16_kb(cc, compact_adult_180cm, tmp_path):
    """The largest default table, the 1.80 m adult's (64 speed nodes), fits 16 KB of flash, float and double.

    With its envelope as float32 it was 16,698 / 16,790 B (314 B over); as int16 counts of 1/128 deg 15,957 / 16,053.
    """
    table = compact_adult_180cm
    assert table.speeds_mps.size >= 60 and table.info["max_error_deg"] <= 0.06
    for double in (False, True):
        assert _size(cc, table, tmp_path, double=double) <= FLASH_BUDGET


@pytest.mark.parametrize("double, tolerance", [(True, 1e-9), (False, 1e-3)])
def test_c_table_reads_what_python_reads(cc, compact_adult, tmp_path, double, tolerance):
    """Angles, envelope, stride frequency and length from C equal the Python reader's (1e-9 / 1e-3 deg)."""
    table = compact_adult
    source, _ = _pair(table, tmp_path)
    (tmp_path / "main.c").write_text(READ_MAIN)
    program = cc.build([source, tmp_path / "main.c"], tmp_path / "read", double=double)
    rng = np.random.default_rng(7)
    speeds = np.concatenate([rng.uniform(0.0, table.top_speed_mps, 2500), table.speeds_mps,
                             [0.0, 1e-7, table.lowest_speed_mps, table.top_speed_mps]])
    phases = rng.uniform(-3.0, 3.0, speeds.size)
    lines = "".join(f"{v!r} {p!r}\n" for v, p in zip(speeds.tolist(), phases.tolist()))
    from_c = np.loadtxt(cc.run(program, lines).splitlines(), ndmin=2)
    reader = table.reader()
    expected = []
    for v, p in zip(speeds.tolist(), phases.tolist()):
        v32 = float(np.float32(v)) if not double else v
        p32 = float(np.float32(p)) if not double else p
        low, high = reader.envelope_deg(v32)
        expected.append(reader.angles(v32, p32) + [x for pair in zip(low, high) for x in pair]
                        + [reader.stride_frequency_hz(v32), reader.stride_length_m(v32)])
    expected = np.array(expected)
    assert np.abs(from_c[:, :6] - expected[:, :6]).max() <= tolerance
    np.testing.assert_array_equal(from_c[:, 6:18], expected[:, 6:18])        # the stored envelope, as stored
    np.testing.assert_allclose(from_c[:, 18:], expected[:, 18:], rtol=1e-12 if double else 1e-5, atol=1e-12)


def test_c_files_compile_clean_and_define_the_data_once(cc, compact_adult, tmp_path):
    """Two translation units include the header: strict flags, one link, one copy of every array."""
    source, header = _pair(compact_adult, tmp_path)
    (tmp_path / "one.c").write_text('#include "gait.h"\nint one(void) { return GD_SPEED_NODES; }\n')
    (tmp_path / "main.c").write_text('#include <stdio.h>\n#include "gait.h"\nint one(void);\n'
                                     'int main(void) { printf("%d %d\\n", one(), (int)gd_speed_mps[0]); return 0; }\n')
    for double in (False, True):
        program = cc.build([source, tmp_path / "one.c", tmp_path / "main.c"], tmp_path / "two", double=double)
        assert cc.run(program).split() == [str(compact_adult.speeds_mps.size), "0"]
    symbols = subprocess.run(["nm", str(program)], capture_output=True, text=True, check=True).stdout
    for name in ("gd_hip_code", "gd_knee_code", "gd_shoulder_code", "gd_speed_mps"):
        assert len(re.findall(rf" [RrDd] {name}$", symbols, flags=re.M)) == 1, name
    text = header.read_text()
    assert "static const" not in text and "extern const int16_t gd_knee_code" in text
    for function in TABLE_FUNCTIONS:
        assert re.search(rf"\b{function}\(", text), function


def test_accurate_c_files_define_the_data_once_and_compile_clean(cc, model, tmp_path):
    """The accurate table's .c/.h pair: strict flags (no -Wfloat-conversion warning), one copy in two units."""
    table = build_table(model, population="child", phase_points=16, tolerance_deg=0.5)
    source, header = write_table(table, tmp_path / "gait.h", "c")
    assert (source.name, header.name) == ("gait.c", "gait.h")
    (tmp_path / "one.c").write_text('#include "gait.h"\nint one(void) { return GD_SPEED_NODES; }\n')
    (tmp_path / "main.c").write_text('#include <stdio.h>\n#include "gait.h"\nint one(void);\nint main(void) {\n'
                                     '  double out[6]; gd_angles_deg(1.0, 0.25, out);\n'
                                     '  printf("%d %.9g\\n", one(), out[3]); return 0; }\n')
    program = cc.build([source, tmp_path / "one.c", tmp_path / "main.c"], tmp_path / "two")
    nodes, knee = cc.run(program).split()
    assert int(nodes) == table.speeds_mps.size
    assert float(knee) == pytest.approx(table.reader().angles(1.0, 0.25)[3], abs=1e-3)
    symbols = subprocess.run(["nm", str(program)], capture_output=True, text=True, check=True).stdout
    assert len(re.findall(r" [RrDd] GD_KNEE_DEG$", symbols, flags=re.M)) == 1


def _check_hostile_output(text: str) -> dict:
    """Every printed number finite, angles in the joints' range, strides >= 0; the counts per kind."""
    counts = {}
    lows = min(lo for lo, _ in JOINT_RANGE_DEG.values())
    highs = max(hi for _, hi in JOINT_RANGE_DEG.values())
    for line in text.splitlines():
        kind, value = line.split()
        number = float(value)
        assert np.isfinite(number), line
        if kind in ("angle", "low", "high"):
            assert lows <= number <= highs, line
        elif kind in ("stride", "length", "top", "speed"):
            assert 0.0 <= number <= 10.0, line
        elif kind in ("fraction", "init", "stop", "stand"):
            assert 0.0 <= number <= 1.0, line
        counts[kind] = counts.get(kind, 0) + 1
    return counts


@pytest.mark.parametrize("double", [False, True])
def test_every_c_entry_point_takes_hostile_input_under_sanitizers(cc, compact_child, tmp_path, double):
    """NaN, +-inf, huge, negative, denormal values into every C entry point (table and controller) under ASan/UBSan.

    No sanitizer report; every output finite, angles inside the joints' range.
    """
    source, _ = _pair(compact_child, tmp_path)
    (tmp_path / "hostile.c").write_text(HOSTILE_MAIN)
    program = cc.build([source, tmp_path / "hostile.c"], tmp_path / "hostile", double=double, optimise="-O1",
                       extra=SANITIZE)
    counts = _check_hostile_output(cc.run(program))
    assert counts["angle"] == 29 * 29 * 12 + 29 * 29 * 24 and counts["stride"] == 2 * 29 and counts["top"] == 1
    assert counts["init"] == 29 * 12 and counts["stop"] == counts["stand"] == 29 * 29


def test_accurate_c_functions_take_hostile_input_under_sanitizers(cc, model, tmp_path):
    """The accurate table's gd_angles_deg and gd_stride_frequency_hz: a NaN or infinite phase reads in bounds."""
    table = build_table(model, population="adult", phase_points=16, tolerance_deg=0.5)
    source, _ = write_table(table, tmp_path / "gait.c", "c")
    (tmp_path / "hostile.c").write_text(HOSTILE_ACCURATE_MAIN)
    program = cc.build([source, tmp_path / "hostile.c"], tmp_path / "hostile", optimise="-O2", extra=SANITIZE)
    counts = _check_hostile_output(cc.run(program))
    assert counts["angle"] == 23 * 23 * 6


def test_c_export_is_deterministic(compact_adult, tmp_path):
    """The same table written twice gives byte-identical .c and .h files."""
    first = [p.read_bytes() for p in write_table(compact_adult, tmp_path / "a.c", "c")]
    second = [p.read_bytes() for p in write_table(compact_adult, tmp_path / "a.c", "c")]
    assert first == second and len(first) == 2
    assert b"static const float gd_hip" not in first[0]


def test_compact_json_and_csv_hold_the_stored_numbers(compact_adult, tmp_path):
    """JSON codes x scales and the CSV's coefficient columns are the table's coefficients, exactly."""
    import json

    write_table(compact_adult, tmp_path / "t.json", "json")
    document = json.loads((tmp_path / "t.json").read_text())
    assert document["format"] == "gaitdata-compact-table" and document["max_error_deg"] <= 0.1
    for joint in ("hip", "knee", "shoulder"):
        block = document["joints"][joint]
        values = np.asarray(block["codes"], dtype=float) * np.asarray(block["scales_deg"])
        np.testing.assert_array_equal(values, compact_adult.coefficients(joint))
    write_table(compact_adult, tmp_path / "t.csv", "csv")
    lines = [line for line in (tmp_path / "t.csv").read_text().splitlines() if not line.startswith("#")]
    names = lines[0].split(",")
    rows = np.loadtxt(lines[1:], delimiter=",", ndmin=2)
    assert names[:3] == ["speed_mps", "stride_frequency_hz", "hip_a0_deg"] and "knee_b16_deg" in names
    np.testing.assert_array_equal(rows[:, names.index("knee_a3_deg")], compact_adult.coefficients("knee")[:, 5])
    np.testing.assert_array_equal(rows[:, 0], compact_adult.speeds_mps)
