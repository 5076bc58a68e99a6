"""Notebook kernels show gaitdata's warnings in one line, once (issue 16 item 21).

A pipeline test: the kernels import the report's figure style module, which the wheel's runtime
tests cannot (no matplotlib there).
"""

from __future__ import annotations

import subprocess
import sys


def test_notebook_pages_show_warnings_in_one_line_once():
    """Item 21: a notebook kernel (which imports the figures' style module) shows a warning once, in one line."""
    code = ("import gaitdata.pipeline.report.figures.style\nfrom gaitdata import GaitModel\n"
            "m = GaitModel.load()\nfor _ in range(3):\n    m.params(2.3, gait='walk', extrapolate=True)\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    assert all(line.startswith("gaitdata: warning: ") for line in lines) and len(lines) == len(set(lines)) == 2, \
        done.stderr   # the speed outside the domain, the arm outside its data: each once, not three times
    assert lines[0].startswith("gaitdata: warning: speed 2.3 m/s")
