"""tests/conftest.py's marking of the tests that start a process: the text check that spares parsing marks the same."""

from __future__ import annotations

from pathlib import Path

TESTS = Path(__file__).resolve().parent


def test_skipping_the_parse_marks_the_same_functions_in_every_test_file(process_rule_parts):
    """Every file of tests/: what the marking reads equals the always-parsed walk; most files need no parse."""
    files = sorted(TESTS.rglob("*.py"))
    skipped = 0
    for path in files:
        text = path.read_text(encoding="utf-8")
        assert process_rule_parts.spawning_functions(path) == process_rule_parts.spawning_functions_of(text), path
        skipped += not process_rule_parts.may_start_a_process(text)
    # the check does spare work, and files that do start processes are found (conftests among them)
    assert skipped > len(files) / 2
    assert "build" in process_rule_parts.spawning_functions(TESTS / "runtime" / "exports" / "conftest.py")


def test_the_text_check_lets_every_spelling_of_a_start_through(process_rule_parts):
    """A start spelt with parentheses, a line break, a fixture or a non-ASCII name is parsed; plain code is not."""
    starts = {
        "import subprocess\n\ndef f():\n    return (subprocess).run(['true'])\n": {"f"},
        "import os\n\ndef f():\n    os.\\\n        system('true')\n": {"f"},
        "def test_c(cc):\n    pass\n": {"test_c"},
        # Python reads the fullwidth name as ``os`` (NFKC): a non-ASCII file is always parsed
        "import \uff4f\uff53\n\ndef f():\n    return \uff4f\uff53.system('true')\n": {"f"},
    }
    for text, spawning in starts.items():
        assert process_rule_parts.may_start_a_process(text), text
        assert process_rule_parts.spawning_functions_of(text) == spawning, text
    for quiet in ("import os\n\ndef test_env():\n    assert os.environ.get('HOME')\n",
                  "def run():\n    return 'subprocess_run'\n"):
        assert not process_rule_parts.may_start_a_process(quiet), quiet
        assert process_rule_parts.spawning_functions_of(quiet) == frozenset(), quiet
