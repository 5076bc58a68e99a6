"""Compiling the generated C in tests (fixture ``cc``): the system compiler, installed from Debian when missing.

Each source is compiled once per test run and set of flags (`build` keeps the objects: the same table's C
files are compiled for several tests and files, ~0.45 CPU-s each at -O2, ~1.4 under the sanitizers), then
linked. The objects lie in the run's shared temporary directory (that of `run_once`), so a pytest-xdist
worker links what another compiled (test_c_controller.py and test_c_controller_resume.py build the same
drivers of the same tables).

The compact tables of the presets' mannequins (``compact_adult_180cm``, ``compact_child_115cm``), which the C
controller and C table tests read, are tests/runtime/conftest.py's (test_compact_table.py checks them too).
"""

from __future__ import annotations

import fcntl
import hashlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from gaitdata.exports.c_source import C_FLAGS


def compiler() -> str:
    """The system C compiler; installed with apt-get when missing (the export must compile: never skipped)."""
    found = shutil.which("cc") or shutil.which("gcc")
    if found is None and shutil.which("apt-get") and os.geteuid() == 0:
        subprocess.run(["apt-get", "install", "-y", "-q", "gcc", "libc6-dev"], capture_output=True, timeout=900)
        found = shutil.which("cc") or shutil.which("gcc")
    if found is None:
        pytest.fail("no C compiler (cc or gcc) and it could not be installed with apt-get; install gcc")
    return found


#: Objects compiled so far in this worker: key (flags, source, the headers beside it) -> object file.
_OBJECTS: dict = {}
#: Where the objects go: the run's shared temporary directory (set by ``cc``), else a directory of this process.
_OBJECT_DIRECTORY: list = []


def _compiled(source: Path, flags: list, include: list) -> Path:
    """``source`` compiled (``-c``) with ``flags``, once per test run for the same source, headers and flags.

    The key is the source's bytes, the bytes of every header in the include directories and the flags: the
    same inputs give the same object (a test that compiles them again would see the same diagnostics). The
    first worker to ask compiles under a lock of the key and renames the object into place; any later one,
    in any worker, links it. A failed compile leaves no object: the next asker compiles again and fails alike.
    """
    headers = sorted((h.name, h.read_bytes()) for d in include for h in Path(d[2:]).glob("*.h"))
    key = hashlib.sha256(repr((flags, Path(source).name, Path(source).read_bytes(), headers)).encode()).hexdigest()
    if key not in _OBJECTS:
        if not _OBJECT_DIRECTORY:
            _OBJECT_DIRECTORY.append(Path(tempfile.mkdtemp(prefix="gaitdata-c-objects-")))
        out = _OBJECT_DIRECTORY[0] / f"{Path(source).stem}-{key[:16]}.o"
        with open(out.with_suffix(".lock"), "a") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            try:
                if not out.is_file():
                    partial = out.with_suffix(f".{os.getpid()}.o")
                    command = [compiler(), *flags, *include, "-c", "-o", str(partial), str(source)]
                    result = subprocess.run(command, capture_output=True, text=True, timeout=600)
                    assert result.returncode == 0 and not result.stderr.strip(), \
                        " ".join(command) + "\n" + result.stderr[-4000:]
                    partial.replace(out)
            finally:
                fcntl.flock(lock, fcntl.LOCK_UN)
        _OBJECTS[key] = out
    return _OBJECTS[key]


def build(sources, out: Path, *, double: bool = False, optimise: str = "-O2", extra=(), strict: bool = True) -> Path:
    """Compile and link ``sources`` into ``out`` with the export's warning flags; fail the test on any diagnostic.

    Each source is compiled on its own (`_compiled`, kept for the worker's later builds) and the objects
    linked with the same flags: what ``cc FLAGS -o out a.c b.c`` does, one translation unit at a time.
    """
    flags = [*(list(C_FLAGS) if strict else ["-std=c99"]), optimise, *(["-DGD_DOUBLE"] if double else []), *extra]
    include = sorted({f"-I{Path(source).parent}" for source in sources})   # the generated header beside its .c
    objects = [_compiled(Path(source), flags, include) for source in sources]
    command = [compiler(), *flags, "-o", str(out), *map(str, objects), "-lm"]
    result = subprocess.run(command, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0 and not result.stderr.strip(), " ".join(command) + "\n" + result.stderr[-4000:]
    return out


def object_size(source: Path, out: Path, *, double: bool = False) -> int:
    """Flash of an ``-Os`` object (text + data of ``size``), bytes."""
    command = [compiler(), *C_FLAGS, "-Os", *(["-DGD_DOUBLE"] if double else []), "-c", "-o", str(out), str(source)]
    result = subprocess.run(command, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0 and not result.stderr.strip(), result.stderr[-4000:]
    tool = shutil.which("size")
    assert tool is not None, "binutils' size is missing (it comes with gcc: apt-get install binutils)"
    lines = subprocess.run([tool, str(out)], capture_output=True, text=True, check=True).stdout.splitlines()
    text, data = (int(v) for v in lines[1].split()[:2])
    return text + data


def run(executable: Path, text: str = "", *, timeout: float = 120, args=()) -> str:
    """Run a built program (with ``args``) with ``text`` on stdin; its stdout (a non-zero exit or stderr fails)."""
    result = subprocess.run([str(executable), *map(str, args)], input=text, capture_output=True, text=True,
                            timeout=timeout)
    assert result.returncode == 0 and not result.stderr.strip(), result.stderr[-4000:]
    return result.stdout


@pytest.fixture(scope="session")
def cc(tmp_path_factory):
    """``compiler``, ``build``, ``object_size`` and ``run`` for the C tests (the compiler found or installed once)."""
    compiler()
    if not _OBJECT_DIRECTORY:   # the kept objects in the run's temporary directory, shared by its workers
        root = tmp_path_factory.getbasetemp()
        if os.environ.get("PYTEST_XDIST_WORKER"):
            root = root.parent      # the controller's base temp, which every worker's lies in (as `run_once`'s)
        directory = root / "c-objects"
        directory.mkdir(exist_ok=True)
        _OBJECT_DIRECTORY.append(directory)
    return SimpleNamespace(compiler=compiler, build=build, object_size=object_size, run=run, driver=DRIVER,
                           history_text=history_text, run_python=run_python, run_c=run_c, text_rows=text_rows)


# -- tick histories: the same commands through the C driver (c/driver.c) and GaitController ------------------
DRIVER = Path(__file__).parent / "c" / "driver.c"


def history_text(history) -> str:
    """The driver's input for a history: one command per line, numbers as Python writes them."""
    return "".join(" ".join(str(part) if isinstance(part, str) else repr(float(part)) for part in item) + "\n"
                   for item in history)


_CONFIGURE = {
    "filter": lambda args: {"speed_filter_hz": args[0] if args[0] > 0 else None},
    "limits": lambda args: {"max_velocity_dps": args[0], "max_accel_dps2": args[1]},
    "elimits": lambda args: {"emergency_velocity_dps": args[0], "emergency_accel_dps2": args[1]},
    "gnss10": lambda args: {"standstill": "gnss-10hz"},
    "noband": lambda args: {"band_slew": False},
}
_COMMANDS = {
    "stop": lambda controller, args: controller.stop(stop_time_s=args[0] if args[0] > 0 else None),
    "shaped": lambda controller, args: controller.stop(stop_time_s=args[0] if args[0] > 0 else None,
                                                      eased=None if args[1] < 0 else bool(args[1])),
    "held": lambda controller, args: controller.stop(stop_time_s=args[0] if args[0] > 0 else None,
                                                    eased=None if args[1] < 0 else bool(args[1]), hold_s=args[2]),
    "resume": lambda controller, args: controller.resume(),
    "hold": lambda controller, args: controller.emergency_stop("hold"),
    "stand": lambda controller, args: controller.emergency_stop("stand", stand_time_s=args[0]),
    "reset": lambda controller, args: controller.reset(speed_mps=args[0], phase=args[1]),
}
_TICKS = {
    "s": lambda controller, args: controller.update(args[0], speed_mps=args[1]),
    "d": lambda controller, args: controller.update(args[0], distance_m=args[1]),
    "n": lambda controller, args: controller.update(args[0]),
}


def run_python(table, history) -> list:
    """The history through `GaitController(table=table)`: one row per tick (the driver's columns)."""
    from gaitdata.controller import GaitController

    options, controller, rows = {}, None, []
    for kind, *args in history:
        if kind in _CONFIGURE:
            options.update(_CONFIGURE[kind](args))
        elif kind == "init":
            controller = GaitController(table=table, start_phase=args[0], **options)
        elif kind in _TICKS:
            s = _TICKS[kind](controller, args)
            rows.append([0, s.time_s, controller.phase_cycles, controller.phase_fraction, s.speed_mps, *s[3:9],
                         s.measured_speed_mps, int(s.limited), int(s.clipped), int(s.stopping), int(s.standing),
                         int(s.emergency), int(s.fault), *s.velocity_dps, *s.accel_dps2])
        else:
            _COMMANDS[kind](controller, args)
    return rows


#: Numbers in a row of the driver (its comment lists them).
ROW_COLUMNS = 30


def run_c(program: Path, history) -> np.ndarray:
    """The history (or its `history_text`) through the compiled driver: one row per tick (status first), as an array.

    The driver writes the rows to a file as doubles (``driver ROWS``), the very numbers of its text rows
    (`text_rows`; tests/runtime/exports/test_c_controller.py compares the two): parsing the text took ~2.4
    CPU-s per build over the C controller's 200,000 ticks (numpy's parser; a Python ``float`` per number ~4).
    """
    text = history if isinstance(history, str) else history_text(history)
    with tempfile.TemporaryDirectory(prefix="gaitdata-rows-") as directory:
        rows = Path(directory) / "rows.f64"
        run(program, text, timeout=600, args=[rows])
        return np.fromfile(rows, dtype=np.float64).reshape(-1, ROW_COLUMNS)


def text_rows(output: str) -> np.ndarray:
    """The tick rows of the driver's text output (the lines whose first word is an integer, the status), as an array."""
    lines = [line for line in output.splitlines()
             if line.split(None, 1)[:1] and line.split(None, 1)[0].lstrip("-").isdigit()]
    return np.loadtxt(lines, ndmin=2)
