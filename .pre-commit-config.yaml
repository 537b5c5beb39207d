# pre-commit (https://pre-commit.com): pip install pre-commit && pre-commit install
# The hooks run the tools of the project's own environment (./workbook test installs ruff and tpskin),
# so they need nothing beyond PyPI and use the same versions as the tests.
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: ruff check --fix
        language: system
        types_or: [python, pyi]
      - id: ruff-format
        name: ruff format
        entry: ruff format
        language: system
        types_or: [python, pyi]
      # Notebook hygiene, by the kit's own rules (tpskin/edition.py, tidy_notebook): the check cells'
      # reference outputs stay (grading compares them), every other output goes; cell ids stay stable.
      - id: tpskin-tidy
        name: notebooks stored tidy (tpskin tidy)
        entry: tpskin tidy
        language: system
        files: ^notebooks/[0-9][0-9]-[^/]*\.ipynb$
      - id: check-added-large-files
        name: no large files (over 500 KB)
        entry: check-added-large-files --maxkb=500
        language: python
        additional_dependencies: ["pre-commit-hooks==6.0.0"]
