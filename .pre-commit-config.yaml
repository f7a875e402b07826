# The checks of `make lint`, run by pre-commit (pip install pre-commit && pre-commit install).
# The versions match requirements-dev.txt and Debian 12's clang-format, so that pre-commit and
# CI agree on every line.
repos:
  - repo: https://github.com/astral-sh/ruff-pre-commit
    rev: v0.17.7
    hooks:
      - id: ruff
      - id: ruff-format
  - repo: local
    hooks:
      - id: clang-format
        name: clang-format (Debian's clang-format, .clang-format)
        entry: clang-format --dry-run -Werror
        language: system
        types_or: [c++]
      - id: mypy
        name: mypy (the package against its stubs, [tool.mypy] in pyproject.toml)
        entry: .venv/bin/mypy
        language: system
        types: [python]
        pass_filenames: false
