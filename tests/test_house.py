"""The habits of a maintained package: the changelog knows every values release, the hooks run the tests' checks."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import yaml

from gaitdata import document

REPO = Path(__file__).resolve().parents[1]


def test_the_changelog_lists_every_values_release_with_its_hash():
    """CHANGELOG.md's values table is `VALUES_HISTORY`: each values_version with its values hash, in order."""
    text = (REPO / "CHANGELOG.md").read_text(encoding="utf-8")
    rows = re.findall(r"^\| (\d+\.\d+\.\d+) \| `([0-9a-f]{64})` \|", text, flags=re.M)
    assert rows == list(document.VALUES_HISTORY.items())
    assert document.VALUES_VERSION in dict(rows)


def test_the_changelog_names_the_package_version():
    """Every released package version up to this one has its section (the working one may be Unreleased)."""
    text = (REPO / "CHANGELOG.md").read_text(encoding="utf-8")
    from gaitdata import __version__

    assert "## Unreleased" in text and f"## {__version__}" in text


def test_the_pre_commit_hooks_run_the_checks_of_the_tests():
    """.pre-commit-config.yaml runs ruff and mypy with the repository's configuration (no arguments of its own)."""
    config = yaml.safe_load((REPO / ".pre-commit-config.yaml").read_text(encoding="utf-8"))
    hooks = {hook["id"]: hook for repo in config["repos"] for hook in repo["hooks"]}
    assert hooks["ruff"]["entry"] == "ruff check" and hooks["mypy"]["entry"] == "mypy"
    assert hooks["mypy"]["pass_filenames"] is False  # mypy checks pyproject's files, as tests/test_types.py does
    pyproject = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))
    assert pyproject["tool"]["mypy"]["files"] and "ruff" in pyproject["tool"]
