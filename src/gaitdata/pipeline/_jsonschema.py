"""jsonschema imported for a gaitdata command's own process, without the IRI grammar it never uses.

``import jsonschema`` imports its format checks, and those import ``rfc3987_syntax`` when it is
installed (it comes with jupyter: jupyter-events asks for ``jsonschema[format-nongpl]``), which
builds a Lark grammar of RFC 3987 at import: about 2.4 of the 2.6 CPU-s ``import jsonschema`` takes
on the project's shared 2-core test machine (``python -X importtime -c "import jsonschema"``,
jsonschema 4.26, rfc3987-syntax 1.1). Every ``gaitdata validate``, ``export`` and ``reproduce``
paid it (nbformat imports jsonschema too), for a check no command makes: the
coefficient schema has no ``format`` keyword and is checked without a format checker.

So a command, in its own process only, imports jsonschema with ``rfc3987_syntax`` hidden: jsonschema
then leaves out its ``iri`` and ``iri-reference`` format checks, as it does where rfc3987-syntax is
not installed. A library call in someone else's process (a notebook, a test) imports jsonschema as
usual: hiding a module there would change their format checks.
"""

from __future__ import annotations

import sys

__all__ = ["import_for_a_command"]

#: The module whose import builds the grammar.
_GRAMMAR_MODULE = "rfc3987_syntax"


def import_for_a_command() -> None:
    """Import jsonschema without its IRI format checks, unless it (or the grammar module) is imported already.

    Call it first thing in a command's own process. A missing jsonschema is not an error here: the
    command's own import of it says what is missing.
    """
    if "jsonschema" in sys.modules or _GRAMMAR_MODULE in sys.modules:
        return
    sys.modules[_GRAMMAR_MODULE] = None  # type: ignore[assignment]  # its import raises ImportError: skipped
    try:
        import jsonschema  # noqa: F401
    except ImportError:
        pass
    finally:
        del sys.modules[_GRAMMAR_MODULE]
