"""The two install routes (pip: pyproject.toml, conda: environment.yml) and the README stay in step."""

import re
from pathlib import Path

import yaml

try:
    import tomllib
except ImportError:  # Python 3.10
    import tomli as tomllib
from packaging.requirements import Requirement

ROOT = Path(__file__).resolve().parents[1]


def _pyproject():
    data = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    reqs = [Requirement(r) for r in data["dependencies"] + data["optional-dependencies"]["test"]]
    return {r.name.lower(): r for r in reqs}


def _environment():
    env = yaml.safe_load((ROOT / "environment.yml").read_text())
    assert env["channels"] == ["conda-forge"]
    found = {}
    for dep in env["dependencies"]:
        items = dep["pip"] if isinstance(dep, dict) else [dep]
        for item in items:
            if item.startswith("-e"):
                continue
            name = re.split(r"[<>=!\[ ]", item, maxsplit=1)[0].lower()
            found.setdefault(name, []).append(item)
    return found


def test_conda_and_pip_routes_list_the_same_packages_and_bounds():
    pip = _pyproject()
    conda = _environment()
    conda.pop("python")
    conda.pop("pip")
    assert set(pip) == set(conda), (
        f"only in pyproject: {set(pip) - set(conda)}; only in environment.yml: {set(conda) - set(pip)}"
    )
    for name, req in pip.items():
        specs = {str(s) for s in req.specifier}
        for item in conda[name]:
            got = {s.strip() for s in re.findall(r"[<>=!]=?[^,\s]+", item)}
            assert got == specs, f"{name}: pyproject says {specs}, environment.yml says {item}"


def test_python_floor_matches():
    data = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    env = yaml.safe_load((ROOT / "environment.yml").read_text())
    assert f"python{data['requires-python']}" in env["dependencies"]


def test_readme_quick_start_commands_exist_and_ci_runs_the_test_command():
    readme = (ROOT / "README.md").read_text()
    assert "./workbook\n" in readme and "./workbook test\n" in readme
    ci = (ROOT / ".ci" / "run").read_text()
    assert "\n./workbook test\n" in ci
    assert (ROOT / "workbook").stat().st_mode & 0o111, "workbook must be executable"
