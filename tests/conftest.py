"""Shared fixtures: small meshes with known answers; one JupyterLab and one Chromium for the browser tests."""

import os
import shutil
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
#: screenshots, JupyterLab's log and the measured times of the browser tests (kept by CI, ignored by git)
BROWSER_ARTIFACTS = ROOT / "tests" / "_artifacts" / "browser"

#: tests/data/make_blender_files.py runs under Blender's Python (bpy), not under pytest
collect_ignore = ["data"]


def _icosahedron():
    t = (1.0 + 5.0**0.5) / 2.0
    v = np.array(
        [
            [-1, t, 0],
            [1, t, 0],
            [-1, -t, 0],
            [1, -t, 0],
            [0, -1, t],
            [0, 1, t],
            [0, -1, -t],
            [0, 1, -t],
            [t, 0, -1],
            [t, 0, 1],
            [-t, 0, -1],
            [-t, 0, 1],
        ],
        dtype=np.float64,
    )
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    f = np.array(
        [
            [0, 11, 5],
            [0, 5, 1],
            [0, 1, 7],
            [0, 7, 10],
            [0, 10, 11],
            [1, 5, 9],
            [5, 11, 4],
            [11, 10, 2],
            [10, 7, 6],
            [7, 1, 8],
            [3, 9, 4],
            [3, 4, 2],
            [3, 2, 6],
            [3, 6, 8],
            [3, 8, 9],
            [4, 9, 5],
            [2, 4, 11],
            [6, 2, 10],
            [8, 6, 7],
            [9, 8, 1],
        ],
        dtype=np.int64,
    )
    return v, f


class PageComm:
    """A widget's comm that records the slider values the kernel sends to the page (no kernel, no
    page): set it as ``widget.comm``."""

    kernel = True
    comm_id = "tpskin-test-page"

    def __init__(self):
        self.values = []

    def send(self, data=None, buffers=None, **_):
        if data.get("method") == "update" and "value" in data.get("state", {}):
            self.values.append(data["state"]["value"])

    def on_msg(self, *_):
        pass

    def close(self, *_, **__):
        pass


@pytest.fixture
def page_comm():
    """A `PageComm`: what a widget's page would be told."""
    return PageComm()


@pytest.fixture
def icosahedron():
    """A unit icosahedron (12 vertices, 20 counter-clockwise faces): vertex normals equal the positions."""
    return _icosahedron()


@pytest.fixture
def tetrahedron():
    """The lecture's tetrahedron: coordinates (0,0,0), (1,0,0), (0,1,0), (0,0,1)."""
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=np.float64)
    f = np.array([[0, 1, 3], [0, 3, 2], [0, 2, 1], [1, 2, 3]], dtype=np.int64)  # as in the lecture
    return v, f


def _chromium_or_skip():
    from labdriver import find_chromium

    if find_chromium() is None:
        if os.environ.get("CI"):
            raise RuntimeError(
                "CI must have Chromium for the browser tests: .ci/run installs Debian's chromium"
            )
        pytest.skip("no Chromium on this machine (Debian: apt-get install chromium)")


# Module-scoped, not session-scoped: a live Playwright's event loop counts as running in this thread,
# so tpskin's figures made by later tests in this process (tests/test_viewer.py) would hand their
# pictures to it; Chromium and its loop stop when the module that used them ends.
@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    """One JupyterLab for every browser test of a module, serving the student edition (what a student
    opens: exercises not done yet). At the end its log must show no kernel restarted or crashed."""
    from labdriver import JupyterLab

    from tpskin.edition import make_student_edition

    _chromium_or_skip()
    root = tmp_path_factory.mktemp("lab")
    (BROWSER_ARTIFACTS / "release-times.txt").unlink(missing_ok=True)  # this run's figures only
    make_student_edition(ROOT / "notebooks", root)
    with JupyterLab(root) as server:
        yield server
        log = server.log_path.read_text()
    BROWSER_ARTIFACTS.mkdir(parents=True, exist_ok=True)
    shutil.copy(server.log_path, BROWSER_ARTIFACTS / "jupyterlab.log")
    assert "KernelRestarter: restarting kernel" not in log and "Segmentation fault" not in log, log[
        -3000:
    ]


@pytest.fixture(scope="module")
def browser():
    """One headless Chromium (a Playwright ``Browser``) for every browser test of a module."""
    from labdriver import chromium

    _chromium_or_skip()
    with chromium() as b:
        yield b


#: fixtures that bring up Chromium, JupyterLab or a JupyterHub: a test that uses one times what a
#: student sees, so it runs in ./workbook test's second pass, with the machine to itself
_NEEDS_THE_MACHINE = {"lab", "browser", "hub_parts"}


def pytest_collection_modifyitems(config, items):
    """Refuse a test that drives Chromium or a hub without the ``alone`` mark: in ``./workbook test``'s
    first pass it would run beside another test, and what it times would be the other's load."""
    unmarked = [
        item.nodeid
        for item in items
        if _NEEDS_THE_MACHINE & set(getattr(item, "fixturenames", ()))
        and item.get_closest_marker("alone") is None
    ]
    if unmarked:
        raise pytest.UsageError(
            f"mark these tests @pytest.mark.alone (they use {sorted(_NEEDS_THE_MACHINE)}): "
            + ", ".join(unmarked[:5])
        )
