"""The ``gaitdata`` command line (also ``python -m gaitdata``).

Runtime commands: ``params``, ``trajectory``, ``scenario``, ``motors``, ``table``, ``validate``. Pipeline
commands (``export``, ``verify-raw``, ``audit``, ``reproduce``) are registered by
`gaitdata.pipeline.cli` when the pipeline can run (a source checkout with ``data/raw`` and the
``pipeline`` extra); otherwise each of them answers in one line what it needs. The table of both
(`gaitdata.cli.commands`) imports nothing: `main` imports the module of the command it runs
alone, so that ``gaitdata params`` loads neither the planner nor the pipeline.

Every error on bad input prints one line, ``gaitdata: error: ...``, and exits with status 2
(usage) or 1 (data, file or domain problems); no tracebacks.
"""

from __future__ import annotations

import argparse
import importlib
import os
import re
import signal
import sys
import threading

from .._atomic import describe_os_error
from .._version import __version__
from ..errors import GaitDataError, InputValueError, PipelineUnavailableError
from ._warnings import warnings_said_once
from .commands import PIPELINE_COMMANDS, RUNTIME_COMMANDS, command_of

__all__ = ["build_parser", "main", "PIPELINE_COMMANDS", "RUNTIME_COMMANDS"]


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line and which reads -inf, -nan and -1e5 as values."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        # argparse takes "-inf" or "-1e5" for an option and answers "expected one argument".
        self._negative_number_matcher = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|infinity|nan)$",
                                                   re.IGNORECASE)

    def error(self, message):
        """Print ``gaitdata: error: ...`` on one line and exit with status 2."""
        self.exit(2, f"gaitdata: error: {message} (see `{self.prog} --help`)\n")


def build_parser(*, command: str | None = None) -> argparse.ArgumentParser:
    """The argument parser with every sub-command, or with ``command``'s alone.

    With ``command`` (a name of `RUNTIME_COMMANDS` or `PIPELINE_COMMANDS`) only that command's
    module is imported, so that e.g. ``gaitdata params`` needs no planner and no pipeline.
    """
    parser = _Parser(
        prog="gaitdata",
        description="Gait parameters and joint trajectories for limb-moving pedestrian mannequins, "
                    "from published and measured gait data (after Yi et al. 2013).",
    )
    parser.add_argument("--version", action="version", version=f"gaitdata {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in RUNTIME_COMMANDS:
        if command is None or command == name:
            importlib.import_module(f"{__name__}.{name}").add_command(sub)
    if command is None:
        _pipeline_commands(sub, tuple(PIPELINE_COMMANDS))
    elif command in PIPELINE_COMMANDS:
        _pipeline_commands(sub, (command,))
    return parser


def _pipeline_commands(sub, names: tuple[str, ...]) -> None:
    """Register the pipeline's commands ``names``, or stand-ins that say what the pipeline needs."""
    try:
        from ..pipeline import cli as pipeline_cli
    except PipelineUnavailableError as exc:
        reason = str(exc)
    except ImportError as exc:  # the pipeline extra is not installed
        reason = (f"the pipeline needs the 'pipeline' extra ({exc.name} is missing): "
                  "pip install 'gaitdata[pipeline]' in a source checkout")
    else:
        for name in names:
            pipeline_cli.add_command(sub, name)
        return
    for name in names:
        p = sub.add_parser(name, help=f"{PIPELINE_COMMANDS[name]} (needs a source checkout)", add_help=True)
        p.add_argument("rest", nargs=argparse.REMAINDER, help=argparse.SUPPRESS)
        p.set_defaults(func=_unavailable(name, reason))


def _unavailable(name: str, reason: str):
    def run(args) -> int:
        raise PipelineUnavailableError(f"`gaitdata {name}` is not available here: {reason}")
    return run


class _Terminated(KeyboardInterrupt):
    """SIGTERM or SIGHUP, handled like Ctrl-C: every open write is abandoned and its temporary file removed.

    A `KeyboardInterrupt` so that asyncio (nbclient's loop in ``reproduce``) passes it on from a
    task or callback, as it does Ctrl-C: any other exception raised there by the handler is kept
    in the task or logged, and the run would go on.
    """

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


#: Commands that check documents with jsonschema (``reproduce`` through nbformat too).
_JSONSCHEMA_COMMANDS = frozenset({"validate", "export", "reproduce"})


def _prepare_own_process(command: str | None) -> None:
    """What only a process that is this command may do: jsonschema without its IRI grammar (~2.4 CPU-s).

    See `gaitdata.pipeline._jsonschema`; a caller of `main` in its own process keeps its jsonschema.
    """
    if command in _JSONSCHEMA_COMMANDS:
        try:
            from ..pipeline._jsonschema import import_for_a_command
        except (ImportError, PipelineUnavailableError):  # no pipeline here: the command checks without jsonschema
            return
        import_for_a_command()


#: Signals that end a run cleanly (temporary files removed, old files kept), with their exit status
#: (128 + the signal's number, as the shell reports a process killed by it) and what the message says.
_ENDING_SIGNALS = {signal.SIGTERM: (143, "terminated"), signal.SIGHUP: (129, "hung up")}


def _on_ending_signal(signum, frame):
    raise _Terminated(signum)


def _install_signal_handlers() -> dict:
    """Handle SIGTERM and SIGHUP like Ctrl-C (in the main thread only, where Python allows handlers)."""
    if threading.current_thread() is not threading.main_thread():
        return {}
    return {number: signal.signal(number, _on_ending_signal) for number in _ENDING_SIGNALS}


def _tolerant_streams() -> None:
    """Let stdout and stderr print any path, escaping what they cannot encode (non-ASCII on an ASCII terminal).

    Otherwise the last line (``wrote café.csv``) fails after the work was done.
    """
    for stream in (sys.stdout, sys.stderr):
        reconfigure = getattr(stream, "reconfigure", None)
        if reconfigure is not None:
            try:
                reconfigure(errors="backslashreplace")
            except (ValueError, OSError):  # pragma: no cover - a closed or exotic stream
                pass


def _error(message: str, status: int) -> int:
    print(f"gaitdata: error: {message}", file=sys.stderr)
    return status


def _finish_stdout() -> None:
    """Flush stdout now, so that a full or closed output is reported here rather than at exit."""
    sys.stdout.flush()


def main(argv: list[str] | None = None) -> int:
    """Run the command line; return the exit status.

    Statuses: 0 done; 1 a data, file or domain problem; 2 a usage problem (argparse's own errors
    and `InputValueError`); 130 interrupted (Ctrl-C); 143 terminated (SIGTERM); 129 hung up (SIGHUP).
    Errors are one line on stderr, never a traceback; an interrupted or failed write leaves the
    previous file as it was.
    """
    previous = _install_signal_handlers()
    _tolerant_streams()
    try:
        words = sys.argv[1:] if argv is None else argv
        if argv is None:  # this process's own command line (the console script, ``python -m gaitdata``)
            _prepare_own_process(command_of(words))
        # Only the command that runs is imported; without one (`--help`, a typo) every command is listed.
        parser = build_parser(command=command_of(words))
        args = parser.parse_args(words)
        with warnings_said_once():
            status = int(args.func(args) or 0)
        _finish_stdout()
        return status
    except GaitDataError as exc:
        return _error(str(exc), 2 if isinstance(exc, InputValueError) else 1)
    except BrokenPipeError:  # output piped into e.g. `head`
        _silence_stdout()
        return 0
    except OSError as exc:  # stdout on a full device, and any OS problem not met by the writers
        _silence_stdout()
        return _error(f"cannot write {exc.filename or 'the output'}: {describe_os_error(exc)}", 1)
    except ImportError as exc:  # a pipeline command in an install without the pipeline extra
        return _error(f"this command needs the 'pipeline' extra ({exc.name} is not installed): "
                      "pip install 'gaitdata[pipeline]' in a source checkout", 1)
    except MemoryError:
        return _error("not enough memory for this request; setpoints are planned and written in blocks, so "
                      "even one block did not fit: free memory, or ask for fewer samples", 1)
    except _Terminated as ended:
        status, what = _ENDING_SIGNALS[signal.Signals(ended.signum)]
        print(f"gaitdata: {what}; files already written are left as they were", file=sys.stderr)
        return status
    except KeyboardInterrupt:
        print("gaitdata: interrupted; files already written are left as they were", file=sys.stderr)
        return 130
    except Exception as exc:  # a bug: still one line (and the traceback on request), files left as they were
        if os.environ.get("GAITDATA_DEBUG"):
            raise
        return _error(f"internal error {type(exc).__name__}: {exc}; files already written are left as they were "
                      "(set GAITDATA_DEBUG=1 for the traceback, and please report it)", 1)
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler)


def _silence_stdout() -> None:
    """Point stdout at /dev/null so that the interpreter's final flush cannot fail again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):
        pass
