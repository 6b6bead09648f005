"""End-to-end latency of the studio in a real browser (run: python bench/bench_studio_latency.py
[--moves N] [--loads N]).

Debian's Chromium (software WebGL) drives the real app (uvicorn + FastAPI + viser, in this
process, as the browser tests do). Every figure is taken inside the page where it can be, and
printed beside the server-side compute time of the same action and the load average:

1. open → robot visible: from the studio page's navigation start to the first frame the
   viewer renders with the robot's nodes in its scene (the first load of a fresh browser,
   then reloads); server side, the session's build; for the reloads, when each stage was
   reached (viewer page parsed, its first 3D frame, the session's build, the robot in the
   scene tree, drawn);
2. Fit tab, slider → recolour: the left arm's value typed into its slider box (input event,
   Enter), alternating a fitting and an interfering value, to the first frame rendered after
   the part's new colour is in the viewer's scene; server side, check + redraw of that move;
3. the same slider dragged with the mouse: from the last move of the drag to the frame that
   shows the last value's colours (coalescing must not drop the last event);
4. Run → plots for the design's default run: from the click to the frame after the five
   plots are in the page; server side, the run as the panel reports it;
5. SQR hip slider → numbers: a hip value typed into its box to the frame after the readout
   shows the new θ_mc; server side, analyse + redraw.

Before 2, what one 3D frame costs (frames drawn back to back): wall time, the browser's CPU
split into the GPU process (where software WebGL draws) and the renderer, draw calls,
triangles and pixels.

Beside the wall-clock figures: the browser's CPU time per action (a loaded machine inflates
it far less than wall time) and the 3D frames the viewer drew meanwhile (viser handles
scene updates at the start of a frame, so with software WebGL a frame's cost is the unit of
latency).

Prints figures only; nothing here asserts on them. Bounded in time: every wait has a
deadline, each section takes samples within its share of ``--budget`` (120 s; at least one
sample each, fewer than asked when the machine is slow: ``n=`` says how many), and a section
that fails prints why while the others still report.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from app.viewer import tracked_fit_scene as fs  # noqa: E402
from app.viewer import tracked_scene as ts  # noqa: E402
from tests.support.browser_support import (  # noqa: E402
    VIEWPORT,
    close_webgl_notice,
    launch,
    viewer_frame,
    wait_for_scene,
    wait_js,
)
from tests.support.live import serve_app  # noqa: E402

ROBOT = ts.ROBOT_NODES + (fs.NODE_PIPE,)
PART_PREFIX = ts.NODE_MECH + "/"
FIT_VALUES = (38.5, 80.0)  # left arm [deg]: fits (all green) / presses a part into the wall
HIP_VALUES = (30.0, 50.0)  # SQR front-left hip [deg]
BUDGET_S = {"deadline": float("inf")}  # sections stop taking samples past this monotonic time


def over_budget() -> bool:
    return time.monotonic() > BUDGET_S["deadline"]


# The robot nodes in the scene tree, then the first frame rendered after they are: the epoch
# time of that frame (ms), else false. Polled every animation frame by wait_for_function.
_ROBOT_DRAWN_JS = """(names) => {
    const s = window.__viserSceneTree && window.__viserSceneTree.getState();
    const m = window.__viserMutable, tp = window.__viserTestpoints;
    const now = performance.timeOrigin + performance.now();
    if (!s || !m || !tp) return false;
    if (window.__benchViewUp === undefined && tp.rendererInfo.render.frame > 0)
        window.__benchViewUp = now;  // the 3D view's first frame (as first seen)
    if (!names.every((n) => n in s && m.nodeRefFromName[n])) return false;
    if (window.__benchInTree === undefined) window.__benchInTree = now;
    const f = tp.rendererInfo.render.frame;
    if (window.__benchRobotFrame === undefined) { window.__benchRobotFrame = f; return false; }
    return f > window.__benchRobotFrame ? performance.timeOrigin + performance.now() : false;
}"""

# ``change()`` runs at t0; then every animation frame checks ``changed()``; once true, the
# first frame rendered afterwards ends the measurement: [ms to the state, ms to that frame,
# frames rendered meanwhile].
_AFTER_FRAME_JS = """() => {
window.__benchUntilDrawn = (change, changed, limitMs) => new Promise((resolve) => {
    const frames = () => window.__viserTestpoints.rendererInfo.render.frame;
    const t0 = performance.now(), f0 = frames();
    change();
    let seenAt = null, frameAt = null;
    const tick = () => {
        const now = performance.now();
        if (now - t0 > limitMs) return resolve(null);
        if (seenAt === null) {
            if (changed()) { seenAt = now; frameAt = frames(); }
        } else if (frames() > frameAt) {
            return resolve([seenAt - t0, now - t0, frames() - f0,
                performance.timeOrigin + t0, performance.timeOrigin + seenAt]);
        }
        requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
});
window.__benchPartColours = (prefix) => {
    const s = window.__viserSceneTree.getState();
    const out = [];
    for (const [name, node] of Object.entries(s))
        if (name.startsWith(prefix) && node.message.type === 'MeshMessage')
            out.push(name + '=' + Array.from(node.message.props.color).join(','));
    return out.sort().join(';');
};
window.__benchMeshMessages = (prefix) => Object.entries(window.__viserSceneTree.getState())
    .filter(([n, node]) => n.startsWith(prefix) && node.message.type === 'MeshMessage')
    .map(([n, node]) => n + '@' + (node.message.props.vertices?.byteOffset ?? 0)).sort().join(';');
window.__benchSetBox = (id, value) => {
    const input = document.getElementById(id);
    const set = Object.getOwnPropertyDescriptor(HTMLInputElement.prototype, 'value').set;
    set.call(input, String(value));
    input.dispatchEvent(new Event('input', { bubbles: true }));
    input.dispatchEvent(new KeyboardEvent('keydown', { key: 'Enter', bubbles: true }));
    input.blur();
};
}"""


class BrowserCpu:
    """CPU seconds the browser's processes (renderer, software-GL GPU process, ...) used: a
    figure that a loaded machine inflates far less than wall-clock time."""

    def __init__(self) -> None:
        import psutil

        self._me = psutil.Process()

    def seconds(self) -> float:
        return sum(self.by_kind().values())

    def by_kind(self) -> dict[str, float]:
        """CPU seconds per kind of Chromium process: "gpu" (where SwiftShader draws),
        "renderer" (the pages' JavaScript, React, three.js), "other"."""
        out: dict[str, float] = {}
        for proc in self._me.children(recursive=True):
            try:
                if "chrom" not in proc.name():
                    continue
                cmd = " ".join(proc.cmdline())
                kind = next(
                    (
                        k
                        for k in ("gpu", "renderer")
                        if f"--type={k}" in cmd.replace("-process", "")
                    ),
                    "other",
                )
                t = proc.cpu_times()
                out[kind] = out.get(kind, 0.0) + t.user + t.system
            except Exception:  # a process that just ended
                pass
        return out


CPU: BrowserCpu | None = None


def cpu_s() -> float:
    return CPU.seconds() if CPU is not None else 0.0


def load() -> str:
    a, b, c = os.getloadavg()
    return f"load average {a:.2f} {b:.2f} {c:.2f}"


def pct(values: list[float], q: float) -> float:
    v = sorted(values)
    return v[min(len(v) - 1, int(round(q * (len(v) - 1))))]


def show(label: str, values_ms: list[float], server_ms: list[float] | None = None) -> None:
    if not values_ms:
        print(f"  {label:<44} no sample")
        return
    line = (
        f"  {label:<44} p50 {statistics.median(values_ms):7.1f} ms  "
        f"p95 {pct(values_ms, 0.95):7.1f} ms  (n={len(values_ms)})"
    )
    if server_ms:
        line += (
            f"   server p50 {statistics.median(server_ms):6.1f} ms "
            f"p95 {pct(server_ms, 0.95):6.1f} ms"
        )
    print(line)


def session_of(live, design_id: str, timeout: float = 30.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        for s in live.viewer.sessions().values():
            if s.design_id == design_id and s.view is not None and s.built.is_set():
                if not s.closed.is_set():
                    return s
        time.sleep(0.02)
    raise RuntimeError("no session for the design")


def newest_session(live, design_id: str, other_than: set[str], timeout: float = 30.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        for cid, s in live.viewer.sessions().items():
            if (
                s.design_id == design_id
                and cid not in other_than
                and s.view is not None
                and s.built.is_set()
            ):
                return s
        time.sleep(0.02)
    raise RuntimeError("no new session for the design")


# epoch ms of the viewer page's stages: parsed, first 3D frame, robot nodes in the scene tree
_STAGES_JS = """() => {
    const n = performance.getEntriesByType('navigation')[0];
    return [performance.timeOrigin + n.domContentLoadedEventEnd, window.__benchViewUp ?? null,
            window.__benchInTree ?? null];
}"""
STAGES = (
    "studio page → viewer page parsed",
    "→ its 3D view's first frame",
    "→ the server builds the session",
    "→ built (scene and panel sent)",
    "→ robot nodes in the scene tree",
    "→ the frame that draws them",
)


def time_builds() -> None:
    """Have each session note when its build started and ended (epoch s), for the stages."""
    from app.viewer.session import StudioSession

    build = StudioSession.build

    def timed(self) -> None:
        self.bench_build = [time.time(), None]
        try:
            build(self)
        finally:
            self.bench_build[1] = time.time()

    StudioSession.build = timed


def stages_of(frame, session, start: float, drawn: float) -> list[float | None]:
    """ms from the studio page's navigation start to each of :data:`STAGES`."""
    parsed, view_up, in_tree = frame.evaluate(_STAGES_JS)
    began, ended = getattr(session, "bench_build", (None, None))
    at = [parsed, view_up, began and began * 1e3, ended and ended * 1e3, in_tree, drawn]
    return [None if t is None else t - start for t in at]


def open_studio(page, live, design_id: str, stages: list | None = None):
    """Navigate to the studio; (ms from navigation start to the robot drawn, frame, session).
    ``stages`` gets the ms to each of :data:`STAGES` appended."""
    known = {cid for cid, s in live.viewer.sessions().items() if s.design_id == design_id}
    page.goto(f"{live.base_url}/studio/{design_id}", wait_until="commit")
    start = page.evaluate("() => performance.timeOrigin")
    page.wait_for_selector("iframe", state="attached")
    frame = None
    deadline = time.monotonic() + 60
    while frame is None and time.monotonic() < deadline:
        frame = next((f for f in page.frames if "/viewer/" in f.url), None)
        page.wait_for_timeout(10)  # lets Playwright see the frame's navigation
    drawn = frame.wait_for_function(
        _ROBOT_DRAWN_JS, arg=list(ROBOT), polling="raf", timeout=60_000
    ).json_value()
    session = newest_session(live, design_id, known)
    if stages is not None:
        session.built.wait(10)
        stages.append(stages_of(frame, session, start, drawn))
    frame.evaluate(_AFTER_FRAME_JS)
    return drawn - start, frame, session


def bench_open(live, browser, design_id: str, loads: int):
    print(f"1. open → robot visible ({load()})")
    context = browser.new_context(viewport=VIEWPORT)
    page = context.new_page()
    page.set_default_timeout(60_000)
    cpu0 = cpu_s()
    first, frame, session = open_studio(page, live, design_id)
    show("first load of a fresh browser", [first], [getattr(session, "build_s", 0.0) * 1e3])
    after, builds, cpu, stages = [], [], [(cpu_s() - cpu0) * 1e3], []
    for k in range(loads):
        if k and over_budget():
            break
        cpu0 = cpu_s()
        ms, frame, session = open_studio(page, live, design_id, stages)
        cpu.append((cpu_s() - cpu0) * 1e3)
        after.append(ms)
        builds.append(getattr(session, "build_s", 0.0) * 1e3)
    show("after the first load (reloads)", after, builds)
    for i, label in enumerate(STAGES):  # where a reload's time goes (p50 of each stage)
        at = [st[i] for st in stages if st[i] is not None]
        if at:
            print(f"    {label:<42} at {statistics.median(at):7.0f} ms")
    renderer = frame.evaluate("() => window.location.search") or "full resolution"
    print(
        f"  browser CPU: first load {cpu[0]:.0f} ms, reloads p50 "
        f"{statistics.median(cpu[1:] or cpu):.0f} ms; viewer {renderer}"
    )
    return context, page, frame, session


# Frames drawn back to back for ``ms`` (each asks viser's client for the next one): their
# number, the wall time per frame, and the draw calls, triangles and pixels of the last one.
_FRAMES_JS = """async (ms) => {
    const m = window.__viserMutable, info = window.__viserTestpoints.rendererInfo;
    const f0 = info.render.frame, t0 = performance.now();
    let calls = 0, triangles = 0;
    while (performance.now() - t0 < ms) {
        m.requestRender();
        const f = info.render.frame;
        await new Promise((r) => requestAnimationFrame(r));
        if (info.render.frame > f) { calls = info.render.calls; triangles = info.render.triangles; }
    }
    const frames = info.render.frame - f0;
    return {frames, wall: (performance.now() - t0) / Math.max(1, frames), calls, triangles,
            pixels: [m.canvas.width, m.canvas.height], programs: (info.programs || []).length};
}"""


def bench_frame(frame, seconds: float = 3.0) -> None:
    """What one 3D frame costs: the unit of every latency below (viser's client applies the
    server's scene updates at the start of a frame and shows them in the next)."""
    print(f"0. one 3D frame of the tracked studio's default view ({load()})")
    frame.evaluate(_FRAMES_JS, 700)  # programs compiled, caches warm
    cpu0 = CPU.by_kind() if CPU is not None else {}
    out = frame.evaluate(_FRAMES_JS, seconds * 1e3)
    cpu1 = CPU.by_kind() if CPU is not None else {}
    n = max(1, out["frames"])
    per = {k: (cpu1[k] - cpu0.get(k, 0.0)) * 1e3 / n for k in cpu1}
    w, h = out["pixels"]
    print(
        f"  {out['frames']} frames: {out['wall']:.1f} ms a frame (wall); browser CPU a frame "
        f"{sum(per.values()):.1f} ms (GPU process {per.get('gpu', 0.0):.1f}, renderer "
        f"{per.get('renderer', 0.0):.1f}); {out['calls']} draw calls, {out['triangles']} "
        f"triangles, {w}×{h} pixels, {out['programs']} shader programs; {load()}"
    )


def bench_slider(page, frame, session, moves: int) -> None:
    print(f"2. Fit tab, slider box → recolour drawn, {moves} changes ({load()})")
    studio = session.view
    frame.get_by_role("tab", name="Fit").click()
    close_webgl_notice(frame)
    uuid = studio.gui.fit.joints["left_arm"]._impl.uuid
    box = frame.locator(f"[id='{uuid}']").locator("xpath=..").locator("input[type=text]")
    box_id = box.get_attribute("id")
    meshes = frame.evaluate("(p) => window.__benchMeshMessages(p)", PART_PREFIX)
    builds = studio.scene.fit.mesh_builds
    studio.fitting.timings.clear()
    drawn, state, frames, missed = [], [], [], 0
    # when the server's callback of each change starts and ends (epoch s, as the page's clock)
    calls: list[tuple[float, float]] = []
    on_joint = studio.fitting._on_joint

    def timed_on_joint(name, handle):
        started = time.time()
        on_joint(name, handle)
        calls.append((started, time.time()))

    studio.fitting._on_joint = timed_on_joint
    uplink, downlink = [], []
    cpu0 = cpu_s()
    for k in range(moves):
        if k and over_budget():
            break
        value = FIT_VALUES[(k + 1) % 2]
        before = studio.fitting.checks
        out = frame.evaluate(
            """([id, value, prefix]) => {
                const before = window.__benchPartColours(prefix);
                return window.__benchUntilDrawn(() => window.__benchSetBox(id, value),
                    () => window.__benchPartColours(prefix) !== before, 10000);
            }""",
            [box_id, value, PART_PREFIX],
        )
        deadline = time.monotonic() + 5
        while studio.fitting.checks == before and time.monotonic() < deadline:
            time.sleep(0.002)
        if out is None:
            missed += 1
            continue
        state.append(out[0])
        drawn.append(out[1])
        frames.append(out[2])
        mine = [c for c in calls if c[0] * 1e3 >= out[3] - 5]
        if mine:
            uplink.append(mine[0][0] * 1e3 - out[3])
            downlink.append(out[4] - mine[0][1] * 1e3)
    studio.fitting._on_joint = on_joint
    server = [(c + d) * 1e3 for c, d in studio.fitting.timings]
    per_move = (cpu_s() - cpu0) * 1e3 / max(1, len(drawn) + missed)
    show("input event → new colour in the scene tree", state)
    show("input event → frame drawn with it", drawn, server)
    show("  of which: input event → server callback", uplink)
    show("  of which: server callback done → colour in tree", downlink)
    same = frame.evaluate("(p) => window.__benchMeshMessages(p)", PART_PREFIX) == meshes
    print(
        f"  missed {missed}; part meshes re-sent: {studio.scene.fit.mesh_builds - builds} "
        f"(scene tree's mesh messages unchanged: {same}); browser CPU {per_move:.0f} ms "
        f"a change; frames drawn until it shows p50 {statistics.median(frames or [0]):.0f}; "
        f"{load()}"
    )


def bench_drag(page, frame, session, drags: int) -> None:
    print(f"3. Fit tab, slider dragged → last value drawn, {drags} drags ({load()})")
    studio = session.view
    uuid = studio.gui.fit.joints["left_arm"]._impl.uuid
    thumb = frame.locator(f"[id='{uuid}'] [role=slider]")
    track = frame.locator(f"[id='{uuid}']")
    out = []
    for k in range(drags):
        if k and over_budget():
            break
        thumb.scroll_into_view_if_needed()
        box, width = thumb.bounding_box(), track.bounding_box()["width"]
        x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
        sign = 1 if k % 2 == 0 else -1
        page.mouse.move(x, y)
        page.mouse.down()
        for step in range(1, 16):
            page.mouse.move(x + sign * width * 0.25 * step / 15, y)
        t0 = time.perf_counter()
        page.mouse.up()
        # the last value the browser sent is the slider's; wait until the server checked it
        # and the browser drew its colours
        deadline = time.monotonic() + 10
        done = None
        while time.monotonic() < deadline:
            shown = float(frame.locator(f"[id='{uuid}'] input").first.input_value())
            if abs(studio.gui.fit.joints["left_arm"].value - shown) < 1e-6:
                joints = studio.fitting._checked_joints
                if (
                    joints is not None
                    and abs(joints.left_arm * 180 / 3.141592653589793 - shown) < 0.06
                    and all(
                        studio.scene.fit.colour_of(n)
                        == tuple(
                            int(c)
                            for c in frame.evaluate(
                                "([n]) => Array.from(window.__viserSceneTree.getState()[n]"
                                ".message.props.color)",
                                [studio.scene.fit.node_of(n)],
                            )
                        )
                        for n in studio.scene.fit.parts
                    )
                ):
                    done = time.perf_counter()
                    break
            time.sleep(0.005)
        if done is not None:
            out.append((done - t0) * 1e3)
    page.mouse.move(400, 20)
    show("mouse up → last value's colours in the page", out)


def bench_run(live, browser, design_id: str, runs: int) -> None:
    print(f"4. Run → plots, the design's default run, {runs} fresh pages ({load()})")
    drawn, server, cpu, frames = [], [], [], []
    for k in range(runs):
        if k and over_budget():
            break
        context = browser.new_context(viewport=VIEWPORT)
        page = context.new_page()
        page.set_default_timeout(60_000)
        _, frame, session = open_studio(page, live, design_id)
        frame.get_by_role("tab", name="Simulate").click()
        close_webgl_notice(frame)
        time.sleep(0.3)  # the tab's content is laid out
        cpu0 = cpu_s()
        out = frame.evaluate(
            """() => {
                const run = Array.from(document.querySelectorAll('button'))
                    .find((b) => b.textContent.trim() === 'Run');
                const drawn = () => {
                    const plots = document.querySelectorAll('.uplot canvas');
                    return plots.length >= 5 &&
                        Array.from(plots).every((c) => c.width > 0 && c.offsetParent);
                };
                return window.__benchUntilDrawn(() => run.click(), drawn, 30000);
            }"""
        )
        if out is not None:
            cpu.append((cpu_s() - cpu0) * 1e3)
            drawn.append(out[1])
            frames.append(out[2])
            text = frame.locator("text=/[0-9]+ samples, [0-9]+ ms/").first.inner_text()
            server.append(float(re.search(r"samples, ([0-9]+) ms", text).group(1)))
        context.close()
    show("click → plots drawn (first run of a page)", drawn, server)
    if cpu:
        print(
            f"  browser CPU until the plots are drawn: {statistics.median(cpu):.0f} ms; "
            f"3D frames drawn meanwhile p50 {statistics.median(frames):.0f}"
        )


def bench_hip(live, browser, changes: int) -> None:
    print(f"5. SQR hip slider box → numbers, {changes} changes ({load()})")
    status, design = live.request(
        "POST", "/api/designs", {"name": "bench sqr", "family": "sqr", "preset": "sqr-default"}
    )
    assert status == 201, design
    context = browser.new_context(viewport=VIEWPORT)
    page = context.new_page()
    page.set_default_timeout(60_000)
    page.goto(f"{live.base_url}/studio/{design['id']}")
    frame = viewer_frame(page, timeout=60)
    session = session_of(live, design["id"])
    wait_js(frame, "() => !!window.__viserTestpoints", timeout=60)
    frame.evaluate(_AFTER_FRAME_JS)
    uuid = session.view.gui.hips[0]._impl.uuid
    box = frame.locator(f"[id='{uuid}']").locator("xpath=..").locator("input[type=text]")
    box.wait_for()
    box_id = box.get_attribute("id")
    drawn, server = [], []
    for k in range(changes):
        if k and over_budget():
            break
        value = HIP_VALUES[(k + 1) % 2]
        out = frame.evaluate(
            """([id, value]) => {
                const readout = () => (Array.from(document.querySelectorAll('p, strong, span'))
                    .map((n) => n.textContent).find((t) => /θ_mc = -?[0-9.]+°/.test(t)) || '');
                const before = readout();
                return window.__benchUntilDrawn(() => window.__benchSetBox(id, value),
                    () => readout() !== before, 10000);
            }""",
            [box_id, value],
        )
        time.sleep(0.05)
        t = session.view.last_timing
        if out is not None:
            drawn.append(out[1])
            if t is not None:
                server.append((t.validate + t.analyze + t.redraw) * 1e3)
    show("input event → θ_mc shown, next frame", drawn, server)
    context.close()


# share of the time budget each section may take samples in (each takes at least one)
SHARES = {"open": 0.15, "frame": 0.0, "slider": 0.35, "drag": 0.1, "run": 0.25, "hip": 0.15}


def section(name: str, budget_s: float, fn, *args):
    """Run one section within its share of the budget; a failure is printed, not raised
    (the other sections still report)."""
    BUDGET_S["deadline"] = time.monotonic() + SHARES[name] * budget_s
    try:
        return fn(*args)
    except Exception as exc:  # a timeout in a loaded browser: say so and go on
        print(f"  {name}: failed ({type(exc).__name__}: {str(exc).splitlines()[0][:200]})")
        return None


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--moves", type=int, default=50, help="slider changes in the Fit tab")
    ap.add_argument("--loads", type=int, default=3, help="reloads after the first load")
    ap.add_argument("--drags", type=int, default=4)
    ap.add_argument("--runs", type=int, default=2)
    ap.add_argument("--hips", type=int, default=10)
    ap.add_argument(
        "--budget",
        type=float,
        default=120.0,
        help="s of sampling in all (shared by the sections); the set-up comes on top",
    )
    args = ap.parse_args()
    from playwright.sync_api import sync_playwright

    global CPU
    CPU = BrowserCpu()
    time_builds()
    started = time.monotonic()
    budget = args.budget
    print(f"studio latency in Debian's Chromium, software WebGL; {os.cpu_count()} cores")
    with serve_app() as live, sync_playwright() as p:
        browser = launch(p)
        try:
            design = live.create_design("bench latency")
            opened = section("open", budget, bench_open, live, browser, design["id"], args.loads)
            if opened is not None:
                context, page, frame, session = opened
                wait_for_scene(frame, ROBOT)
                section("frame", budget, bench_frame, frame)
                section("slider", budget, bench_slider, page, frame, session, args.moves)
                section("drag", budget, bench_drag, page, frame, session, args.drags)
                context.close()
            section("run", budget, bench_run, live, browser, design["id"], args.runs)
            section("hip", budget, bench_hip, live, browser, args.hips)
        finally:
            browser.close()
    print(f"total {time.monotonic() - started:.0f} s; {load()}")


if __name__ == "__main__":
    main()
