"""Exceptions and warnings of gaitdata, all in one place.

Every error gaitdata raises on bad input or bad data is a `GaitDataError` whose message is meant
for the person at the keyboard: it names the offending value and what would be valid. The
command line prints that message on one line (``gaitdata: error: ...``) and exits with 2 for an
`InputValueError` (a usage problem) and 1 for anything else; never with a traceback.
"""

from __future__ import annotations

__all__ = [
    "GaitDataError",
    "InputValueError",
    "SpeedDomainError",
    "CoefficientFileError",
    "ScenarioFileError",
    "OptionalDependencyError",
    "RawDataIntegrityError",
    "MotorLimitError",
    "OutputError",
    "PipelineUnavailableError",
    "AuditError",
    "ReproduceError",
    "NotebookExecutionError",
    "GaitDataWarning",
    "ExtrapolationWarning",
    "SafeStopWarning",
    "one_line_warning",
    "use_one_line_warnings",
]


class GaitDataError(Exception):
    """Base class: the message names the offending value and what would be valid."""


class InputValueError(GaitDataError, ValueError):
    """An argument is not a usable value (NaN, infinite, negative, not a number, unknown name)."""


class SpeedDomainError(InputValueError):
    """A speed lies outside the speed domain a model set covers."""


class CoefficientFileError(GaitDataError):
    """A coefficient JSON is missing, unreadable, of the wrong schema or version, or tampered."""


class ScenarioFileError(GaitDataError):
    """An OpenSCENARIO file (or a recorded run's log) cannot be read: unsafe, too large, or a construct not handled."""


class OptionalDependencyError(GaitDataError):
    """A feature needs an optional extra that is not installed (the message says which to install)."""


class RawDataIntegrityError(GaitDataError):
    """A raw data file is missing or its sha256 differs from ``data/raw/MANIFEST.sha256``."""


class OutputError(GaitDataError, OSError):
    """A file could not be written; the message names it and the reason (the previous file is intact)."""


class MotorLimitError(GaitDataError):
    """A planned trajectory needs more angular velocity or acceleration than the motors allow."""


class PipelineUnavailableError(GaitDataError):
    """A pipeline command (export, audit, reproduce, verify-raw) was asked for without a source checkout.

    The runtime (`GaitModel`, trajectories, the ``params``/``trajectory``/``validate`` commands)
    needs only numpy and the packaged coefficient file; the pipeline that builds that file needs
    ``data/raw`` and the ``pipeline`` extra (pandas, scipy, jsonschema).
    """


class AuditError(GaitDataError):
    """The audit could not be computed from the data (a source is inconsistent or missing)."""


class ReproduceError(GaitDataError):
    """`gaitdata reproduce` could not run (notebook list, missing tools, output directory)."""


class NotebookExecutionError(ReproduceError):
    """A notebook cell raised; the message names the notebook, the cell and the error.

    Parameters
    ----------
    message : str
        The one-line message.
    notebook : str
        File name of the notebook.
    cell_index : int or None
        Index of the failing cell.
    first_line, ename, evalue, traceback : str
        First source line of the cell, the exception's name, value and traceback text.
    """

    def __init__(self, message: str, *, notebook: str, cell_index: int | None,
                 first_line: str, ename: str, evalue: str, traceback: str):
        super().__init__(message)
        self.notebook = notebook
        self.cell_index = cell_index
        self.first_line = first_line
        self.ename = ename
        self.evalue = evalue
        self.traceback = traceback


class GaitDataWarning(UserWarning):
    """Base class of gaitdata's warnings: the message is meant for the person at the keyboard."""


class ExtrapolationWarning(GaitDataWarning):
    """A value was computed outside the speed domain of the data behind its fit."""


class SafeStopWarning(GaitDataWarning):
    """No safe stop from a state lets the swing end while the amplitude is kept (`SafeStop.amplitude_kept_pct`)."""


def one_line_warning(message: Warning | str, category: type[Warning], filename: str, lineno: int,
                     line: str | None = None) -> str:
    """A warning as one line without a source path: ``gaitdata: warning: ...`` (a `warnings.formatwarning`)."""
    text = str(message)
    return f"gaitdata: warning: {text if issubclass(category, GaitDataWarning) else f'{category.__name__}: {text}'}\n"


def use_one_line_warnings() -> None:
    """Show warnings as `one_line_warning` lines, and each of gaitdata's warnings once (its text, wherever raised).

    For the notebooks (their kernels import `gaitdata.pipeline.report.figures.style`) and scripts:
    Python's own format names the source file and line and repeats a warning at every new place.
    """
    import warnings

    warnings.formatwarning = one_line_warning
    warnings.filterwarnings("once", category=GaitDataWarning)
