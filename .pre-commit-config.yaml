# The checks of `make lint`, on each commit: `.venv/bin/pre-commit install` once (after `make install`).
# Local hooks run the venv's ruff and mypy, so the versions and settings (pyproject.toml) are the
# ones `make lint` and CI use. `make format` fixes what ruff reports.
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: .venv/bin/ruff check --force-exclude
        language: system
        types: [python]
        files: ^(sfdpo_sumo|tests|experiments)/
      - id: ruff-format
        name: ruff format --check
        entry: .venv/bin/ruff format --check --force-exclude
        language: system
        types: [python]
        files: ^(sfdpo_sumo|tests|experiments)/
      - id: mypy
        name: mypy (the package)
        entry: .venv/bin/mypy
        language: system
        types: [python]
        files: ^sfdpo_sumo/
        pass_filenames: false
