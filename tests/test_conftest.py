"""tests/conftest.py's marking of the tests that start a process: the text check that spares parsing marks the same."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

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



class _Item:
    """What the collection hook reads and sets of a collected test (a stand-in for a pytest item)."""

    def __init__(self, path: Path, function):
        self.path, self.function, self.fixturenames = path, function, []
        self.nodeid, self.markers = f"{path.name}::{function.__name__}", []

    def get_closest_marker(self, name):
        return next((m for m in self.markers if m.name == name), None)

    def add_marker(self, marker):
        self.markers.append(marker.mark)


def test_the_marker_is_set_when_the_run_selects_by_it(process_rule_parts, tmp_path):
    """``-m``/``-k`` naming ``spawns_process`` set the marker; a run that does not select by it skips the parse."""

    def config(**options):
        return SimpleNamespace(getoption=lambda name, default=None: options.get(name, default))

    selects = process_rule_parts.selects_by_process
    assert selects(config(markexpr="not spawns_process")) and selects(config(keyword="spawns_process and cli"))
    assert not selects(config(markexpr="", keyword="")) and not selects(config(markexpr="hypothesis"))
    assert not selects(config())
    probe = tmp_path / "test_probe.py"
    probe.write_text("import subprocess\n\ndef test_starts():\n    subprocess.run(['true'])\n\n"
                     "def test_quiet():\n    pass\n", encoding="utf-8")

    def test_starts():
        pass

    def test_quiet():
        pass

    for options, marked in (({"markexpr": "not spawns_process"}, ["test_probe.py::test_starts"]), ({}, [])):
        items = [_Item(probe, test_starts), _Item(probe, test_quiet)]
        process_rule_parts.modify_items(config(**options), items)
        assert [i.nodeid for i in items if i.get_closest_marker("spawns_process")] == marked, options
        assert all(i.get_closest_marker("xdist_group") for i in items)  # the groups are set either way
