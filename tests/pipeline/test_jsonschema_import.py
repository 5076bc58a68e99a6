"""A command's own process imports jsonschema without the IRI grammar; a caller's process keeps its jsonschema."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys

from gaitdata.pipeline import paths

COEFFICIENTS = str(paths.fitted_dir() / "gaitdata-coefficients.json")
#: Whether rfc3987-syntax is installed (the lock installs it, through jupyter-events).
HAS_GRAMMAR = importlib.util.find_spec("rfc3987_syntax") is not None

#: Runs ``gaitdata <words>`` as this process's own command line (``python -m gaitdata``) or as a call of
#: `main` with its words, then says which modules were loaded and whether jsonschema checks "iri".
PROBE = """
import atexit, json, runpy, sys
def said():
    import jsonschema
    print(json.dumps({"modules": sorted(sys.modules), "iri": "iri" in jsonschema.FormatChecker.checkers}),
          file=sys.stderr)
atexit.register(said)
words = json.loads(sys.argv[2])
if sys.argv[1] == "command":
    sys.argv = ["gaitdata", *words]
    runpy.run_module("gaitdata", run_name="__main__")
else:
    from gaitdata.cli import main
    sys.exit(main(words))
"""


def _probe(how: str, *words: str) -> tuple[int, str, dict]:
    result = subprocess.run([sys.executable, "-c", PROBE, how, json.dumps(words)], capture_output=True,
                            text=True, timeout=300)
    *_, said = result.stderr.strip().splitlines()
    return result.returncode, result.stdout, json.loads(said)


def test_validate_as_a_command_imports_jsonschema_without_the_iri_grammar():
    """``gaitdata validate`` in its own process: the full schema check, rfc3987_syntax never imported."""
    code, out, said = _probe("command", "validate", COEFFICIENTS)
    assert code == 0 and "(structure, JSON Schema and hash checked)" in out, out
    assert "jsonschema" in said["modules"] and "rfc3987_syntax" not in said["modules"]
    assert not said["iri"]


def test_main_called_in_a_process_leaves_its_jsonschema_as_it_is():
    """`main` called with its words (someone else's process): jsonschema imported as usual, with its IRI check."""
    code, out, said = _probe("call", "validate", COEFFICIENTS)
    assert code == 0 and "JSON Schema" in out, out
    assert ("rfc3987_syntax" in said["modules"]) == said["iri"] == HAS_GRAMMAR


def test_an_already_imported_jsonschema_is_left_alone():
    """Nothing is hidden or imported again when jsonschema is already there."""
    import jsonschema

    from gaitdata.pipeline import _jsonschema

    before = dict(sys.modules)
    _jsonschema.import_for_a_command()
    assert sys.modules == before and sys.modules["jsonschema"] is jsonschema
