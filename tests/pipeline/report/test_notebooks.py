"""Every notebook executes headless (through `gaitdata.pipeline.report.reproduce`) and writes its outputs.

One session-scoped run (the ``build`` fixture of conftest.py) executes all notebooks into a
temporary build directory; the tests then check that every
notebook ran and wrote its figures and tables, and that each table a notebook writes from one
library call is exactly that call's result. The numbers in those tables are asserted on the
library functions themselves (test_reported_numbers.py, test_summaries.py, test_children.py).
Further tests check the reproduce machinery itself on tiny notebooks: the failing cell is
named, the previous build survives a failure or an interruption, an unlisted notebook is refused.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import nbformat
import pandas as pd
import pytest
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

from gaitdata import GaitModel
from gaitdata.pipeline import paths
from gaitdata.pipeline.audit.findings import run_audit
from gaitdata.pipeline.models import running
from gaitdata.pipeline.models import walking as refit
from gaitdata.pipeline.report import (
    build_directory,
    children,
    reproduce,
    summaries,
    tables,
)
from gaitdata.pipeline.report.figures.style import save_table

NOTEBOOKS_DIR = paths.notebooks_dir()
PRESENT = [name for name in reproduce.NOTEBOOKS if (NOTEBOOKS_DIR / name).exists()]

#: Notebooks that reproduce something of the paper (their first cell says what is missing).
PAPER_NOTEBOOKS = [n for n in reproduce.NOTEBOOKS if n != "trajectories.ipynb"]

#: The notebooks of Table 1, Figures 1-5, 11-12 and the slope check, with what each must write.
OUTPUTS = {
    "figures1_2_table1_steps.ipynb": (
        ["figure1_steps_vs_speed", "figure2_step_functions"],
        ["table1_steps_published_vs_refit", "table1_steps_published_vs_group_quadratic",
         "table1_steps_published_residuals", "table1_steps_overlap_agreement"],
    ),
    "slope_check.ipynb": (["slope_check"], ["slope_check"]),
    "table1_joint_rows.ipynb": (["table1_joint_ranges", "table1_timing"], ["table1_joint_rows"]),
    "figures3_4_5_extrema_on_curves.ipynb": (
        ["figure3_leg_postures", "figure4_hip_curves", "figure5_knee_curves"], ["figures3_5_extrema"],
    ),
    "figures11_12_children.ipynb": (
        ["figure11_children_walking", "figure12_children_running"],
        ["figure11_children_walking_fits", "figure11_children_walking_scaled", "figure12_children_running_offer"],
    ),
    "table2_figures6_10_adult_running.ipynb": (
        ["figure6_running_step_length_frequency", "figure7_running_knee_angles",
         "figure8_running_knee_cycle_pct", "figure9_running_thigh_angles", "figure10_running_thigh_cycle_pct"],
        ["table2_adult_running_published", "table2_adult_running_measured", "table2_adult_running_refit",
         "table2_adult_running_vs_hamner2013"],
    ),
    "audit.ipynb": (["audit_table1_timing_vs_schwartz2008"],
                    ["audit_findings", "audit_units", "audit_coefficients", "audit_recovery", "audit_running"]),
    "trajectories.ipynb": (
        ["trajectory_cycles_adult", "trajectory_cycles_child", "trajectory_startup",
         "trajectory_motor_requirements"],
        ["trajectory_motor_requirements"],
    ),
}


def test_every_listed_notebook_exists():
    """No notebook of the fixed order is missing (a missing one would be skipped by reproduce)."""
    assert PRESENT == list(reproduce.NOTEBOOKS)
    assert set(OUTPUTS) == set(reproduce.NOTEBOOKS)


def table(build, name) -> pd.DataFrame:
    return pd.read_csv(build.build_dir / "tables" / f"{name}.csv")


# -- the committed notebooks -----------------------------------------------------------------

@pytest.mark.parametrize("name", PRESENT)
def test_committed_notebook_has_no_outputs(name):
    nb = nbformat.read(NOTEBOOKS_DIR / name, as_version=4)
    for cell in nb.cells:
        if cell.cell_type == "code":
            assert cell.outputs == [] and cell.execution_count is None, f"{name}: clear the outputs"


@pytest.mark.parametrize("name", PAPER_NOTEBOOKS)
def test_first_cell_says_what_is_missing_and_what_is_shown(name):
    nb = nbformat.read(NOTEBOOKS_DIR / name, as_version=4)
    first = nb.cells[0]
    assert first.cell_type == "markdown"
    text = first.source.lower()
    for phrase in ("what the paper shows", "missing", "derived"):
        assert phrase in text, f"{name}: first cell lacks {phrase!r}"


def test_every_notebook_in_the_directory_is_listed():
    assert reproduce.check_notebook_list(NOTEBOOKS_DIR) == PRESENT


# -- the run ---------------------------------------------------------------------------------

def test_every_present_notebook_ran_and_the_report_links_it(build):
    assert list(build.seconds) == PRESENT
    assert build.skipped == [n for n in reproduce.NOTEBOOKS if n not in PRESENT]
    index = (build.build_dir / "index.html").read_text(encoding="utf-8")
    for name in PRESENT:
        stem = Path(name).stem
        assert (build.build_dir / "notebooks" / name).is_file()
        assert (build.build_dir / "html" / f"{stem}.html").is_file()
        assert f"html/{stem}.html" in index
    for figure in (build.build_dir / "figures").glob("*.png"):
        assert f"figures/{figure.name}" in index
    for csv in (build.build_dir / "tables").glob("*.csv"):
        assert f"tables/{csv.name}" in index
    progress = [line for line in build.lines if line.startswith("[")]
    assert len(progress) == len(PRESENT) and all(line.endswith(" s") for line in progress)


def test_executed_notebooks_have_outputs_and_no_errors(build):
    for name in PRESENT:
        nb = nbformat.read(build.build_dir / "notebooks" / name, as_version=4)
        code = [c for c in nb.cells if c.cell_type == "code"]
        assert all(c.execution_count is not None for c in code), name
        for cell in code:
            assert not any(o.get("output_type") == "error" for o in cell.outputs), name


@pytest.mark.parametrize("name", [n for n in OUTPUTS if n in PRESENT])
def test_notebook_wrote_its_figures_and_tables(build, name):
    figures, tables = OUTPUTS[name]
    for figure in figures:
        path = build.build_dir / "figures" / f"{figure}.png"
        assert path.is_file() and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", figure
    for csv in tables:
        assert len(table(build, csv)) > 0, csv


def test_json_was_re_exported_and_is_valid(build):
    from gaitdata import document as coefficient_file

    document = coefficient_file.read(build.export_path)
    assert document["format"] == "gaitdata-coefficients"
    committed = json.loads((paths.fitted_dir() / paths.COEFFICIENTS_FILENAME).read_text(encoding="utf-8"))
    assert set(document["models"]) == set(committed["models"])


# -- the notebooks write what the library functions return --------------------------------------

def _children_walking_fits():
    return children.children_walking_fits_table(refit.fit_steps(refit.children_step_groups()),
                                                children.child_leg_lengths_m())


def _children_walking_scaled():
    return children.children_walking_scaled_table(refit.fit_steps(refit.children_step_groups()),
                                                  children.child_leg_lengths_m())


def _running_refit():
    return summaries.running_refit_coefficients(running.fit_running(running.measured_extrema()),
                                                running.reference_leg_length_m())


def _children_running_offer():
    return children.children_running(GaitModel.load(), children.child_leg_lengths_m()).offer


def _extrema():
    return summaries.extrema_table(tables.schwartz_extrema("hip"), tables.schwartz_extrema("thigh"))


def _running_vs_hamner():
    return running.compare_with_published(running.measured_extrema())


#: Tables a notebook writes from one library call (whose numbers the library tests assert:
#: test_reported_numbers.py, test_summaries.py, test_children.py), and that call.
LIBRARY_TABLES = {
    "slope_check": tables.slope_check_table,
    "table1_steps_published_vs_refit": lambda: tables.steps_published_vs_refit(model=GaitModel.load()),
    "table1_steps_published_vs_group_quadratic": tables.steps_published_vs_group_quadratic,
    "table1_joint_rows": tables.joint_rows_table,
    "figures3_5_extrema": _extrema,
    "figure11_children_walking_fits": _children_walking_fits,
    "figure11_children_walking_scaled": _children_walking_scaled,
    "table2_adult_running_refit": _running_refit,
    "figure12_children_running_offer": _children_running_offer,
    "table2_adult_running_vs_hamner2013": _running_vs_hamner,
    "audit_findings": lambda: summaries.findings_by_severity(run_audit().findings_frame()),
}


@pytest.mark.parametrize("name", list(LIBRARY_TABLES))
def test_notebook_table_is_the_library_table(build, name, tmp_path):
    """The CSV a notebook wrote is byte for byte what its library function gives (same writer)."""
    expected = save_table(LIBRARY_TABLES[name](), name, directory=tmp_path)
    assert (build.build_dir / "tables" / f"{name}.csv").read_bytes() == expected.read_bytes(), name


# -- the reproduce machinery on tiny notebooks ------------------------------------------------

def tiny_notebooks(directory: Path, *, fail: bool = False) -> list[str]:
    directory.mkdir(parents=True, exist_ok=True)
    good = new_notebook(cells=[
        new_markdown_cell("# ok"),
        new_code_cell("from gaitdata.pipeline import paths\npaths.tables_dir().mkdir(parents=True, exist_ok=True)\n"
                      "(paths.tables_dir() / 'ok.csv').write_text('a\\n1\\n')"),
    ])
    bad = new_notebook(cells=[
        new_markdown_cell("# bad"),
        new_code_cell("x = 1"),
        new_code_cell("# a comment first\nraise ValueError('broken on purpose')" if fail else "y = 2"),
    ])
    for nb in (good, bad):
        nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nbformat.write(good, directory / "ok.ipynb")
    nbformat.write(bad, directory / "bad.ipynb")
    return ["ok.ipynb", "bad.ipynb"]


def previous_build(path: Path) -> Path:
    (path / "tables").mkdir(parents=True)
    build_directory.write_marker(path)
    (path / "tables" / "previous.csv").write_text("kept\n")
    return path


def leftovers(parent: Path) -> list[str]:
    return sorted(p.name for p in parent.iterdir() if "staging" in p.name or "-old-" in p.name)


def test_a_failing_cell_is_named_and_the_previous_build_is_kept(tmp_path):
    catalogue = tiny_notebooks(tmp_path / "nbs", fail=True)
    final = previous_build(tmp_path / "build")
    lines: list[str] = []
    with pytest.raises(reproduce.NotebookExecutionError) as caught:
        reproduce.run_notebooks(build_dir=final, notebooks_dir=tmp_path / "nbs", catalogue=catalogue,
                                export=False, html_report=False, warm_modules=(), echo=lines.append)
    error = caught.value
    assert error.notebook == "bad.ipynb" and error.cell_index == 2
    assert error.first_line == "# a comment first"
    assert "bad.ipynb" in str(error) and "cell 2" in str(error) and "ValueError: broken on purpose" in str(error)
    # a dead run's kernel directory in the machine's temporary directory is removed with a note first
    progress = [line for line in lines if not line.startswith("note: removed ")]
    assert progress[0].startswith("[1/2] ok.ipynb") and "FAILED" in progress[1]
    assert (final / "tables" / "previous.csv").read_text() == "kept\n"
    assert not (final / "tables" / "ok.csv").exists()
    assert leftovers(tmp_path) == []


def test_an_interrupted_run_keeps_the_previous_build(tmp_path):
    catalogue = tiny_notebooks(tmp_path / "nbs")
    final = previous_build(tmp_path / "build")

    def interrupt(line):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        reproduce.run_notebooks(build_dir=final, notebooks_dir=tmp_path / "nbs", catalogue=catalogue,
                                export=False, html_report=False, warm_modules=(), echo=interrupt)
    assert sorted(p.name for p in (final / "tables").iterdir()) == ["previous.csv"]
    assert leftovers(tmp_path) == []


def test_a_successful_run_replaces_the_build_and_only_keeps_the_rest(tmp_path):
    catalogue = tiny_notebooks(tmp_path / "nbs")
    final = previous_build(tmp_path / "build")
    # the report without its explorer and presets pages (they build lookup tables and plan every preset,
    # ~35 CPU-s; the shared build writes and checks them: test_browser.py, test_index.py)
    reproduce.run_notebooks(build_dir=final, notebooks_dir=tmp_path / "nbs", catalogue=catalogue,
                            export=False, validation=False, report_pages=False, warm_modules=(),
                            echo=lambda line: None)
    assert (final / "tables" / "ok.csv").exists() and not (final / "tables" / "previous.csv").exists()
    assert (final / "index.html").exists() and (final / "html" / "bad.html").exists()
    assert not (final / "explorer.html").exists() and not (final / "presets.html").exists()
    # --only: runs the one notebook, keeps the other's outputs from the previous build. (Without the HTML
    # report: the first run checked that it is written.)
    (final / "tables" / "ok.csv").write_text("a\n2\n")
    result = reproduce.run_notebooks(["bad"], build_dir=final, notebooks_dir=tmp_path / "nbs",
                                     catalogue=catalogue, export=False, html_report=False, warm_modules=(),
                                     echo=lambda line: None)
    assert list(result.seconds) == ["bad.ipynb"]
    assert (final / "tables" / "ok.csv").read_text() == "a\n2\n"
    assert (final / "notebooks" / "ok.ipynb").exists()
    assert leftovers(tmp_path) == []


def test_an_unlisted_notebook_is_refused(tmp_path):
    catalogue = tiny_notebooks(tmp_path / "nbs")
    shutil.copy(tmp_path / "nbs" / "ok.ipynb", tmp_path / "nbs" / "stray.ipynb")
    with pytest.raises(reproduce.ReproduceError,
                       match="stray.ipynb .* not in gaitdata.pipeline.report.reproduce.NOTEBOOKS"):
        reproduce.run_notebooks(build_dir=tmp_path / "build", notebooks_dir=tmp_path / "nbs",
                                catalogue=catalogue, export=False)
    assert not (tmp_path / "build").exists()


def test_every_warm_module_imports():
    """The kernels' warm-up imports these silently; a stale name would warm nothing."""
    import importlib

    for name in reproduce.WARM_MODULES:
        importlib.import_module(name)


def test_a_kernel_skips_only_the_warm_modules_its_notebook_does_not_import():
    """`NOT_WARMED` names notebooks and warm-up modules that exist; the other notebooks warm every module."""
    from gaitdata.pipeline.report import kernels

    assert set(kernels.NOT_WARMED) <= set(reproduce.NOTEBOOKS)
    for name, skipped in kernels.NOT_WARMED.items():
        assert skipped and set(skipped) <= set(reproduce.WARM_MODULES)
        assert kernels.warm_modules_for(name) == tuple(m for m in reproduce.WARM_MODULES if m not in skipped)
        assert kernels.warm_modules_for(f"notebooks/{name}", ()) == ()
    warmed_in_full = [n for n in reproduce.NOTEBOOKS if n not in kernels.NOT_WARMED]
    assert warmed_in_full and all(kernels.warm_modules_for(n) == reproduce.WARM_MODULES for n in warmed_in_full)
    assert kernels.warm_modules_for("trajectories.ipynb", ("numpy", "scipy.stats")) == ("numpy",)


def test_cli_unknown_notebook_is_one_line(capsys):
    from gaitdata import cli

    assert cli.main(["reproduce", "--only", "no_such_notebook", "--no-export"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no_such_notebook.ipynb" in err[0] and err[0].startswith("gaitdata: error:")
