"""Kernel side of `gaitdata reproduce`'s shared kernel: each notebook starts as in a fresh kernel.

`gaitdata reproduce` runs every notebook in one IPython kernel (starting a kernel and importing
numpy, pandas, scipy and matplotlib cost ~3-4 CPU-seconds each time, and there are eight
notebooks). So that a notebook still sees what a kernel of its own would show it, the kernel calls
`remember` once, after its warm-up imports and before the first notebook, and `renew` before
each further one. `renew` gives back:

- an empty namespace, the execution count 1 and a new history session (IPython's
  ``reset(new_session=True)``; the imported modules stay: importing is what is saved);
- the warning filters, ``warnings.formatwarning`` and ``warnings.showwarning`` as remembered, and
  no warning "already shown" (Python's once-registry and every module's registry emptied), so a
  notebook shows the warnings a kernel of its own would show;
- pandas' options at their defaults (each option a notebook changed, e.g. ``display.max_colwidth``),
  matplotlib's rc parameters as its rc file set them, numpy's print options as remembered;
- the working directory, ``sys.path`` and ``os.environ`` as remembered.

What it cannot give back is a module's own state that a notebook changed (a module-level value it
assigned, a cache it filled with an object it then mutated): the notebooks and the package
functions they call must not do that. The report build checks the outcome, not the rule:
``benchmarks/report_build.py --digests`` (every file of the build but the header's commit and the
notebooks' seconds is the same as with a kernel per notebook), and
tests/pipeline/report/test_notebooks.py runs notebooks that change each item above both ways.

Standard library only at module level (it is imported into every kernel, warm or not).
"""

from __future__ import annotations

import os
import sys
import warnings

__all__ = ["RENEW_CODE", "remember", "renew", "remembered"]

#: What the parent runs (silently) in the shared kernel before each notebook but the first.
RENEW_CODE = "__import__('gaitdata.pipeline.report.kernel_state', fromlist=['renew']).renew()"

_STATE: dict = {}


def remembered() -> dict:
    """The state `remember` took (empty before it ran): what `renew` gives back."""
    return _STATE


def remember() -> None:
    """Take the process-wide state a notebook may change (call once, before the first notebook)."""
    _STATE.clear()
    _STATE.update(filters=list(warnings.filters), formatwarning=warnings.formatwarning,
                  showwarning=warnings.showwarning, cwd=os.getcwd(), path=list(sys.path),
                  environ=dict(os.environ))
    numpy = sys.modules.get("numpy")
    if numpy is not None:
        _STATE["printoptions"] = numpy.get_printoptions()


def _renew_warnings() -> None:
    if "filters" in _STATE:
        warnings.filters[:] = _STATE["filters"]
        warnings.formatwarning = _STATE["formatwarning"]
        warnings.showwarning = _STATE["showwarning"]
    warnings.onceregistry.clear()  # "once": shown once per process, so per notebook only if emptied
    for module in list(sys.modules.values()):
        registry = getattr(module, "__warningregistry__", None)
        if isinstance(registry, dict):
            registry.clear()
    mutated = getattr(warnings, "_filters_mutated", None)  # Python <= 3.12; every registry then out of date
    if mutated is not None:
        mutated()


def _renew_libraries() -> None:
    pandas = sys.modules.get("pandas")
    if pandas is not None:
        # pandas keeps no public list of its options; a kernel of its own would start from the defaults
        from pandas._config import config as options

        for key, option in options._registered_options.items():
            if key not in options._deprecated_options and pandas.get_option(key) != option.defval:
                pandas.reset_option(key)
    matplotlib = sys.modules.get("matplotlib")
    if matplotlib is not None and dict(matplotlib.rcParams) != dict(matplotlib.rcParamsOrig):
        matplotlib.rc_file_defaults()
    numpy = sys.modules.get("numpy")
    if numpy is not None and "printoptions" in _STATE and numpy.get_printoptions() != _STATE["printoptions"]:
        numpy.set_printoptions(**_STATE["printoptions"])


def _renew_process() -> None:
    if "cwd" not in _STATE:
        return
    if os.getcwd() != _STATE["cwd"]:
        os.chdir(_STATE["cwd"])
    sys.path[:] = _STATE["path"]
    if dict(os.environ) != _STATE["environ"]:
        os.environ.clear()
        os.environ.update(_STATE["environ"])


def renew(shell=None) -> None:
    """Give the next notebook the kernel a fresh one would be (see the module docstring).

    Parameters
    ----------
    shell : IPython.core.interactiveshell.InteractiveShell, optional
        The kernel's shell (default: the running one, ``get_ipython()``); None outside IPython:
        then only the process-wide state is given back.
    """
    if shell is None:
        try:
            from IPython import get_ipython
        except ImportError:  # pragma: no cover - outside a kernel, without IPython
            get_ipython = None  # noqa: N806 - IPython's name
        shell = get_ipython() if get_ipython is not None else None
    _renew_warnings()
    _renew_libraries()
    _renew_process()
    if shell is not None:
        shell.reset(new_session=True)
