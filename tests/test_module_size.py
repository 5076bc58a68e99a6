"""The house keeps every module of the package at 600 lines or fewer (a longer one is split by concept)."""

from __future__ import annotations

from pathlib import Path

#: Most lines of one module (CONTRIBUTING: one module per concept).
MAX_LINES = 600
SRC = Path(__file__).resolve().parents[1] / "src" / "gaitdata"


def test_no_module_is_longer_than_600_lines():
    """Every ``src/gaitdata/**/*.py`` has at most `MAX_LINES` lines."""
    lengths = {path.relative_to(SRC).as_posix(): len(path.read_text(encoding="utf-8").splitlines())
               for path in SRC.rglob("*.py")}
    assert len(lengths) > 50   # the package's modules were found
    assert not {name: n for name, n in lengths.items() if n > MAX_LINES}
