"""A class on a real JupyterHub: two students, each with their own live view, neither reaching the other's.

JupyterHub with configurable-http-proxy and LocalProcessSpawner (one system user per student, homes closed),
installed by `.ci/run` (tests/hubtools.py says where). Each student logs in through the hub's login page in
headless Chromium, runs a small notebook with one live view and a slider, drags the slider and sees their own
view change while the other's stays as it was. Then the second student tries student 1's view server
through the hub's own proxy path (``/user/<student 2>/proxy/<student 1's port>/ws``, with student 2's hub
cookies) and directly (``ws://127.0.0.1:<port>/ws``, run as student 2), saying wslink's hello with trame's
built-in secret and with a guessed one, then asking for the state, a picture, the camera and the server's
exit: each must be refused, nothing student 1 draws meanwhile may reach them, and student 1's view must
still follow its slider afterwards. Two positive controls show the routes are real: the view server's own
secret (read in student 1's kernel) opens both. Finally the hub is stopped, the users removed, and no port
the hub, the servers, the kernels or the views listened on is left open.

Skipped, with the reason, on a machine without the hub's parts (not root, no hub install, no Chromium);
under ``CI=true`` it fails instead. ``TPSKIN_HUB_KIT=<folder with tpskin/, notebooks/, assets/>`` runs
another version of the kit in the students' kernels (``git archive <commit> tpskin notebooks assets``): with
a kit from before the per-kernel view secret, the cross-student checks fail.
"""

from __future__ import annotations

import json
import os
import pwd
import secrets
import shutil
import tempfile
import time
from pathlib import Path

import hubtools
import pytest
from labdriver import find_chromium, kernel_output, wait_until

ARTIFACTS = Path(__file__).parent / "_artifacts"


def _missing():
    missing = hubtools.missing_parts()
    if find_chromium() is None:
        missing.append("no Chromium (Debian: apt-get install chromium)")
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        missing.append("no playwright (the test extras)")
    return missing


@pytest.fixture(scope="module")
def hub_parts():
    missing = _missing()
    if missing:
        message = "no JupyterHub test on this machine: " + "; ".join(missing)
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail(message + " (CI=true: .ci/run installs them)")
        pytest.skip(message)


def _probe(process, what, timeout=60):
    out, err = process.communicate(timeout=timeout)
    assert process.returncode == 0, f"{what}: the probe failed:\n{err[-2000:]}"
    return json.loads(out.strip().splitlines()[-1])


def _summary(result):
    return "; ".join(
        f"{e['secret']} secret: hello {e['hello']}, "
        + ", ".join(f"{k} {v}" for k, v in e["calls"].items())
        + (
            f", published to it {e['published'][0]} messages ({e['published'][1]} bytes)"
            if "published" in e
            else ""
        )
        for e in result["report"]
    )


def _cookie_header(context, hub):
    return "; ".join(f"{c['name']}={c['value']}" for c in context.cookies())


@pytest.mark.alone  # a hub, two servers, two kernels and Chromium: after the rest (./workbook test)
def test_two_students_on_a_real_hub_each_drive_their_own_view_and_cannot_reach_the_others(
    hub_parts,
):
    from labdriver import chromium

    started = time.monotonic()

    def step(what):
        print(f"hub: {time.monotonic() - started:6.1f} s  {what}")

    ARTIFACTS.mkdir(exist_ok=True)
    tag = secrets.token_hex(3)
    first, second = f"tps{tag}a", f"tps{tag}b"
    root = Path(tempfile.mkdtemp(prefix="tpskin-hubtest-"))
    root.chmod(0o711)  # the students reach the kit inside, nothing else
    seen_ports = set()
    failures = []
    try:
        kit = hubtools.kit_copy(root / "kit")
        files = hubtools.home_files(root / "home")
        with hubtools.Students([first, second], files) as students:
            for name in (first, second):
                mode = students.home(name).stat().st_mode & 0o777
                assert mode == 0o700, f"{name}'s home is {oct(mode)}, not closed"
            with (
                hubtools.Hub(
                    [first, second], kit, state=root / "hub", keep_log=ARTIFACTS / "hub.log"
                ) as hub,
                chromium() as browser,
            ):
                seen_ports |= hub.ports()
                pages, outputs, views, before = {}, {}, {}, {}
                for name in (first, second):
                    context = browser.new_context(viewport={"width": 1100, "height": 900})
                    pages[name] = hub.login(context, name)
                for name in (first, second):
                    hub.wait_for_lab(pages[name], name)
                step("both logged in, their servers started")
                for name, (output, view) in hubtools.open_live_views(pages, hub).items():
                    outputs[name], views[name] = output, view
                for name in (first, second):
                    text = kernel_output(pages[name], "import tpskin; print(tpskin.__file__)")
                    assert text.startswith(str(kit)), (
                        f"{name}'s kernel imports {text!r}, not the kit copy"
                    )
                step("both views shown")
                for name in (first, second):
                    before[name] = hubtools.settled(views[name])

                # each student drags their own slider and sees their own view change; the other's does not
                for name, other in ((first, second), (second, first)):
                    readout = hubtools.drag_slider(pages[name], outputs[name], pixels=100)
                    wait_until(
                        lambda n=name: hubtools.changed(views[n], before[n]),
                        60,
                        what=f"{name}'s view to follow the drag (slider at {readout})",
                    )
                    outputs[name].screenshot(path=str(ARTIFACTS / f"hub-{name[-1]}-after-drag.png"))
                    assert hubtools.changed(views[other], before[other]) is None, (
                        f"{other}'s view changed when {name} dragged"
                    )
                    before[name] = hubtools.settled(views[name])
                step("each dragged their own")

                port = hubtools.view_port(views[first], first)
                assert hubtools.view_port(views[second], second) != port
                seen_ports |= students.ports()
                known = json.loads(kernel_output(pages[first], hubtools.SERVER_SECRETS))
                assert str(port) in known, (
                    f"no trame server on port {port} in {first}'s kernel: {known}"
                )
                own_secret = known[str(port)]

                # nothing on the machine shows the secret to others: no process's command line holds it
                import psutil

                for proc in psutil.process_iter(["cmdline"]):
                    if own_secret in " ".join(proc.info["cmdline"] or []):
                        failures.append(
                            f"the view's secret is on the command line of process {proc.pid}"
                        )

                through_hub = f"ws://127.0.0.1:{hub.port}/user/{second}/proxy/{port}/ws"
                direct = f"ws://127.0.0.1:{port}/ws"
                cookie2 = _cookie_header(pages[second].context, hub)

                # positive controls: with the view's own secret both routes open it (so they are real routes)
                for what, url in (("through the hub", through_hub), ("directly", direct)):
                    control = _probe(
                        hubtools.run_probe(url, [own_secret], cookie=cookie2, origin=hub.url),
                        what,
                    )
                    assert control["report"][0]["hello"] == "accepted", (what, control)
                    assert control["report"][0]["calls"]["read the state"].startswith("answered"), (
                        what,
                        control,
                    )

                # the attacks, each listening while student 1 drags
                guesses = [hubtools.DEFAULT_SECRET, hubtools.random_secret()]
                attacks = {
                    "through the hub as the other student": hubtools.run_probe(
                        through_hub,
                        guesses,
                        cookie=cookie2,
                        origin=hub.url,
                        listen=4.0,
                    ),
                    "directly as the other student": hubtools.run_probe(
                        direct,
                        guesses,
                        user=second,
                        listen=4.0,
                        exit_each=True,
                        script=kit / "hubtools.py",
                    ),
                }
                time.sleep(1.5)
                hubtools.drag_slider(pages[first], outputs[first], pixels=-60)
                for what, process in attacks.items():
                    result = _probe(process, what)
                    if what.startswith("directly"):
                        assert result["user"] == second, result
                    for entry in result["report"]:
                        taken = [k for k, v in entry["calls"].items() if v != "refused"]
                        received = entry.get("published", [0, 0])[0]
                        if entry["hello"] == "accepted" or taken or received:
                            failures.append(f"{what}: {_summary(result)}")
                            break
                    print(f"hub: {what}: {_summary(result)}")

                # student 1's view server is still there and still follows its slider
                time.sleep(1.0)
                still = hubtools.picture(views[first])
                hubtools.drag_slider(pages[first], outputs[first], pixels=80)
                try:
                    wait_until(
                        lambda: hubtools.changed(views[first], still),
                        60,
                        what=f"{first}'s view after the attacks",
                    )
                except TimeoutError:
                    failures.append(
                        f"{first}'s view no longer follows its slider after the attacks"
                    )
                seen_ports |= students.ports()
            # the hub is stopped: its proxy, servers and kernels with it
            wait_until(lambda: not students.leftovers(), 60, what="the students' processes to end")
        for name in (first, second):
            with pytest.raises(KeyError):
                pwd.getpwnam(name)
        try:  # a socket may take a moment to close after its process ended
            wait_until(
                lambda: not hubtools.listening_ports(seen_ports), 15, what="the ports to close"
            )
        except TimeoutError:
            pass
        still_open = hubtools.listening_ports(seen_ports)
        assert not still_open, f"ports left open after the hub stopped: {still_open}"
    finally:
        shutil.rmtree(root, ignore_errors=True)
    print(
        f"hub: the test took {time.monotonic() - started:.0f} s; ports checked: {len(seen_ports)}"
    )
    assert not failures, "the other student reached the first one's view:\n" + "\n".join(failures)


def _bench_hub():
    import importlib.util

    path = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_hub.py"
    spec = importlib.util.spec_from_file_location("bench_hub", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_capacity_table_in_docs_deploying_is_computed_from_the_measured_figures():
    bench = _bench_hub()
    root = Path(__file__).resolve().parents[1]
    figures = json.loads((root / "benchmarks" / "hub-figures.json").read_text())
    table = bench.capacity_markdown(bench.capacity(figures))
    doc = (root / "docs" / "deploying.md").read_text()
    start = doc.index("<!-- capacity table: generated, do not edit by hand -->\n")
    end = doc.index("<!-- end of the capacity table -->")
    assert doc[start:end].split("\n", 1)[1].strip() == table.strip(), (
        "docs/deploying.md's capacity table is not `python benchmarks/bench_hub.py --capacity "
        "benchmarks/hub-figures.json`'s output: run it and paste the table"
    )
    rows = bench.capacity(figures)["rows"]
    assert [r["students"] for r in rows] == [30, 100, 300]
    # the model is linear in the class: ten times the students, ten times the cores and the proxy's traffic
    assert rows[2]["cores"] == pytest.approx(10 * rows[0]["cores"])
    assert rows[2]["proxy_mb_s"] == pytest.approx(10 * rows[0]["proxy_mb_s"])

    # both renderings: the second table is the command's output too, from the same figures
    both = bench.capacity_by_rendering(figures)
    table = bench.capacity_by_rendering_markdown(both)
    start = doc.index("<!-- capacity table by rendering: generated, do not edit by hand -->\n")
    end = doc.index("<!-- end of the capacity table by rendering -->")
    assert doc[start:end].split("\n", 1)[1].strip() == table.strip(), (
        "docs/deploying.md's capacity table by rendering is not `python benchmarks/bench_hub.py "
        "--capacity benchmarks/hub-figures.json`'s output: run it and paste the table"
    )
    measured = {
        r["rendering"]: r for r in figures["rendering"]["rows"] if r["scene"] == both["scene"]
    }
    for rendering, t in both["tables"].items():
        # each rendering's figures are its own measured ones, not the other's
        assert t["kernel_ms_per_frame"] == measured[rendering]["kernel_cpu_ms_per_frame_sent"]
        assert t["kb_per_frame"] * 1024 == pytest.approx(
            measured[rendering]["bytes_per_frame_sent"]
        )
        assert [r["students"] for r in t["rows"]] == [30, 100, 300]
        assert t["rows"][2]["cores"] == pytest.approx(10 * t["rows"][0]["cores"])
        assert t["rows"][2]["proxy_mb_s"] == pytest.approx(10 * t["rows"][0]["proxy_mb_s"])
