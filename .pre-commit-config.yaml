# pre-commit hooks: the checks the tests run (tests/test_lint.py, tests/test_types.py), before each commit.
# Local hooks: they use the venv's ruff and mypy, the versions requirements.lock pins, and fetch nothing.
# Set up: .venv/bin/pip install -e ".[dev]" && .venv/bin/pre-commit install (see CONTRIBUTING.md).
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff (pyproject.toml [tool.ruff])
        entry: ruff check
        language: system
        types: [python]
        args: [--force-exclude]
      - id: mypy
        name: mypy over the runtime (pyproject.toml [tool.mypy])
        entry: mypy
        language: system
        types: [python]
        pass_filenames: false
