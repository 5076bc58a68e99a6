"""The command line's table of sub-commands (stdlib only, so that reading it imports nothing).

`RUNTIME_COMMANDS` names the runtime's commands, each the module of `gaitdata.cli` whose
``add_command`` registers it; `PIPELINE_COMMANDS` the pipeline's, with their one-line help, which
`gaitdata.pipeline.cli` registers when it can run (a source checkout and the ``pipeline`` extra).
`gaitdata.cli.main` imports only the module of the command it runs.
"""

from __future__ import annotations

__all__ = ["RUNTIME_COMMANDS", "PIPELINE_COMMANDS", "command_of"]

#: Runtime commands, in the order ``gaitdata --help`` lists them: each is ``gaitdata.cli.<name>``.
RUNTIME_COMMANDS = ("params", "trajectory", "scenario", "motors", "table", "validate")

#: Commands that need the pipeline, with their one-line help.
PIPELINE_COMMANDS = {
    "export": "fit from data/raw and write the coefficient JSON",
    "verify-raw": "check every raw file against data/raw/MANIFEST.sha256",
    "audit": "audit Yi et al. 2013 Tables 1 and 2 against the data",
    "reproduce": "execute every notebook headless and write build/ (figures, tables, HTML report)",
}


def command_of(argv: list[str]) -> str | None:
    """The sub-command an argument list runs (its first word that is not an option), if it is a known one.

    ``gaitdata``'s own options (``-h``, ``--version``) take no value, so the first other word is
    the command.
    """
    word = next((a for a in argv if not a.startswith("-")), None)
    return word if word in RUNTIME_COMMANDS or word in PIPELINE_COMMANDS else None
