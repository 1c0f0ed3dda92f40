# pre-commit install   (once per clone; the hook then runs on every commit)
# The hook runs the ruff of the project's environment (the ``test`` extra
# pins it), so a commit is checked by the same ruff and rules as CI.
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff check
        entry: python -m ruff check --force-exclude
        language: system
        types: [python]
