"""The shared kernel of `gaitdata reproduce`: each notebook starts as in a kernel of its own.

Two tiny notebooks: the first changes every process-wide thing `kernel_state.renew` gives back
(a name, pandas' and numpy's options, matplotlib's rc, the warning filters and a warning shown
"once", the working directory, ``sys.path``, ``os.environ``); the second asserts it finds none of it.
Run in one shared kernel and, for comparison, in a kernel each: the executed notebooks are the same.
"""

from __future__ import annotations

import os
import sys
import warnings

import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

from gaitdata.errors import GaitDataWarning
from gaitdata.pipeline.report import kernel_state, reproduce

CHANGE = """\
import os, sys, warnings
import numpy as np, pandas as pd, matplotlib
from gaitdata.errors import GaitDataWarning, use_one_line_warnings
use_one_line_warnings()
left_behind = 1
pd.set_option("display.max_colwidth", 7)
np.set_printoptions(precision=2)
matplotlib.rcParams["lines.linewidth"] = 9.0
warnings.simplefilter("ignore", UserWarning)
warnings.warn("shown once per kernel", GaitDataWarning)
sys.path.append("/nowhere/gaitdata-test")
os.environ["GAITDATA_TEST_LEFT_BEHIND"] = "1"
os.chdir("..")
print(pd.DataFrame({"text": ["a long piece of text"]}))
"""

CHECK = """\
import os, sys, warnings
import numpy as np, pandas as pd, matplotlib
from gaitdata.errors import GaitDataWarning, use_one_line_warnings
assert "left_behind" not in dir(), "the namespace is not empty"
assert pd.get_option("display.max_colwidth") == 50
assert np.get_printoptions()["precision"] == 8
assert matplotlib.rcParams["lines.linewidth"] == matplotlib.rcParamsOrig["lines.linewidth"]
assert not any(f[0] == "ignore" and f[2] is UserWarning for f in warnings.filters)
assert "/nowhere/gaitdata-test" not in sys.path and "GAITDATA_TEST_LEFT_BEHIND" not in os.environ
assert os.path.basename(os.getcwd()) == "nbs", os.getcwd()
use_one_line_warnings()  # "once" again: shown only if the first notebook's showing was forgotten
warnings.warn("shown once per kernel", GaitDataWarning)
print(pd.DataFrame({"text": ["a long piece of text"]}))
"""


def _notebooks(directory) -> list[str]:
    directory.mkdir(parents=True)
    names = []
    for name, code in (("change.ipynb", CHANGE), ("check.ipynb", CHECK)):
        nb = new_notebook(cells=[new_markdown_cell(f"# {name}"), new_code_cell(code), new_code_cell("1 + 1")])
        nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
        nbformat.write(nb, directory / name)
        names.append(name)
    return names


def _executed(tmp_path, *, kernel_per_notebook: bool, order=None) -> dict:
    build = tmp_path / ("each" if kernel_per_notebook else "shared")
    catalogue = _notebooks(build.parent / f"{build.name}-nbs" / "nbs")
    result = reproduce.run_notebooks(order, build_dir=build, notebooks_dir=build.parent / f"{build.name}-nbs" / "nbs",
                                     catalogue=catalogue, export=False, html_report=False, warm_modules=(),
                                     kernel_per_notebook=kernel_per_notebook, echo=lambda line: None)
    return {name: nbformat.read(build / "notebooks" / name, as_version=4) for name in result.seconds}


def _cells(nb) -> list:
    """(execution count, each stream's text, the other outputs) of every code cell: what a reader sees."""
    cells = []
    for cell in (c for c in nb.cells if c.cell_type == "code"):
        streams: dict[str, str] = {}
        for output in cell.outputs:
            if output.output_type == "stream":  # one stream may arrive in several messages
                streams[output.name] = streams.get(output.name, "") + output.text
        cells.append((cell.execution_count, streams, [o for o in cell.outputs if o.output_type != "stream"]))
    return cells


def test_a_shared_kernel_gives_each_notebook_what_a_kernel_of_its_own_would(tmp_path):
    """The second notebook's asserts pass in the shared kernel, and both notebooks' outputs and counts are the
    same as with a kernel each (the warning shown again, the column width back, execution counts from 1).
    """
    shared = _executed(tmp_path, kernel_per_notebook=False)
    # the first notebook of the shared kernel runs in a fresh one by construction: the second alone, in its own
    each = _executed(tmp_path, kernel_per_notebook=True, order=["check.ipynb"])
    assert list(shared) == ["change.ipynb", "check.ipynb"] and list(each) == ["check.ipynb"]
    assert _cells(shared["check.ipynb"]) == _cells(each["check.ipynb"])
    for name in shared:
        assert [count for count, _, _ in _cells(shared[name])] == [1, 2], name
    _, streams, _ = _cells(shared["check.ipynb"])[0]
    assert streams["stderr"].strip() == "gaitdata: warning: shown once per kernel"
    assert "a long piece of text" in streams["stdout"]  # 50 characters wide again (7 in the first notebook)
    assert "a long piece of text" not in _cells(shared["change.ipynb"])[0][1]["stdout"]


def test_renew_gives_back_the_remembered_state_in_process(monkeypatch, tmp_path):
    """Without IPython's shell: a warning shown "once" is shown again; pandas' and numpy's options, the warning
    filters, cwd, sys.path and os.environ are as remembered.
    """
    import numpy as np
    import pandas as pd

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "path", list(sys.path))
    shown: list[str] = []
    with warnings.catch_warnings():
        warnings.filterwarnings("once", category=GaitDataWarning)
        warnings.showwarning = lambda message, *args, **kwargs: shown.append(str(message))
        kernel_state.remember()
        before = (list(warnings.filters), np.get_printoptions(), dict(os.environ))
        try:
            for _ in range(2):
                warnings.warn("once only", GaitDataWarning, stacklevel=1)
            assert shown == ["once only"]
            pd.set_option("display.max_colwidth", 7)
            np.set_printoptions(precision=3)
            warnings.simplefilter("ignore", UserWarning)
            sys.path.append("/nowhere")
            os.environ["GAITDATA_TEST_LEFT_BEHIND"] = "1"
            os.chdir("/")
            kernel_state.renew(shell=None)
            warnings.warn("once only", GaitDataWarning, stacklevel=1)
            assert shown == ["once only", "once only"]
            assert list(warnings.filters) == before[0]
            assert pd.get_option("display.max_colwidth") == 50 and np.get_printoptions() == before[1]
            assert os.getcwd() == str(tmp_path) and "/nowhere" not in sys.path
            assert "GAITDATA_TEST_LEFT_BEHIND" not in os.environ and dict(os.environ) == before[2]
        finally:
            pd.reset_option("display.max_colwidth")
            np.set_printoptions(**before[1])
            os.environ.pop("GAITDATA_TEST_LEFT_BEHIND", None)
