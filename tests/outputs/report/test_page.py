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
import gzip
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
from report_html import section, tables

from antiswing.checks.robustness import RobustnessResult
from antiswing.checks.validation import ValidationResult
from antiswing.errors import AntiswingError, InfeasibleDurationError
from antiswing.outputs.report import (
    ANIMATION_FRAMES,
    MAX_POINTS,
    PLOT_IDS,
    build_report,
    write_report,
)
from antiswing.outputs.report.figures import PLOT_SCRIPT_TYPE
from antiswing.outputs.report.page import PLOTLY_JS_ID
from antiswing.planning.planner import FLAT_METHODS, METHODS, plan
from antiswing.planning.problem import LINE_METHODS
from antiswing.planning.scenario import Scenario, load_scenario

REPO = Path(__file__).resolve().parents[3]
PAPER = REPO / "examples" / "paper.toml"
CHROMIUM = Path("/usr/bin/chromium")
INSTALL_BROWSER = REPO / ".ci" / "install-browser"
SCREENSHOT = REPO / "out" / "report-screenshot.png"
#: Width of the browser window, CSS px: a common laptop screen.
WIDTH = 1400


_PACKED = re.compile(
    rf'<script type="application/gzip;base64" id="{PLOTLY_JS_ID}">([A-Za-z0-9+/=]+)</script>'
)


def _without_plotlyjs(page: str) -> str:
    """The page without its packed plotly.js, which must be there once and unpack to plotly's
    own plotly.js."""
    packed = _PACKED.findall(page)
    assert len(packed) == 1, "plotly.js must be embedded exactly once"
    assert gzip.decompress(base64.b64decode(packed[0])).decode() == get_plotlyjs()
    return page.replace(packed[0], "")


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
    assert "MuJoCo check (paper)" in rest
    assert "TCP error against the plan" in rest


def test_report_is_offline(page: str) -> None:
    rest = _without_plotlyjs(page)
    # no external script, stylesheet, image or font: nothing to fetch
    assert not re.search(r"<script[^>]*\ssrc=", page, flags=re.IGNORECASE)
    assert not re.search(r"<link[^>]*\shref=", page, flags=re.IGNORECASE)
    assert "cdn.plot.ly" not in rest
    assert "https://cdn" not in rest
    assert not re.search(r"(src|href)=[\"']?(https?:)?//", rest, flags=re.IGNORECASE)
    assert "mathjax" not in rest.lower()
    # plotly.js is inline, compressed, after the plots; each plot's script waits for it
    assert page.count(f'<script type="{PLOT_SCRIPT_TYPE}">') == len(PLOT_IDS)
    assert page.index(f'id="{PLOTLY_JS_ID}"') > page.rindex(f'<script type="{PLOT_SCRIPT_TYPE}">')
    assert get_plotlyjs()[:2000] not in page  # held once, packed


def test_report_size_is_reasonable(page: str) -> None:
    """Under 4 MB (it was 5.3 MB, 4.8 MB of it plotly.js as text; packed it is 1.96 MB)."""
    assert len(page.encode()) < 4_000_000
    assert len(_without_plotlyjs(page).encode()) < 1_500_000


#: A file-like reference in the page's text: path/name.ext.
FILE_REF = re.compile(r"[\w./-]+\.(?:md|py|json|toml|csv|png|txt|yaml|html|xml)\b")


def test_report_names_no_class_and_no_file_outside_the_repository(page: str) -> None:
    rest = _without_plotlyjs(page)
    assert not re.search(r"\b[A-Z]\w*(?:Error|Result|Plan|Scenario|Crane|Metrics)\b", rest)
    assert "<class" not in rest
    assert "array (" not in rest
    refs = set(FILE_REF.findall(rest))
    assert refs, "the page names at least its metric definitions"
    for ref in refs:
        assert (REPO / ref).is_file(), f"the report refers to {ref}, which is not in the repository"


def test_method_selects_the_joints_animation_and_check_shown(
    paper: Scenario, paper_validation: ValidationResult
) -> None:
    res = RobustnessResult(1.0, np.array([0.0, 10.0]), {"exact": np.array([0.0, 1.0])})
    page = build_report(paper, method="exact", robustness_result=res)
    assert '<th class="selected">exact *</th>' in section(page, "metrics")
    assert "<h2>Joint references (exact)</h2>" in page
    anim = section(page, "animation").encode().decode("unicode_escape")  # plotly's JSON escapes
    assert "Crane and payload, <b>exact</b>" in anim
    # the default: the scenario's method
    default = build_report(paper, robustness_result=res)
    assert '<th class="selected">paper *</th>' in section(default, "metrics")
    assert "<h2>Joint references (paper)</h2>" in default
    # a MuJoCo check of another method than the one shown is refused
    with pytest.raises(AntiswingError, match="MuJoCo check is of method paper"):
        build_report(paper, method="exact", validation=paper_validation, robustness_result=res)
    with pytest.raises(AntiswingError, match="unknown method"):
        build_report(paper, method="fast", robustness_result=res)  # type: ignore[arg-type]


def test_report_without_validation_has_no_mujoco_section(paper: Scenario) -> None:
    res = RobustnessResult(1.0, np.array([-10.0, 0.0, 10.0]), {"exact": np.array([1.0, 0, 1])})
    page = build_report(paper, robustness_result=res)
    assert 'id="plot-validation"' not in page
    assert "MuJoCo check" not in page
    assert 'id="plot-robustness"' in page


def test_given_robustness_result_is_used(paper: Scenario, monkeypatch: pytest.MonkeyPatch) -> None:
    import antiswing.outputs.report.page as report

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


def test_report_when_no_method_can_plan_in_time() -> None:
    """No method can plan the move in the scenario's time: those that can at a longer duration
    are planned at their shortest feasible one, and the page says so; the others show their
    error."""
    sc = load_scenario(PAPER, ["limits.max_accel=0.3"])  # far below what 3 m in 3 s needs
    longer, failed = [], []
    for m in METHODS:
        with pytest.raises(AntiswingError) as info:
            plan(sc, m)
        short = info.value
        if isinstance(short, InfeasibleDurationError) and short.shortest_feasible_s > 3.0:
            longer.append(m)
        else:
            failed.append(m)
    assert set(FLAT_METHODS) <= set(longer)
    page = build_report(sc)
    assert page.count(">error</td>") == len(failed)
    for m in longer:
        assert f"{m}: planned at its shortest feasible duration" in page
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
            f"--window-size={WIDTH},2000",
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
  const boxes = {};
  for (const t of document.querySelectorAll("table")) {
    const box = t.parentElement;
    boxes[t.id || "?"] = {table: t.scrollWidth, box: box.clientWidth,
                          right: t.getBoundingClientRect().right};
  }
  const layout = {page: document.documentElement.scrollWidth, window: window.innerWidth,
                  main: document.querySelector("main").getBoundingClientRect().right, boxes};
  return {plots, animation, layout, plotly: window.Plotly ? Plotly.version : null,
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
    assert plots["plot-robustness"]["points"] == [9] * len(
        LINE_METHODS
    )  # robust at its shortest T_f; not payload
    assert plots["plot-validation"]["traces"] == 5  # model, MuJoCo, out of plane, 2 errors
    # at 1400 px nothing overflows: not the page, and the metrics table fits its own box
    lay = result["layout"]
    assert lay["window"] == WIDTH, lay
    assert lay["page"] <= WIDTH, lay
    metrics = lay["boxes"]["metrics"]
    assert metrics["table"] <= metrics["box"], metrics
    assert metrics["right"] <= lay["main"] + 1, (metrics, lay)
    for name, box in lay["boxes"].items():
        assert box["right"] <= WIDTH, (name, box)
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


def test_report_command_runs_the_mujoco_check_and_writes_one_file(tmp_path: Path) -> None:
    from antiswing.cli import main

    paper = Path(__file__).resolve().parents[3] / "examples" / "paper.toml"
    out = tmp_path / "rep"
    assert main(["report", str(paper), "--out", str(out), "--quiet", "--method", "exact"]) == 0
    assert [p.name for p in out.iterdir()] == ["report.html"]
    page = (out / "report.html").read_text()
    assert 'id="plot-validation"' in page
    # --method, like plan and validate: exact's joints and MuJoCo check, not the scenario's paper
    assert "<h2>MuJoCo check (exact)</h2>" in page
    assert "<h2>Joint references (exact)</h2>" in page
    assert '<th class="selected">exact *</th>' in section(page, "metrics")
    rows = {r[0]: r for r in tables(page)["validation"][1:]}
    assert float(rows["TCP error against the plan"][1]) < 1.0  # mm
    assert rows["TCP error against the plan"][2] == "mm"


def test_report_shows_the_pareto_comparison(page: str) -> None:
    """The shapers and the robust family, move time against worst residual (issue 12), as an
    inline PNG that decodes; a still vessel has no vessel section."""
    start = page.index('<section id="pareto">')
    sec = page[start : page.index("</section>", start)]
    b64 = re.search(r'src="data:image/png;base64,([A-Za-z0-9+/=]+)"', sec)
    assert b64 is not None, sec[:300]
    assert base64.b64decode(b64.group(1)).startswith(b"\x89PNG")
    assert "input shapers as points" in sec
    assert '<section id="vessel">' not in page


def test_report_on_a_moving_vessel_has_its_vessel_section() -> None:
    """examples/stewart.toml: the sea/platform motion and the same move without compensation,
    with feedforward, and with feedforward and feedback, side by side (issue 9); under one
    heading, and with the moving base's MuJoCo check when given one (issue 17: there was no
    MuJoCo section, and two headings "On the moving vessel" and "On a moving vessel")."""
    from antiswing.simulation.moving_base import validate_moving_base

    stewart = load_scenario(Path(PAPER).with_name("stewart.toml"), ["control.hold_s=2"])
    check = validate_moving_base(plan(stewart))
    page = build_report(stewart, validation=check)
    start = page.index('<section id="vessel">')
    sec = page[start : page.index("</section>", start)]
    for case in ("no compensation", "feedforward", "feedforward + feedback"):
        assert case in sec, case
    assert "payload error max (mm)" in sec
    assert page.count('id="vessel"') == 1
    assert page.count("moving vessel</h2>") == 1
    mujoco = section(page, "validation")
    assert "<h2>MuJoCo check (exact)</h2>" in mujoco
    rows = {r[0]: r[1] for r in tables(page)["validation"][1:]}
    assert float(rows["payload max error, m"]) == pytest.approx(
        check.metrics["payload_max_error_m"], rel=1e-5
    )
    assert "data:image/png;base64," in mujoco


def test_report_of_a_payload_plan_shows_its_path_its_winch_check_and_one_error() -> None:
    """A payload plan: the lead names its path (not "3 m in 3 s"), the line methods' one
    error fills one column, no move-time comparison of the default line, and its MuJoCo check
    is the winch one (``antiswing.validate`` of it)."""
    import antiswing
    from antiswing.outputs.plots import planned_path

    sc = load_scenario(Path(PAPER).with_name("waypoints.toml"))
    p = plan(sc)
    check = antiswing.validate(p)
    page = build_report(sc, validation=check)
    assert planned_path(p).describe() in page
    assert " 3 m in 3 s" not in page
    metrics = section(page, "metrics")
    assert metrics.count(">error</td>") == 1
    pareto = section(page, "pareto")
    assert "No comparison: " in pareto
    # the robustness study replays line plans only: it says why, not "no method could be planned"
    from antiswing.checks.robustness import robustness

    with pytest.raises(AntiswingError) as why:
        robustness(sc)
    rob = section(page, "robustness")
    assert str(why.value).split("'")[0] in rob
    assert "no method could be planned" not in rob
    assert "input shapers as points" not in pareto
    rows = {r[0]: r[1] for r in tables(page)["validation"][1:]}
    assert float(rows["payload path max error, m"]) == pytest.approx(
        check.to_dict()["payload_path_max_error_m"], rel=1e-5
    )


def test_the_robustness_note_says_which_replay(paper: Scenario) -> None:
    """Through TCP waypoints the study replays each plan in 3-D along the path, not in the
    plane (checks/robustness.py); the section's note says which."""
    from antiswing.outputs.report.page import _robustness_note
    from antiswing.planning.scenario import scenario_from_dict

    waypoints = [[-1.10, -1.00, 1.90], [-1.40, -0.30, 1.90], [-1.50, 0.10, 1.60]]
    sc = scenario_from_dict({"move": {"path": "waypoints", "waypoints": waypoints}})
    assert "in 3-D" in _robustness_note(sc)
    assert "s''(t)" in _robustness_note(paper)
    assert "3-D" not in _robustness_note(paper)
