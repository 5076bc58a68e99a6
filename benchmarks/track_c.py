"""The C rows of the track benchmark: the compact table's size and error, the C controller's state and update time.

Run: ``.venv/bin/python benchmarks/track_c.py [--ticks N] [--fuzz N]`` from the repository root
(``benchmarks/track.py`` prints the same rows through `c_rows`).

For the 1.80 m adult and the 1.154 m child (the presets' mannequins), at 5 and 8 km/h:

1. the compact table's largest error against the planner (deg; target <= 0.1) and its data
   (bytes), as `build_compact_table` measures them;
2. flash: ``size`` (text + data) of ``gcc -Os`` objects of the table alone (target <= 16 KB) and
   of the whole controller, float and double builds;
3. the state: ``sizeof(gd_controller)`` (target <= 1 KB);
4. the C update time at ``-O2`` on this machine: ns per ``gd_update_speed`` over N ticks of a
   measured speed at 5 or 8 km/h with 0.02 m/s noise, float and double (printed, never asserted;
   the machine is shared);
5. with ``--fuzz N``: the loop fuzz of the tests (``tests/runtime/exports/c/fuzz.c``) with N
   inputs under ``-fsanitize=address,undefined``, both builds.
"""

from __future__ import annotations

import argparse
import platform
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from gaitdata import GaitModel  # noqa: E402
from gaitdata.controller import build_compact_table  # noqa: E402
from gaitdata.exports import write_table  # noqa: E402
from gaitdata.exports.c_source import C_FLAGS  # noqa: E402
from gaitdata.exports.c_table import c_files as table_files  # noqa: E402
from gaitdata.exports.compact import compact_metadata  # noqa: E402
from gaitdata.trajectory import JOINT_RANGE_DEG  # noqa: E402
from gaitdata.trajectory.output import JOINTS  # noqa: E402

MANNEQUINS = (("adult", 180.0), ("child", 115.4))
SPEEDS_KMH = (5.0, 8.0)
FLASH_TARGET = 16 * 1024
STATE_TARGET = 1024
ERROR_TARGET_DEG = 0.1

BENCH_C = r"""
#define _POSIX_C_SOURCE 199309L   /* clock_gettime under -std=c99 */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "gait.h"
int main(int argc, char **argv) {
    static gd_controller c;
    gd_config config;
    gd_setpoints s;
    long ticks = argc > 1 ? atol(argv[1]) : 200000, k;
    double speed = argc > 2 ? atof(argv[2]) : 1.39, sum = 0.0, seconds;
    unsigned long long state = 12345;
    struct timespec t0, t1;
    gd_default_config(&config);
    gd_init(&c, &config, (gd_real)0.0);
    for (k = 0; k < 3000; ++k)
        gd_update_speed(&c, (gd_real)0.001, (gd_real)(speed * (k < 1000 ? (double)k / 1000.0 : 1.0)), &s);
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (k = 0; k < ticks; ++k) {
        state ^= state << 13; state ^= state >> 7; state ^= state << 17;
        double noise = 0.02 * ((double)(state >> 11) / 9007199254740992.0 - 0.5);
        gd_update_speed(&c, (gd_real)0.001, (gd_real)(speed + noise), &s);
        sum += (double)s.angles_deg[GD_KNEE_LEFT];
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    seconds = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    printf("%.1f %lu %.3f\n", 1e9 * seconds / (double)ticks, (unsigned long)sizeof(gd_controller), sum / (double)ticks);
    return 0;
}
"""


def _compiler() -> str:
    found = shutil.which("cc") or shutil.which("gcc")
    if found is None:
        raise SystemExit("benchmarks/track_c.py: no C compiler (apt-get install gcc)")
    return found


def _object_size(source: Path, double: bool) -> int:
    out = source.with_suffix(".64.o" if double else ".32.o")
    subprocess.run([_compiler(), *C_FLAGS, "-Os", *(["-DGD_DOUBLE"] if double else []), "-c", "-o", str(out),
                    str(source)], check=True, capture_output=True)
    text, data = subprocess.run(["size", str(out)], check=True, capture_output=True, text=True).stdout.splitlines()[
        1].split()[:2]
    return int(text) + int(data)


def _build(sources, out: Path, double: bool, extra=()) -> Path:
    include = sorted({f"-I{Path(s).parent}" for s in sources})
    result = subprocess.run([_compiler(), *C_FLAGS, "-O2", *(["-DGD_DOUBLE"] if double else []), *extra, *include,
                             "-o", str(out), *map(str, sources), "-lm"], capture_output=True, text=True)
    if result.returncode:
        raise SystemExit(f"benchmarks/track_c.py: the C did not build:\n{result.stderr[-3000:]}")
    return out


def c_rows(model, *, ticks: int = 200_000, fuzz: int = 0) -> list[dict]:
    """One row per mannequin, speed and build: error, data, flash (table, controller), state, ns per update."""
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        directory = Path(tmp)
        for population, height in MANNEQUINS:
            table = build_compact_table(model, population=population, height_cm=height)
            part = directory / population
            part.mkdir()
            source, _ = write_table(table, part / "gait.c", "c")
            alone = part / "alone"
            alone.mkdir()
            text, header = table_files(table, compact_metadata(table), "gait.h", "gait")
            (alone / "gait.c").write_text(text)
            (alone / "gait.h").write_text(header)
            (part / "bench.c").write_text(BENCH_C)
            for double in (False, True):
                program = _build([source, part / "bench.c"], part / f"bench{int(double)}", double)
                flash_table = _object_size(alone / "gait.c", double)
                flash_all = _object_size(source, double)
                for kmh in SPEEDS_KMH:
                    ns, state, _ = subprocess.run([str(program), str(ticks), str(kmh / 3.6)], check=True,
                                                  capture_output=True, text=True).stdout.split()
                    rows.append({"mannequin": f"{population} {height / 100:.3f} m", "speed_kmh": kmh,
                                 "build": "float64" if double else "float32",
                                 "error_deg": table.info["max_error_deg"], "data_bytes": table.data_bytes,
                                 "flash_table_bytes": flash_table, "flash_controller_bytes": flash_all,
                                 "state_bytes": int(state), "update_ns": float(ns)})
            if fuzz:
                rows[-1]["fuzz"] = _fuzz(part, source, fuzz)
    return rows


def _fuzz(part: Path, source: Path, count: int) -> str:
    ranges = [JOINT_RANGE_DEG[joint.split("_")[0]] for joint in JOINTS]
    text = (ROOT / "tests" / "runtime" / "exports" / "c" / "fuzz.c").read_text()
    text = text.replace("@LOWS@", ", ".join(repr(float(lo)) for lo, _ in ranges)).replace(
        "@HIGHS@", ", ".join(repr(float(hi)) for _, hi in ranges))
    (part / "fuzz.c").write_text(text)
    said = []
    for double in (False, True):
        program = _build([source, part / "fuzz.c"], part / f"fuzz{int(double)}", double,
                         extra=("-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-g"))
        result = subprocess.run([str(program), "7", str(count)], capture_output=True, text=True)
        said.append(("float64: " if double else "float32: ") + (result.stdout.strip() if result.returncode == 0
                                                                 else "FAILED " + result.stderr[-300:]))
    return "; ".join(said)


def print_rows(rows: list[dict]) -> None:
    """The rows as a table, with each target and whether it is met."""
    print(f"C controller (gcc {_gcc_version()}, {platform.machine()}; targets: table <= {FLASH_TARGET} B of flash, "
          f"error <= {ERROR_TARGET_DEG} deg, state <= {STATE_TARGET} B)")
    print(f"{'mannequin':<16}{'km/h':>5}{'build':>9}{'error deg':>10}{'data B':>8}{'table B':>9}{'all B':>8}"
          f"{'state B':>9}{'ns/update':>11}  met")
    for row in rows:
        met = (row["flash_table_bytes"] <= FLASH_TARGET and row["error_deg"] <= ERROR_TARGET_DEG
               and row["state_bytes"] <= STATE_TARGET)
        print(f"{row['mannequin']:<16}{row['speed_kmh']:>5.0f}{row['build']:>9}{row['error_deg']:>10.4f}"
              f"{row['data_bytes']:>8}{row['flash_table_bytes']:>9}{row['flash_controller_bytes']:>8}"
              f"{row['state_bytes']:>9}{row['update_ns']:>11.0f}  {'yes' if met else 'NO'}")
        if "fuzz" in row:
            print(f"  fuzz under ASan/UBSan: {row['fuzz']}")


def _gcc_version() -> str:
    return subprocess.run([_compiler(), "-dumpversion"], capture_output=True, text=True).stdout.strip()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ticks", type=int, default=200_000, help="ticks per timing (default 200,000)")
    parser.add_argument("--fuzz", type=int, default=0, help="also fuzz each mannequin's C with N inputs")
    args = parser.parse_args()
    print(f"machine: {platform.machine()}, Python {platform.python_version()}")
    print_rows(c_rows(GaitModel.load(), ticks=args.ticks, fuzz=args.fuzz))


if __name__ == "__main__":
    main()
