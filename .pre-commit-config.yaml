# pre-commit hooks: `pip install pre-commit && pre-commit install` once per clone (CONTRIBUTING.md).
# Local hooks with pinned PyPI packages: pre-commit builds their environments from PyPI alone
# (no hook repository to clone). Keep the pins in step with what .ci/setup installs.
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: ruff check --force-exclude
        language: python
        additional_dependencies: ["ruff==0.17.7"]
        types_or: [python, pyi]
        require_serial: true
      - id: ruff-format
        name: ruff format
        entry: ruff format --force-exclude
        language: python
        additional_dependencies: ["ruff==0.17.7"]
        types_or: [python, pyi]
        require_serial: true
      - id: fortitude
        name: fortitude check (Fortran)
        entry: fortitude check
        language: python
        additional_dependencies: ["fortitude-lint==0.10.0"]
        files: ^fortran/.*\.f90$
