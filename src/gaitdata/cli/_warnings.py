"""Warnings on the command line: one ``gaitdata: warning:`` line each, without a source path, and said once.

Python shows a warning as ``path/planner.py:346: ExtrapolationWarning: ...`` followed by the source
line, and once per place in the code; a safe stop plans a run many times and would say the same
thing again and again. `warnings_said_once` (around every command, `gaitdata.cli.main`) takes every
warning, whatever its origin, as one line, each text once; `say` adds other warnings (motor limits
exceeded, values that are not a release's) the same way. They are printed by `flush` (a command
calls it once its plan is made, before writing; `main` at the end): a command that fails prints its
one error line alone, as every bad input gets one line.
"""

from __future__ import annotations

import contextlib
import sys
import warnings

from ..errors import GaitDataWarning

__all__ = ["warnings_said_once", "say", "flush"]

#: Texts said during the current command, and those not printed yet (None outside a command).
_said: set | None = None
_pending: list | None = None


@contextlib.contextmanager
def warnings_said_once():
    """Collect every warning raised inside as one line, each text once; drop what is unprinted if it fails."""
    global _said, _pending
    previous = _said, _pending
    _said, _pending = set(), []
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("always")   # the set says each once, not Python's registry of places
            warnings.showwarning = _show
            yield
            flush()
    finally:
        _said, _pending = previous


def _show(message, category, filename, lineno, file=None, line=None) -> None:
    text = str(message)
    say(text if issubclass(category, GaitDataWarning) else f"{category.__name__}: {text}")


def say(text: str) -> None:
    """Add ``gaitdata: warning: TEXT`` (printed on stderr by `flush`), unless the same text was said already.

    Outside a command it is printed at once.
    """
    if _said is None:
        print(f"gaitdata: warning: {text}", file=sys.stderr)
        return
    if text not in _said:
        _said.add(text)
        if _pending is not None:
            _pending.append(text)


def flush() -> None:
    """Print the warnings said so far and not printed yet."""
    if not _pending:
        return
    for text in _pending:
        print(f"gaitdata: warning: {text}", file=sys.stderr)
    _pending.clear()
