"""The HTML report: content, offline self-containment, and rendering in a real browser.

The browser test drives headless Chromium (``/usr/bin/chromium``, Debian's ``chromium`` package;
``.ci/install-browser`` installs it) over the Chrome DevTools Protocol on a pipe
(``--remote-debugging-pipe``: JSON messages ending in NUL on file descriptors 3 and 4), so it
needs no Python package beyond the standard library. The browser reports every console message,
uncaught exception and network request, so the test sees the page's own JavaScript errors
without touching the page.
"""

from __future__ import annotations

import base64
import fcntl
import functools
import html
import json
import os
import re
import select
import signal
import struct
import subprocess
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from plotly.offline import get_plotlyjs

from antiswing.checks.robustness import RobustnessResult
from antiswing.errors import AntiswingError
from antiswing.models.kinematics import crane_points, tcp_position
from antiswing.outputs.report import (
    ANIMATION_FRAMES,
    MAX_POINTS,
    PLOT_IDS,
    build_report,
    write_report,
)
from antiswing.planning.planner import METHODS, plan
from antiswing.planning.scenario import Scenario, load_scenario

REPO = Path(__file__).resolve().parents[2]
PAPER = REPO / "examples" / "paper.toml"
CHROMIUM = Path("/usr/bin/chromium")
INSTALL_BROWSER = REPO / ".ci" / "install-browser"
SCREENSHOT = REPO / "out" / "report-screenshot.png"

#: A stand-in for the multibody check's results: scalars, a nested table and time series.
_T = np.linspace(0.0, 8.0, 4001)
VALIDATION: dict[str, Any] = {
    "success": True,
    "message": "the TCP followed its reference",
    "tcp_max_error_m": 1.2e-4,
    "residual_swing_deg": 0.004,
    "payload": {"mass_kg": 1.0, "cable_length_m": 1.0},
    "t": _T,
    "tcp_error_m": 1e-4 * np.abs(np.sin(_T)),
    "swing_deg": np.column_stack([np.sin(_T), 0.1 * np.cos(_T)]),
}


@pytest.fixture(scope="module")
def paper() -> Scenario:
    return load_scenario(PAPER)


@pytest.fixture(scope="module")
def page(paper: Scenario) -> str:
    return build_report(paper, validation=VALIDATION)


def _without_plotlyjs(page: str) -> str:
    js = get_plotlyjs()
    assert page.count(js) == 1, "plotly.js must be embedded exactly once"
    return page.replace(js, "")


# ----------------------------------------------------------------------------------------------
# The page itself
# ----------------------------------------------------------------------------------------------


def test_report_holds_every_method_and_plot(page: str) -> None:
    assert page.startswith("<!DOCTYPE html>")
    rest = _without_plotlyjs(page)
    for m in METHODS:
        assert f"<th>{m}</th>" in rest or f">{m} *</th>" in rest, m
    for div_id in PLOT_IDS.values():
        assert rest.count(f'id="{div_id}"') == 1, div_id
    for key in ("move.distance", "payload.cable_length", "planner.learning.eta", "slew", "jib"):
        assert key in rest
    assert "MuJoCo check" in rest
    assert "tcp_max_error_m" in rest


def test_report_is_offline(page: str) -> None:
    rest = _without_plotlyjs(page)
    # no external script, stylesheet, image or font: nothing to fetch
    assert not re.search(r"<script[^>]*\ssrc=", page, flags=re.IGNORECASE)
    assert not re.search(r"<link[^>]*\shref=", page, flags=re.IGNORECASE)
    assert "cdn.plot.ly" not in rest
    assert "https://cdn" not in rest
    assert not re.search(r"(src|href)=[\"']?(https?:)?//", rest, flags=re.IGNORECASE)
    assert "mathjax" not in rest.lower()
    # plotly.js is inline, in a script element of its own, before the first plot
    js = get_plotlyjs()
    assert f'<script type="text/javascript">{js}</script>' in page
    assert page.index(js) < page.index('id="plot-motion"')


def test_report_size_is_reasonable(page: str) -> None:
    assert len(page.encode()) < 8_000_000
    assert len(page.encode()) - len(get_plotlyjs().encode()) < 1_500_000


def test_report_without_validation_has_no_mujoco_section(paper: Scenario) -> None:
    res = RobustnessResult(1.0, np.array([-10.0, 0.0, 10.0]), {"exact": np.array([1.0, 0, 1])})
    page = build_report(paper, robustness_result=res)
    assert 'id="plot-validation"' not in page
    assert "MuJoCo check" not in page
    assert 'id="plot-robustness"' in page


def test_given_robustness_result_is_used(paper: Scenario, monkeypatch: pytest.MonkeyPatch) -> None:
    import antiswing.outputs.report as report

    def fail(*args: object, **kw: object) -> None:
        raise AssertionError("robustness() must not run when a result is given")

    monkeypatch.setattr(report, "robustness", fail)
    res = RobustnessResult(1.0, np.array([-5.0, 5.0]), {"zv": np.array([0.5, 0.6])})
    page = build_report(paper, robustness_result=res)
    assert 'id="plot-robustness"' in page


def _planned_methods(sc: Scenario) -> list[str]:
    ok = []
    for m in METHODS:
        try:
            plan(sc, m)
        except AntiswingError:
            continue
        ok.append(m)
    return ok


def test_method_errors_are_shown_in_their_column() -> None:
    # 3 m in 2 s: paper breaks the acceleration limit, exact and robust are infeasible
    sc = load_scenario(PAPER, ["move.duration=2.0"])
    errors: dict[str, AntiswingError] = {}
    for m in METHODS:
        try:
            plan(sc, m)
        except AntiswingError as e:
            errors[m] = e
    assert set(errors) == {"paper", "exact", "robust"}
    page = build_report(sc)
    metrics = page[page.index('<section id="metrics">') :]
    metrics = metrics[: metrics.index("</section>")]
    for name, err in errors.items():
        assert html.escape(f"{type(err).__name__}: {err}") in metrics, name
    assert metrics.count(">error</td>") == len(errors)
    assert '<th class="selected">paper *</th>' in metrics
    # the scenario's method (paper) failed: its sections say so, every plot div is still there
    for key in ("motion", "swing", "joints", "learning", "robustness", "animation"):
        assert f'id="{PLOT_IDS[key]}"' in page
    assert "showing quintic" in page


def test_report_when_no_method_can_plan() -> None:
    sc = load_scenario(PAPER, ["limits.max_accel=0.3"])  # far below what 3 m in 3 s needs
    page = build_report(sc)
    assert page.count(">error</td>") == len(METHODS)
    assert page.count("no method could plan this move") >= 2
    for key in ("motion", "swing", "joints", "learning", "robustness", "animation"):
        assert f'id="{PLOT_IDS[key]}"' in page


def test_write_report_writes_report_html(paper: Scenario, tmp_path: Path) -> None:
    res = RobustnessResult(1.0, np.array([0.0, 10.0]), {"exact": np.array([0.0, 1.0])})
    out = write_report(paper, tmp_path / "new" / "dir", robustness_result=res)
    assert out == tmp_path / "new" / "dir" / "report.html"
    text = out.read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>")
    assert text.rstrip().endswith("</html>")
    assert [p.name for p in out.parent.iterdir()] == ["report.html"]  # no temporary left


def test_crane_points_follow_the_product_of_exponentials(paper: Scenario) -> None:
    crane = paper.crane
    rng = np.random.default_rng(1)
    q = rng.uniform(crane.q_min, crane.q_max, size=(50, crane.n_joints))
    pts = crane_points(crane, q)
    assert pts.shape == (50, crane.n_joints + 1, 3)
    np.testing.assert_allclose(pts[:, -1], tcp_position(crane, q), atol=1e-12)
    # the first joint point lies on the first axis: it does not move
    np.testing.assert_allclose(pts[:, 0], np.broadcast_to(crane.link_points[0], (50, 3)))
    # link lengths are rigid
    lengths = np.linalg.norm(np.diff(pts, axis=1), axis=2)
    home = np.linalg.norm(np.diff(crane_points(crane, np.zeros(crane.n_joints)), axis=0), axis=1)
    np.testing.assert_allclose(lengths, np.broadcast_to(home, lengths.shape), atol=1e-12)
    with pytest.raises(ValueError, match="shape"):
        crane_points(crane, np.zeros(crane.n_joints + 1))


# ----------------------------------------------------------------------------------------------
# A real browser
# ----------------------------------------------------------------------------------------------


@functools.cache
def _chromium() -> tuple[Path | None, str]:
    """Chromium's path (installing it once with .ci/install-browser if missing), or a reason."""
    if CHROMIUM.exists():
        return CHROMIUM, ""
    try:
        run = subprocess.run(
            [str(INSTALL_BROWSER)], capture_output=True, text=True, timeout=600, check=False
        )
        why = (run.stderr or run.stdout).strip().splitlines()[-1:] or [f"exit {run.returncode}"]
    except (OSError, subprocess.TimeoutExpired) as e:
        why = [str(e)]
    if CHROMIUM.exists():
        return CHROMIUM, ""
    return None, (
        f"headless Chromium is not installed ({CHROMIUM} missing) and {INSTALL_BROWSER.name} "
        f"could not install it ({why[0]}); install Debian's package: apt-get install chromium"
    )


class DevTools:
    """A minimal Chrome DevTools Protocol client over ``--remote-debugging-pipe``."""

    def __init__(self, exe: Path, profile: Path, log: Path) -> None:
        to_r, to_w = os.pipe()  # we write, the browser reads on fd 3
        from_r, from_w = os.pipe()  # the browser writes on fd 4, we read
        # keep the child's ends away from 3 and 4 so that dup2 cannot clobber them
        child_in = fcntl.fcntl(to_r, fcntl.F_DUPFD_CLOEXEC, 10)
        child_out = fcntl.fcntl(from_w, fcntl.F_DUPFD_CLOEXEC, 10)
        os.close(to_r)
        os.close(from_w)

        def wire() -> None:  # in the child, before exec: fd 3 and fd 4 (inheritable)
            os.dup2(child_in, 3)
            os.dup2(child_out, 4)

        args = [
            str(exe),
            "--headless",
            "--remote-debugging-pipe",
            "--no-sandbox",  # as root in a container
            "--disable-gpu",
            "--enable-unsafe-swiftshader",  # software WebGL for the 3-D plot
            "--disable-dev-shm-usage",
            "--no-first-run",
            "--no-default-browser-check",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--disable-extensions",
            "--disable-quic",
            "--host-resolver-rules=MAP * ~NOTFOUND",  # no network, whatever the page asks for
            "--hide-scrollbars",
            "--window-size=1280,2000",
            f"--user-data-dir={profile}",
            "about:blank",
        ]
        with log.open("wb") as err:
            self.proc = subprocess.Popen(
                args,
                stdin=subprocess.DEVNULL,
                stdout=err,
                stderr=err,
                close_fds=False,  # fd 3 and 4 must survive; every other fd is close-on-exec
                preexec_fn=wire,
                start_new_session=True,
            )
        os.close(child_in)
        os.close(child_out)
        self._w, self._r = to_w, from_r
        self._buf = b""
        self._id = 0
        self.events: list[dict[str, Any]] = []
        self.session: str | None = None

    def _message(self, deadline: float) -> dict[str, Any]:
        while b"\0" not in self._buf:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError("Chromium did not answer in time")
            ready, _, _ = select.select([self._r], [], [], left)
            if ready:
                chunk = os.read(self._r, 1 << 20)
                if not chunk:
                    raise RuntimeError("Chromium closed the DevTools pipe")
                self._buf += chunk
        msg, _, self._buf = self._buf.partition(b"\0")
        out: dict[str, Any] = json.loads(msg)
        return out

    def send(self, method: str, params: dict[str, Any] | None = None, timeout: float = 20.0) -> Any:
        """Call ``method`` (in the attached page, once attached); return its result."""
        self._id += 1
        msg: dict[str, Any] = {"id": self._id, "method": method, "params": params or {}}
        if self.session is not None:
            msg["sessionId"] = self.session
        os.write(self._w, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while True:
            reply = self._message(deadline)
            if reply.get("id") == self._id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply["result"]
            self.events.append(reply)

    def wait_for(self, method: str, timeout: float) -> dict[str, Any]:
        """Wait for the event ``method`` (or return it if it already came)."""
        for e in self.events:
            if e.get("method") == method:
                return e
        deadline = time.monotonic() + timeout
        while True:
            e = self._message(deadline)
            self.events.append(e)
            if e.get("method") == method:
                return e

    def attach_page(self) -> None:
        targets = self.send("Target.getTargets")["targetInfos"]
        page = next(t for t in targets if t["type"] == "page")
        res = self.send("Target.attachToTarget", {"targetId": page["targetId"], "flatten": True})
        self.session = res["sessionId"]

    def close(self) -> None:
        try:
            self.session = None
            self.send("Browser.close", timeout=5.0)
            self.proc.wait(timeout=10.0)
        except (OSError, RuntimeError, TimeoutError, subprocess.TimeoutExpired):
            os.killpg(self.proc.pid, signal.SIGKILL)  # the browser we started, and its helpers
            self.proc.wait(timeout=10.0)
        finally:
            os.close(self._w)
            os.close(self._r)


#: Waits until every plot has rendered, inspects each, then plays the animation to its end.
CHECK_JS = r"""
(async () => {
  const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
  const divs = () => Array.from(document.querySelectorAll(".plotly-graph-div"));
  const ready = (gd) => !!(gd._fullLayout && gd.querySelector(".main-svg") &&
    (!gd._fullLayout._has("gl3d") || gd.querySelector("canvas")));
  for (let i = 0; i < 300 && !divs().every(ready); i++) { await sleep(50); }
  const npoints = (tr) => Math.max(0, ...["x", "y", "z"].map((k) => (tr[k] ? tr[k].length : 0)));
  const plots = {};
  for (const gd of divs()) {
    const scene = gd._fullLayout && gd._fullLayout.scene;
    plots[gd.id] = {
      container: !!gd.querySelector(".plot-container"),
      svg: !!gd.querySelector(".main-svg"),
      traces: Array.isArray(gd.data) ? gd.data.length : -1,
      points: (gd._fullData || []).map(npoints),
      frames: ((gd._transitionData && gd._transitionData._frames) || []).length,
      webgl: !!(scene && scene._scene && scene._scene.glplot),
      height: gd.getBoundingClientRect().height,
    };
  }
  let animation = null;
  const gd = document.getElementById("plot-animation");
  if (gd && window.Plotly && gd._transitionData && gd._transitionData._frames.length) {
    const frames = gd._transitionData._frames;
    const last = frames[frames.length - 1];
    const k = last.traces[last.traces.length - 1];  // the payload marker
    const opts = {frame: {duration: 0, redraw: true}, transition: {duration: 0},
                  mode: "immediate"};
    const before = Array.from(gd._fullData[k].x);
    await Plotly.animate(gd, [last.name], opts);
    const after = Array.from(gd._fullData[k].x);
    const expected = Array.from(last.data[last.data.length - 1].x);
    await Plotly.animate(gd, [frames[0].name], opts);  // back to the start for the screenshot
    animation = {frame: last.name, before, after, expected};
  }
  return {plots, animation, plotly: window.Plotly ? Plotly.version : null,
          title: document.title};
})()
"""


def _page_errors(events: list[dict[str, Any]]) -> list[str]:
    """JavaScript errors and network requests the page made, from the DevTools events."""
    out = []
    for e in events:
        method, p = e.get("method"), e.get("params", {})
        if method == "Runtime.exceptionThrown":
            d = p["exceptionDetails"]
            out.append(f"exception: {d.get('exception', {}).get('description') or d['text']}")
        elif method == "Runtime.consoleAPICalled" and p["type"] in ("error", "assert"):
            out.append("console.error: " + " ".join(str(a.get("value")) for a in p["args"]))
        elif method == "Log.entryAdded" and p["entry"]["level"] == "error":
            out.append(f"log ({p['entry']['source']}): {p['entry']['text']}")
        elif method == "Network.requestWillBeSent":
            url = p["request"]["url"]
            if not url.startswith(("file:", "data:", "blob:", "about:")):
                out.append(f"network request: {url}")
    return out


def _png_size(data: bytes) -> tuple[int, int]:
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    w, h = struct.unpack(">II", data[16:24])
    return int(w), int(h)


def test_report_renders_in_headless_chromium(page: str, tmp_path: Path) -> None:
    exe, why = _chromium()
    if exe is None:
        pytest.skip(why)
    report = tmp_path / "report.html"
    report.write_text(page, encoding="utf-8")
    t0 = time.monotonic()
    dt = DevTools(exe, tmp_path / "profile", tmp_path / "chromium.log")
    try:
        dt.attach_page()
        for domain in ("Runtime", "Log", "Network", "Page"):
            dt.send(f"{domain}.enable")
        dt.send("Page.navigate", {"url": report.as_uri()})
        dt.wait_for("Page.loadEventFired", timeout=30.0)
        res = dt.send(
            "Runtime.evaluate",
            {"expression": CHECK_JS, "awaitPromise": True, "returnByValue": True},
            timeout=30.0,
        )
        assert "exceptionDetails" not in res, res["exceptionDetails"]
        result: dict[str, Any] = res["result"]["value"]
        size = dt.send("Page.getLayoutMetrics")["cssContentSize"]
        clip = {"x": 0, "y": 0, "width": size["width"], "height": size["height"], "scale": 1}
        shot = dt.send(
            "Page.captureScreenshot",
            {"format": "png", "captureBeyondViewport": True, "clip": clip},
            timeout=30.0,
        )
        errors = _page_errors(dt.events)
    finally:
        dt.close()
    elapsed = time.monotonic() - t0

    png = base64.b64decode(shot["data"])
    (tmp_path / "report-screenshot.png").write_bytes(png)
    SCREENSHOT.parent.mkdir(parents=True, exist_ok=True)
    SCREENSHOT.write_bytes(png)

    assert errors == [], errors
    assert result["plotly"], "plotly.js did not load"
    plots = result["plots"]
    assert set(plots) == set(PLOT_IDS.values())
    for div_id, info in plots.items():
        assert info["container"], f"{div_id} has no .plot-container: {info}"
        assert info["svg"], f"{div_id} has no .main-svg: {info}"
        assert info["traces"] > 0, f"{div_id} has no data"
        assert min(info["points"]) > 0, f"{div_id} has an empty trace: {info['points']}"
        assert max(info["points"]) <= MAX_POINTS, div_id
        assert info["height"] > 200, div_id
    n = len(_planned_methods(load_scenario(PAPER)))  # every method plans the paper's 3 s
    assert n == len(METHODS)
    assert plots["plot-motion"]["traces"] == 3 * n
    assert plots["plot-swing"]["traces"] == n
    assert min(plots["plot-swing"]["points"]) > 100
    assert plots["plot-joints"]["traces"] == 9
    assert plots["plot-learning"]["points"] == [11]  # the paper's 11 iterations
    assert plots["plot-robustness"]["points"] == [9] * n
    assert plots["plot-validation"]["traces"] == 3
    anim = plots["plot-animation"]
    assert anim["webgl"], "the 3-D scene has no WebGL context"
    assert 30 <= anim["frames"] <= ANIMATION_FRAMES
    a = result["animation"]
    assert a is not None
    assert a["after"] == pytest.approx(a["expected"])
    assert a["after"] != pytest.approx(a["before"]), "the payload did not move"

    w, h = _png_size(png)
    assert w >= 1200, (w, h)
    assert h > 4000, (w, h)
    assert elapsed < 30.0


def test_report_command_runs_the_mujoco_check_and_writes_one_file(tmp_path: Path) -> None:
    from antiswing.cli import main

    paper = Path(__file__).resolve().parents[2] / "examples" / "paper.toml"
    out = tmp_path / "rep"
    assert (
        main(["report", str(paper), "--out", str(out), "--quiet", "--set", "planner.method=exact"])
        == 0
    )
    assert [p.name for p in out.iterdir()] == ["report.html"]
    page = (out / "report.html").read_text()
    assert 'id="plot-validation"' in page
    assert "tcp_max_error_m" in page
    assert "swing_mujoco_deg" in page
