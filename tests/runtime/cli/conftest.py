"""Fixtures of the command line's tests."""

from __future__ import annotations

import json
from pathlib import Path

import pytest


@pytest.fixture
def unreleased(tmp_path, coefficients_path) -> Path:
    """A coefficient file whose values differ from its release (one coefficient edited, the hash recomputed)."""
    from gaitdata import document

    data = json.loads(coefficients_path.read_text(encoding="utf-8"))
    data["models"]["refit"]["populations"]["adult"]["walk"]["parameters"]["step_length_m"]["coefficients"][0] += 1e-3
    data["content_sha256"] = document.content_hash(data)
    path = tmp_path / "local refit.json"
    path.write_bytes(document.canonical_bytes(data))
    return path
