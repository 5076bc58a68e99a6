"""The package's version, in one place: the package face, the writers and pyproject.toml (hatch) read it."""

__version__ = "0.2.0"
