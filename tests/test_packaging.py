"""Packaging: the two install routes (pip: pyproject.toml, conda: environment.yml) and the README stay
in step; the wheel and the sdist carry the workbook, install into a fresh environment and work there."""

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import sysconfig
import tarfile
import time
import urllib.request
import zipfile
from pathlib import Path

import pytest
import yaml

try:
    import tomllib
except ImportError:  # Python 3.10
    import tomli as tomllib
from packaging.requirements import Requirement
from packaging.version import Version

from tpskin.labsettings import KERNEL_CONNECTION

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


# ------------------------------------------------------------------------- the wheel and the sdist

SETUPTOOLS_FLOOR = "77.0.1"
#: Where .ci/run puts the floor's wheel (no download at test time).
WHEELS = ROOT / ".ci" / "wheels"
#: The sdist's own tests run inside the fresh environment: the fast part of the suite (about 45 s on
#: 2 cores), without the notebooks, the browser, these packaging tests and the real JupyterLab launch
#: of tests/test_cli.py (the wheel's test launches one).
SDIST_TESTS = [
    "tests/test_packaging.py",
    "tests/test_layout.py",
    "tests/test_style.py",
    "tests/test_edition.py",
    "tests/test_cli.py",
    "tests/test_assets.py",
    "tests/test_off.py",
    "tests/test_doctor.py",
]


def test_every_subpackage_is_listed_in_pyproject():
    """pyproject.toml lists the packages by hand (the workbook's data folders need it): none forgotten."""
    listed = set(
        tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"]
    )
    found = {
        ".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "tpskin").rglob("__init__.py")
    }
    assert found <= listed, f"add to [tool.setuptools] packages: {sorted(found - listed)}"


def test_license_file_matches_pyproject():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert project["license"] == "MIT" and project["license-files"] == ["LICENSE"]
    text = (ROOT / "LICENSE").read_text()
    assert (
        text.startswith("MIT License\n") and "Permission is hereby granted, free of charge" in text
    )


def test_build_floor_is_the_documented_one():
    data = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert data["build-system"]["requires"] == [f"setuptools>={SETUPTOOLS_FLOOR}"]
    assert f"setuptools>={SETUPTOOLS_FLOOR}" in data["project"]["optional-dependencies"]["test"]
    assert f"setuptools=={SETUPTOOLS_FLOOR}" in (ROOT / ".ci" / "run").read_text()


def _run(cmd, *, cwd, env=None, timeout=900, ok=(0,)):
    result = subprocess.run(
        [str(c) for c in cmd], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout
    )
    assert result.returncode in ok, (
        f"{' '.join(map(str, cmd))} exited {result.returncode}\n"
        f"{result.stdout[-5000:]}\n{result.stderr[-5000:]}"
    )
    return result


_NOT_SOURCE = shutil.ignore_patterns(
    ".git", ".venv", "__pycache__", "*.egg-info", "build", "dist", "work", "tpskin-work", ".node", ".nbgrader",
    "_data", "_artifacts", "wheels", ".pytest_cache", ".ruff_cache", ".hypothesis", "tpskin-demo",
)  # fmt: skip


def _source_copy(dest):
    """The repository's files (tracked, or new and not ignored), copied to ``dest``: a clean tree."""
    if (ROOT / ".git").exists() and shutil.which("git"):
        listed = _run(["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=ROOT).stdout
        for name in filter(None, listed.split("\0")):
            if (ROOT / name).is_file():
                (dest / name).parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(ROOT / name, dest / name)
    else:
        shutil.copytree(ROOT, dest, ignore=_NOT_SOURCE, symlinks=True)
    return dest


def _dependencies_view(dest):
    """The running environment's packages without tpskin, for fresh environments to see.

    Installing numpy, VTK and JupyterLab again (about 1.2 GB) for each fresh environment would take
    minutes and the network; the environments see these through a .pth file instead, and get tpskin
    itself only from the wheel under test.
    """
    dest.mkdir()
    for site in dict.fromkeys(sysconfig.get_paths()[k] for k in ("purelib", "platlib")):
        for entry in Path(site).iterdir():
            if "tpskin" in entry.name.lower() or (dest / entry.name).exists():
                continue  # tpskin's dist-info and editable-install hooks, or the other lib's copy
            (dest / entry.name).symlink_to(entry)
    return dest


def _fresh_venv(path, view):
    """A virtual environment with no pip and no tpskin, seeing the dependencies in ``view``."""
    _run([sys.executable, "-m", "venv", "--without-pip", path], cwd=path.parent)
    python = path / "bin" / "python"
    site = _run(
        [python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], cwd=path
    )
    pth = Path(site.stdout.strip()) / "_tpskin_test_dependencies.pth"
    pth.write_text(f"import site; site.addsitedir({str(view)!r})\n")
    for program in Path(sysconfig.get_paths()["scripts"]).iterdir():  # compiled ones: ruff
        if program.is_file() and program.read_bytes()[:2] != b"#!" and "tpskin" not in program.name:
            if not (python.parent / program.name).exists():
                (python.parent / program.name).symlink_to(program)
    return python


def _pip_install(python, wheel, cwd):
    """pip (this environment's) installs ``wheel`` into ``python``'s environment, offline."""
    _run(
        [sys.executable, "-m", "pip", "--python", python, "install", "-q", "--no-index", wheel],
        cwd=cwd,
        env=_clean_env(),  # no PYTHONPATH: pip must not take another tpskin for this one
    )


def _clean_env(**extra):
    """This environment's variables without PYTHONPATH; Jupyter's data files (JupyterLab's pages, the
    widgets' extensions) found where the dependencies' installation put them, as the .pth finds their code."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    share = Path(sysconfig.get_paths()["data"]) / "share" / "jupyter"
    env["JUPYTER_PATH"] = os.pathsep.join(filter(None, [str(share), env.get("JUPYTER_PATH")]))
    env.setdefault("JUPYTERLAB_DIR", str(share / "lab"))
    return {**env, **extra}


def _build_wheel(python, source, out, cwd):
    _run(
        [python, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation", "--no-index"]
        + ["-w", out, source],
        cwd=cwd,
    )
    (wheel,) = Path(out).glob("tpskin-*.whl")
    return wheel


def _build_sdist(python, source, out):
    code = (
        "import sys; from setuptools.build_meta import build_sdist; print(build_sdist(sys.argv[1]))"
    )
    name = _run([python, "-c", code, out], cwd=source).stdout.strip().splitlines()[-1]
    return Path(out) / name


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """The wheel and the sdist built from a clean copy of the repository, and a wheel built from the
    unpacked sdist (what pip does when it installs an sdist). Prints what each step cost."""
    import setuptools

    if Version(setuptools.__version__) < Version(SETUPTOOLS_FLOOR):
        pytest.fail(
            f"setuptools {setuptools.__version__} cannot build tpskin (needs >={SETUPTOOLS_FLOOR}): "
            "install the test extras, pip install -e '.[test]'"
        )
    tmp = tmp_path_factory.mktemp("packaging")
    times, start = {}, time.perf_counter()
    source = _source_copy(tmp / "source")
    times["copy"] = time.perf_counter() - start
    wheel = _build_wheel(sys.executable, source, tmp / "dist", tmp)
    times["wheel"] = time.perf_counter() - start - sum(times.values())
    sdist = _build_sdist(sys.executable, source, tmp / "dist")
    with tarfile.open(sdist) as tar:
        tar.extractall(tmp / "unpacked", filter="data")
    (unpacked,) = (tmp / "unpacked").iterdir()
    from_sdist = _build_wheel(sys.executable, unpacked, tmp / "from-sdist", tmp)
    times["sdist and its wheel"] = time.perf_counter() - start - sum(times.values())
    view = _dependencies_view(tmp / "dependencies")
    print("packaging build:", ", ".join(f"{k} {v:.1f} s" for k, v in times.items()))
    return {
        "wheel": wheel,
        "sdist": sdist,
        "unpacked": unpacked,
        "from_sdist": from_sdist,
        "view": view,
    }


def _workbook_notebooks():
    return sorted(p.name for p in (ROOT / "notebooks").glob("[0-9][0-9]-*.ipynb"))


@pytest.mark.packaging
def test_wheel_carries_the_package_the_notebooks_the_assets_and_the_license(built):
    names = set(zipfile.ZipFile(built["wheel"]).namelist())
    modules = {str(p.relative_to(ROOT)) for p in (ROOT / "tpskin").rglob("*.py")}
    assert modules <= names, f"modules missing from the wheel: {sorted(modules - names)}"
    data = "tpskin/_workbook/"
    notebooks = sorted(n.rsplit("/", 1)[1] for n in names if n.startswith(data + "notebooks/"))
    assert notebooks == _workbook_notebooks()
    for asset in ("cube.off", "tetrahedron.off", "cylinder.off", "character.off", "character.json"):
        assert f"{data}assets/{asset}" in names
    assert "tpskin-0.1.0.dist-info/licenses/LICENSE" in names
    assert not [n for n in names if n.startswith(("tests/", "conftest")) or "__pycache__" in n]
    metadata = zipfile.ZipFile(built["wheel"]).read("tpskin-0.1.0.dist-info/METADATA").decode()
    assert "License-Expression: MIT" in metadata and "License-File: LICENSE" in metadata


@pytest.mark.packaging
def test_sdist_carries_what_its_tests_and_the_readme_need(built):
    with tarfile.open(built["sdist"]) as tar:
        names = {n.split("/", 1)[1] for n in tar.getnames() if "/" in n}
    needed = ["LICENSE", "README.md", "environment.yml", "conftest.py", "workbook", ".ci/run"]
    needed += ["tests/conftest.py", "tests/labdriver.py", ".pre-commit-config.yaml"]
    needed += [f"notebooks/{n}" for n in _workbook_notebooks()]
    needed += [str(p.relative_to(ROOT)) for p in (ROOT / "binder").iterdir()]
    readme = (ROOT / "README.md").read_text()
    needed += re.findall(r"\]\(((?:docs|binder)/[^)#]+)\)", readme)  # files the README links to
    assert not [n for n in needed if n not in names], "missing from the sdist"
    assert not [n for n in names if n.startswith((".git/", ".venv/", ".ci/wheels/", "work/"))]
    assert not [n for n in names if "__pycache__" in n or n.endswith(".pyc")]


@pytest.mark.packaging
def test_a_fresh_environment_with_the_wheel_opens_the_student_edition(built, tmp_path):
    """Only the wheel installed: tpskin lab makes ./tpskin-work from the packaged notebooks, opens
    00-start-here (a real JupyterLab), and tpskin release and the assets work from the package."""
    python = _fresh_venv(tmp_path / "venv", built["view"])
    _pip_install(python, built["wheel"], tmp_path)
    bin_dir, home = python.parent, tmp_path / "student"
    home.mkdir()
    env = _clean_env(HOME=str(home), XDG_CACHE_HOME=str(home / ".cache"))
    where = _run(
        [python, "-c", "import tpskin, tpskin.assets as a; print(tpskin.__file__); "
         "print(a.path('cube')); print(a.character().skeleton.n_bones)"],
        cwd=home, env=env,
    ).stdout.split()  # fmt: skip
    package = Path(where[0]).parent
    assert package.is_relative_to(tmp_path / "venv"), where
    assert Path(where[1]) == package / "_workbook" / "assets" / "cube.off" and where[2] == "19"
    dry = _run([bin_dir / "tpskin", "lab", "--dry-run"], cwd=home, env=env).stdout
    work = home / "tpskin-work"
    assert sorted(p.name for p in work.glob("*.ipynb")) == _workbook_notebooks()
    assert "BEGIN SOLUTION" not in (work / "01-surfaces-and-off.ipynb").read_text()
    assert "/lab/tree/00-start-here.ipynb?token=" in dry and str(work) in dry
    out = _run([bin_dir / "tpskin", "release", "out"], cwd=home, env=env).stdout
    assert out.count("wrote ") == len(_workbook_notebooks())
    again = _run(
        [bin_dir / "tpskin", "release", "out", "--only-missing"], cwd=home, env=env, ok=(1,)
    )
    assert "nothing to add" in again.stderr
    _open_00_start_here(bin_dir / "tpskin", home, env)
    assert not list(package.rglob("*.tmp")) and not (package / "_workbook" / "work").exists()


def _open_00_start_here(tpskin, cwd, env):
    """tpskin lab for real: the address it prints serves 00-start-here from ./tpskin-work."""
    process = subprocess.Popen(
        [tpskin, "lab", "--no-browser"], cwd=cwd, env=env, text=True, start_new_session=True,
        stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    try:
        deadline, url = time.monotonic() + 120, None
        while time.monotonic() < deadline and url is None:
            line = process.stdout.readline()
            if not line:
                break
            url = line.split()[-1] if line.startswith("tpskin: open http") else None
        assert url and "/lab/tree/00-start-here.ipynb?token=" in url, url
        base, token = url.split("/lab/tree/")[0], url.split("token=")[1]
        api = f"{base}/api/contents/00-start-here.ipynb?token={token}"
        with urllib.request.urlopen(api, timeout=30) as answer:
            model = json.loads(answer.read())
        assert model["path"] == "00-start-here.ipynb"
        assert model["content"]["metadata"]["tpskin"]["edition"] == "student"
    finally:
        os.killpg(process.pid, signal.SIGTERM)
        process.wait(timeout=30)
        process.stdout.close()


@pytest.mark.packaging
def test_the_sdist_installs_and_passes_its_own_tests(built, tmp_path):
    python = _fresh_venv(tmp_path / "venv", built["view"])
    _pip_install(python, built["from_sdist"], tmp_path)
    env = _clean_env(HOME=str(tmp_path), XDG_CACHE_HOME=str(tmp_path / ".cache"))
    out = _run([python.parent / "tpskin", "release", tmp_path / "out"], cwd=tmp_path, env=env)
    assert out.stdout.count("wrote ") == len(_workbook_notebooks())
    start = time.perf_counter()
    result = _run(
        [python, "-m", "pytest", *SDIST_TESTS, "-q", "-p", "no:cacheprovider"]
        + ["-m", "not notebooks and not browser and not packaging"]
        + ["--deselect", "tests/test_cli.py::test_lab_launches_for_real_and_says_where_last"],
        cwd=built["unpacked"],
        env=env,
    )
    summary = result.stdout.strip().splitlines()[-1]
    print(
        f"the sdist's tests ({len(SDIST_TESTS)} files): {summary} in {time.perf_counter() - start:.0f} s"
    )
    assert " passed" in summary and not re.search(r"\d+ (failed|errors?)\b", summary), summary


@pytest.mark.packaging
def test_the_setuptools_floor_builds_the_wheel_and_the_sdist(tmp_path):
    """The build-system floor, for real: a fresh environment with only setuptools==floor builds both."""
    found = sorted(WHEELS.glob(f"setuptools-{SETUPTOOLS_FLOOR}-*.whl"))
    if not found:
        message = f"no setuptools {SETUPTOOLS_FLOOR} wheel in {WHEELS} (.ci/run downloads it)"
        if os.environ.get("CI") == "true":
            pytest.fail(message)
        pytest.skip(message)
    venv = tmp_path / "venv"
    _run([sys.executable, "-m", "venv", "--without-pip", venv], cwd=tmp_path)
    python = venv / "bin" / "python"
    _run(
        [sys.executable, "-m", "pip", "--python", python, "install", "-q", "--no-index"]
        + ["--find-links", WHEELS, f"setuptools=={SETUPTOOLS_FLOOR}"],
        cwd=tmp_path,
    )
    source = _source_copy(tmp_path / "source")
    env = _clean_env()
    assert _run([python, "-c", "import setuptools; print(setuptools.__version__)"], cwd=tmp_path,
                env=env).stdout.strip() == SETUPTOOLS_FLOOR  # fmt: skip
    wheel = _run(
        [sys.executable, "-m", "pip", "--python", python, "wheel", "-q", "--no-deps"]
        + ["--no-build-isolation", "--no-index", "-w", tmp_path / "dist", source],
        cwd=tmp_path,
        env=env,
    )
    assert wheel.returncode == 0
    (built_wheel,) = (tmp_path / "dist").glob("tpskin-*.whl")
    assert (
        "tpskin/_workbook/notebooks/00-start-here.ipynb" in zipfile.ZipFile(built_wheel).namelist()
    )
    assert _build_sdist(python, source, tmp_path / "dist").name == "tpskin-0.1.0.tar.gz"


# ------------------------------------------------------------------------- Binder and pre-commit

BINDER = ROOT / "binder"


def test_binder_environment_is_pyprojects_dependencies_from_pypi():
    from importlib.metadata import PackageNotFoundError, version

    env = yaml.safe_load((BINDER / "environment.yml").read_text())
    assert env["channels"] == ["conda-forge"]
    conda = [d for d in env["dependencies"] if isinstance(d, str)]
    (pip,) = [d["pip"] for d in env["dependencies"] if isinstance(d, dict)]
    python = next(d for d in conda if d.startswith("python="))
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    from packaging.specifiers import SpecifierSet

    assert python.split("=", 1)[1] in SpecifierSet(project["requires-python"])
    assert sorted(conda) == sorted([python, "pip"]), "everything else comes from PyPI (VTK's wheel)"
    wanted = sorted(str(Requirement(r)) for r in project["dependencies"])
    assert sorted(str(Requirement(r)) for r in pip) == wanted
    missing = []
    for text in pip:  # each was installed here from PyPI: the name exists there
        try:
            version(Requirement(text).name)
        except PackageNotFoundError:
            missing.append(text)
    assert not missing


def test_binder_system_packages_exist_in_the_distribution():
    names = [
        line.strip()
        for line in (BINDER / "apt.txt").read_text().splitlines()
        if line.strip() and not line.startswith("#")
    ]
    ci = (ROOT / ".ci" / "run").read_text()
    assert all(f" {n} " in ci or f" {n}\n" in ci for n in names), "apt.txt and .ci/run disagree"
    if shutil.which("apt-cache") is None:
        if os.environ.get("CI") == "true":
            pytest.fail("apt-cache is needed to check binder/apt.txt")
        pytest.skip("no apt-cache here to check binder/apt.txt against")
    result = subprocess.run(["apt-cache", "show", *names], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    found = set(re.findall(r"^Package: (\S+)$", result.stdout, flags=re.M))
    assert set(names) <= found, f"not in the package lists: {sorted(set(names) - found)}"


def test_binder_scripts_parse_and_open_the_student_edition():
    post_build, start = (BINDER / "postBuild").read_text(), (BINDER / "start").read_text()
    for script in ("postBuild", "start"):
        assert (BINDER / script).stat().st_mode & 0o111, f"binder/{script} must be executable"
        _run(["bash", "-n", BINDER / script], cwd=ROOT)
    assert "pip install --no-deps" in post_build and "\nrm -rf notebooks\n" in post_build
    assert '"default_url": "/lab/tree/work/00-start-here.ipynb"' in post_build
    # the server Binder starts sends the kernel's messages without Nagle's wait, as `tpskin lab`'s does
    config = json.loads(post_build.split("<<'JSON'\n")[1].split("\nJSON")[0])
    assert config["ServerApp"]["kernel_websocket_connection_class"] == KERNEL_CONNECTION
    assert 'work="${TPSKIN_WORKDIR:-$HOME/work}"' in start and 'exec "$@"' in start
    readme = (ROOT / "README.md").read_text()
    assert "?urlpath=lab/tree/work/00-start-here.ipynb" in readme and "mybinder.org/badge" in readme


def test_binder_start_run_locally_makes_the_student_edition_and_opens_it(tmp_path):
    env = _clean_env(HOME=str(tmp_path))
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env['PATH']}"  # this tpskin
    env["PYTHONPATH"] = os.environ.get("PYTHONPATH", "")  # the tpskin under test, when set
    first = _run([BINDER / "start", "--dry-run"], cwd=tmp_path, env=env)
    work = tmp_path / "work"
    assert (
        "would open http://localhost:" in first.stdout
        and "/lab/tree/00-start-here.ipynb" in first.stdout
    )
    assert sorted(p.name for p in work.glob("*.ipynb")) == _workbook_notebooks()
    for path in work.glob("*.ipynb"):
        text = path.read_text()
        assert "BEGIN SOLUTION" not in text and '"edition": "student"' in text, path.name
    mine = work / "01-surfaces-and-off.ipynb"
    mine.write_text(mine.read_text().replace("YOUR CODE HERE", "my own work"))
    # as Binder runs it: the server's command comes last; the student's work is kept
    again = _run([BINDER / "start", "sh", "-c", "echo server starts"], cwd=tmp_path, env=env)
    assert again.stdout.strip() == "server starts" and "my own work" in mine.read_text()


def test_pre_commit_hooks_run_the_projects_own_tools():
    config = yaml.safe_load((ROOT / ".pre-commit-config.yaml").read_text())
    hooks = {h["id"]: h for repo in config["repos"] for h in repo["hooks"]}
    assert {"ruff-check", "ruff-format", "tpskin-tidy", "check-added-large-files"} <= set(hooks)
    assert re.search(hooks["tpskin-tidy"]["files"], "notebooks/07-collapsing-elbow.ipynb")
    assert hooks["check-added-large-files"]["additional_dependencies"] == [
        "pre-commit-hooks==6.0.0"
    ]
    bin_dir = Path(sys.executable).parent
    for hook in (
        "ruff-check",
        "ruff-format",
        "tpskin-tidy",
    ):  # language: system, from this environment
        command = hooks[hook]["entry"].split()[0]
        assert (bin_dir / command).exists() or shutil.which(command), f"{hook}: no {command}"
    biggest = max((p.stat().st_size, p) for p in (ROOT / "assets").iterdir())
    assert biggest[0] < 500_000, f"{biggest[1]} is over the large-file guard's 500 KB"
