"""``gaitdata reproduce``: execute every notebook headless and build the report under ``build/``.

Notebooks run in the fixed order of `NOTEBOOKS` (nbclient), with the working directory ``notebooks/``,
in one kernel that is renewed before each notebook as if it were fresh (an empty namespace, the
execution count 1, no warning "already shown", the libraries' options and the process state given
back: `gaitdata.pipeline.report.kernel_state`), or with ``kernel_per_notebook=True`` each in a kernel
of its own. A listed notebook that does not exist yet is skipped with a
note; a notebook in ``notebooks/`` that is not listed is an error (add it to `NOTEBOOKS`).
The run stops at the first failing cell and names the notebook, the cell (index and first
source line) and the error.

Outputs, all below the build directory (default ``build/``):

- ``notebooks/<name>.ipynb`` the executed copies;
- ``html/<name>.html`` each executed notebook as HTML (nbconvert);
- ``figures/*.png`` and ``tables/*.csv`` written by the notebooks through
  `gaitdata.pipeline.report.figures.style` (`gaitdata.pipeline.paths` says where);
- ``index.html`` linking every notebook, figure and table, ``explorer.html`` and ``presets.html``;
  ``tables/validation_summary.csv`` (the validation benchmark, unless ``validation=False``).

The coefficient JSON is re-exported (`gaitdata.pipeline.export.export`) after the notebooks and
before the report is written, whose numbers come from it.

Interruption safety. Everything is written to a staging directory beside the build
directory and swapped into place only after every notebook, the HTML and the JSON export
succeeded; a failed, interrupted (Ctrl-C) or terminated (SIGTERM) run leaves the previous build
as it was. The notebooks find the staging directory through ``GAITDATA_BUILD_DIR``. The
kernels run in their own session (a Ctrl-C at the terminal reaches only this process), and
nbclient's own SIGINT/SIGTERM handlers, which would kill the kernel and report the interrupt as
a dead kernel, are not installed: the interrupt reaches this process as `KeyboardInterrupt`
(or the command line's SIGTERM exception), the kernels are shut down, the stage removed, and
the command line answers "interrupted" with status 130 (143 for SIGTERM).

Which directory may be replaced, the marker file, the process ids in the temporary names and
the removal of a killed run's leftovers: `gaitdata.pipeline.report.build_directory`.
"""

from __future__ import annotations

import os
import shutil
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from ...errors import NotebookExecutionError, ReproduceError
from .. import paths
from . import build_directory
from .index import write_index
from .kernels import KERNEL_NAME, WARM_MODULES, Kernel, execute_notebook, warm_modules_for
from .pages import convert_notebooks

__all__ = [
    "NOTEBOOKS", "DEFAULT_CELL_TIMEOUT_S", "KERNEL_NAME", "KERNELS_AHEAD", "WARM_MODULES", "ReproduceResult",
    "Kernel", "NotebookExecutionError", "ReproduceError", "check_notebook_list", "execute_notebook",
    "write_index", "run_notebooks",
]

#: Every notebook of the reproduction, in the order `run_notebooks` executes them.
NOTEBOOKS: tuple[str, ...] = (
    "figures1_2_table1_steps.ipynb",
    "slope_check.ipynb",
    "table1_joint_rows.ipynb",
    "figures3_4_5_extrema_on_curves.ipynb",
    "table2_figures6_10_adult_running.ipynb",
    "figures11_12_children.ipynb",
    "audit.ipynb",
    "trajectories.ipynb",
)

#: Default time limit of one cell, seconds.
DEFAULT_CELL_TIMEOUT_S = 600

#: With ``kernel_per_notebook=True``: kernels started ahead of the notebook that runs (each notebook
#: gets a fresh kernel; starting them early overlaps their start-up and imports with the running notebook).
KERNELS_AHEAD = 2


@dataclass
class ReproduceResult:
    """What a run did: seconds per executed notebook, what it skipped, where it wrote."""

    build_dir: Path
    seconds: dict[str, float] = field(default_factory=dict)
    skipped: list[str] = field(default_factory=list)
    html_seconds: float = 0.0
    export_path: Path | None = None
    total_seconds: float = 0.0
    removed_leftovers: list[Path] = field(default_factory=list)


def _normalise(name: str) -> str:
    name = Path(name).name
    return name if name.endswith(".ipynb") else f"{name}.ipynb"


def check_notebook_list(notebooks_dir: Path, catalogue: Sequence[str] = NOTEBOOKS) -> list[str]:
    """Return the listed notebooks that exist; refuse a notebook in the directory not listed."""
    present = sorted(p.name for p in Path(notebooks_dir).glob("*.ipynb"))
    unlisted = [name for name in present if name not in catalogue]
    if unlisted:
        raise ReproduceError(
            f"{', '.join(unlisted)} in {notebooks_dir} is not in "
            "gaitdata.pipeline.report.reproduce.NOTEBOOKS; "
            "add it to that list at its place in the execution order"
        )
    return [name for name in catalogue if name in present]


def _select(order: Sequence[str] | None, catalogue: Sequence[str]) -> list[str]:
    if order is None:
        return list(catalogue)
    wanted = [_normalise(name) for name in order]
    unknown = [name for name in wanted if name not in catalogue]
    if unknown:
        raise ReproduceError(
            f"unknown notebook(s) {', '.join(unknown)}; known: {', '.join(catalogue)}"
        )
    return [name for name in catalogue if name in wanted]  # always in the fixed order


def _check_notebook_tools() -> None:
    try:
        import nbclient  # noqa: F401
        import nbformat  # noqa: F401
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ReproduceError(
            f"gaitdata reproduce needs the notebook extras ({exc.name} is missing): "
            "pip install 'gaitdata[notebooks]'"
        ) from None


def _runnable(order: Sequence[str] | None, nb_dir: Path, catalogue: Sequence[str],
              result: ReproduceResult, echo: Callable[[str], None]) -> tuple[list[str], bool]:
    """Return the notebooks to run, in the fixed order, and whether they are only part of the catalogue."""
    existing = check_notebook_list(nb_dir, catalogue)
    runnable = []
    for name in _select(order, catalogue):
        if name in existing:
            runnable.append(name)
        elif order is not None:
            raise ReproduceError(f"notebook {name} was asked for but {nb_dir / name} does not exist")
        else:
            result.skipped.append(name)
            echo(f"note: skipping {name}: not in {nb_dir} yet")
    return runnable, order is not None and set(runnable) != set(existing)


def _execute_all(runnable: Sequence[str], *, nb_dir: Path, stage: Path, env: dict, timeout: float,
                 warm_modules: Sequence[str], result: ReproduceResult, echo: Callable[[str], None],
                 kernel_per_notebook: bool = False) -> None:
    """Run the notebooks in one shared kernel (or each in its own, `KERNELS_AHEAD` early); write the copies."""
    import nbformat

    socket_dir = build_directory.make_socket_dir()
    kernels: list[Kernel] = []

    def start(number: int) -> Kernel | None:
        if number >= len(runnable):
            return None
        # listed before it starts: stopped on any exit
        kernels.append(Kernel(env=env, cwd=nb_dir, socket_dir=socket_dir, number=number,
                              warm_modules=warm_modules_for(runnable[number], warm_modules)))
        return kernels[-1].start()

    try:
        if kernel_per_notebook:
            upcoming = [start(i) for i in range(min(KERNELS_AHEAD, len(runnable)))]
        else:
            kernels.append(Kernel(env=env, cwd=nb_dir, socket_dir=socket_dir, number=0,
                                  warm_modules=warm_modules, shared=True))
            kernels[-1].start()
        for number, name in enumerate(runnable, 1):
            t0 = time.perf_counter()
            if kernel_per_notebook:
                kernel = upcoming.pop(0)
                upcoming.append(start(number + KERNELS_AHEAD - 1))  # boots while this one runs
            else:
                kernel = kernels[0]
            try:
                executed = execute_notebook(nb_dir / name, cwd=nb_dir, env=env, timeout=timeout,
                                            kernel=kernel)
            except NotebookExecutionError as exc:
                echo(f"[{number}/{len(runnable)}] {name} FAILED after {time.perf_counter() - t0:.1f} s")
                print(exc.traceback, file=sys.stderr)
                raise
            except (RuntimeError, TimeoutError) as exc:  # kernel did not start, answer or renew
                raise ReproduceError(f"notebook {name}: the kernel failed: {exc}") from exc
            finally:
                if kernel_per_notebook:
                    kernel.shutdown()
            nbformat.write(executed, stage / "notebooks" / name)
            result.seconds[name] = time.perf_counter() - t0
            echo(f"[{number}/{len(runnable)}] {name} {result.seconds[name]:.1f} s")
    finally:
        for kernel in kernels:
            kernel.shutdown()
        shutil.rmtree(socket_dir, ignore_errors=True)


def _write_html_report(stage: Path, runnable: Sequence[str], catalogue: Sequence[str],
                       result: ReproduceResult, echo: Callable[[str], None], validation: bool = True,
                       pages: bool = True) -> None:
    """Each executed notebook as ``html/<name>.html``, ``index.html``; with ``pages`` the explorer and presets."""
    t0 = time.perf_counter()
    convert_notebooks(stage, runnable)
    if validation:
        echo("validation: leave-one-subject-out benchmark for the index ...")
    write_index(stage, seconds=result.seconds, skipped=result.skipped, catalogue=catalogue,
                export_path=result.export_path, validation=validation, pages=pages)
    result.html_seconds = time.perf_counter() - t0
    echo(f"html report: {len(runnable)} notebook(s) converted, index.html written "
         f"({result.html_seconds:.1f} s)")


def _export_coefficients(export_to: Path | str | None, result: ReproduceResult,
                         echo: Callable[[str], None]) -> None:
    from .. import export as coefficients

    t0 = time.perf_counter()
    result.export_path = coefficients.export(Path(export_to) if export_to else None)
    echo(f"re-exported {result.export_path} ({time.perf_counter() - t0:.1f} s)")


def _prepare(final: Path, real_root: Path, result: ReproduceResult, echo: Callable[[str], None]) -> None:
    """Refuse a build directory that must not be replaced; remove dead runs' leftovers."""
    build_directory.check_replaceable(final, repo_root=real_root)
    result.removed_leftovers = build_directory.remove_stale_leftovers(final)
    for path in result.removed_leftovers:
        echo(f"note: removed {path}, left by a run that no longer runs")


def run_notebooks(order: Sequence[str] | None = None, *, build_dir: Path | str | None = None,
                  timeout: float = DEFAULT_CELL_TIMEOUT_S, notebooks_dir: Path | str | None = None,
                  catalogue: Sequence[str] = NOTEBOOKS, export: bool = True,
                  export_to: Path | str | None = None, html_report: bool = True,
                  warm_modules: Sequence[str] = WARM_MODULES, validation: bool = True,
                  report_pages: bool = True, kernel_per_notebook: bool = False,
                  echo: Callable[[str], None] = print) -> ReproduceResult:
    """Execute the notebooks in the fixed order, write the report, re-export the JSON.

    Parameters
    ----------
    order : sequence of str, optional
        Names (with or without ``.ipynb``) to run; default every notebook of ``catalogue``.
        They run in the catalogue's order whatever order they are given in. A partial run
        starts from a copy of the previous build, so the other notebooks' outputs stay.
    build_dir : path, optional
        Where the build ends up (default `gaitdata.pipeline.paths.build_dir()`, i.e. ``build/``).
        It must be new, empty, or a previous build (it holds
        `gaitdata.pipeline.report.build_directory.MARKER_NAME`): it is replaced whole.
    timeout : float
        Time limit per cell, seconds.
    notebooks_dir : path, optional
        Directory of the notebooks (default ``notebooks/``); also the kernels' working directory.
    catalogue : sequence of str
        The fixed list and order (default `NOTEBOOKS`).
    export : bool
        Re-export the coefficient JSON after the notebooks (default True).
    export_to : path, optional
        Where to export (default ``data/fitted/gaitdata-coefficients.json``).
    html_report : bool
        Convert the executed notebooks to HTML and write ``index.html`` (default True).
    warm_modules : sequence of str
        Modules each kernel imports at start-up, in a private namespace (`WARM_MODULES`), but those a
        notebook does not import (`gaitdata.pipeline.report.kernels.NOT_WARMED`).
    validation : bool
        Run the validation benchmark for the index's validation section (default True;
        `gaitdata.pipeline.report.validation_summary.compute`).
    report_pages : bool
        With the HTML report, also write ``explorer.html``, ``presets.html`` and the lookup tables
        they offer (default True; about 35 CPU-seconds: they plan every preset and build the
        tables). False: the index and the notebook pages only (the index still links the two).
    kernel_per_notebook : bool
        Start a kernel for each notebook (`KERNELS_AHEAD` early; its warm-up less `kernels.NOT_WARMED`)
        instead of running every notebook in one kernel renewed in between (default False: a fresh
        namespace, execution count and warnings, the libraries' options and the process state for each
        notebook, `gaitdata.pipeline.report.kernel_state`; the same outputs, ~3.5 CPU-s less per notebook).
    echo : callable
        Receives each progress line (default `print`).

    Returns
    -------
    ReproduceResult

    Raises
    ------
    NotebookExecutionError
        A cell failed (the previous build is left as it was).
    ReproduceError
        The build directory may not be replaced, an unlisted notebook in ``notebooks/``, an
        unknown name in ``order``, a requested notebook that does not exist, or the notebook
        tools are not installed. Nothing is written.
    KeyboardInterrupt
        Ctrl-C (or the command line's SIGTERM exception): the kernels are stopped, the stage
        removed, the previous build left as it was.
    """
    _check_notebook_tools()
    started = time.perf_counter()
    real_root = paths.repo_root()
    nb_dir = Path(notebooks_dir) if notebooks_dir is not None else paths.notebooks_dir()
    if not nb_dir.is_dir():
        raise ReproduceError(f"notebook directory {nb_dir} does not exist")
    final = (Path(build_dir) if build_dir is not None else paths.build_dir()).resolve()
    catalogue = [_normalise(name) for name in catalogue]
    result = ReproduceResult(build_dir=final)
    runnable, partial = _runnable(order, nb_dir, catalogue, result, echo)
    _prepare(final, real_root, result, echo)

    stage = build_directory.make_stage(final)
    try:
        if partial and final.is_dir():
            shutil.copytree(final, stage, symlinks=True, dirs_exist_ok=True)
            os.chmod(stage, build_directory.readable_mode())  # copytree copied the old build's mode
        build_directory.write_marker(stage)
        (stage / "notebooks").mkdir(exist_ok=True)
        env = dict(os.environ, GAITDATA_ROOT=str(real_root), GAITDATA_BUILD_DIR=str(stage),
                   PYTHONHASHSEED="0", PYDEVD_DISABLE_FILE_VALIDATION="1")
        _execute_all(runnable, nb_dir=nb_dir, stage=stage, env=env, timeout=timeout,
                     warm_modules=warm_modules, result=result, echo=echo, kernel_per_notebook=kernel_per_notebook)
        if export:  # first: the report's numbers come from the JSON this run wrote
            _export_coefficients(export_to, result, echo)
        if html_report:
            _write_html_report(stage, runnable, catalogue, result, echo, validation, pages=report_pages)
        build_directory.swap_into_place(stage, final)
    finally:
        shutil.rmtree(stage, ignore_errors=True)
    result.total_seconds = time.perf_counter() - started
    echo(f"reproduce: {len(runnable)} notebook(s) in {result.total_seconds:.1f} s -> {final}")
    return result
