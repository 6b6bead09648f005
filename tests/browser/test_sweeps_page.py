"""The sweeps page in a real browser: opened from the studio on the design, a small grid
sweep, its summary and plot, the design's sweeps, "Open in studio" (one design per point,
made by ``POST /api/sweeps/{id}/points/{index}/design`` from the design as it was swept)."""

from __future__ import annotations

import json
import re
from urllib.parse import quote

import pytest

from tests.browser.conftest import screenshot

pytestmark = pytest.mark.browser

PARAMETERS = {
    "pipe.diameter": {"grid": [0.22, 0.3, 4]},
    "joints.left_front_ring": {"grid": [1.4, 1.8, 3]},
}
N = 12


def _designs_named(live, name: str) -> list[dict]:
    status, body = live.request("GET", f"/api/designs?q={quote(name)}&limit=200")
    assert status == 200, body
    return [d for d in body["items"] if d["name"] == name]


def _open_point(page, sweep_id: str, index: int, status: int):
    """Click "Open in studio" on the selected point: the page asks the point's route (answered
    ``status``), opens the studio on the design it gives (the tab is closed again); its id."""
    route = f"/api/sweeps/{sweep_id}/points/{index}/design"
    with (
        page.expect_response(lambda r: r.url.endswith(route)) as answer,
        page.expect_popup() as info,
    ):
        page.get_by_role("button", name="Open in studio").click()
    assert answer.value.request.method == "POST"
    assert answer.value.status == status
    studio = info.value
    studio.wait_for_url(re.compile(r"/studio/[0-9a-f]{32}$"))
    design_id = studio.url.rsplit("/", 1)[1]
    studio.close()
    link = page.locator("#studio-link")
    assert link.get_attribute("href") == f"/studio/{design_id}"
    return design_id


def test_sweep_from_the_studio(live, new_page, artifacts):
    base = live.create_design("Sweep base robot")
    page = new_page()
    page.goto(f"{live.base_url}/studio/{base['id']}")
    sweeps_link = page.get_by_role("link", name="Sweeps")
    assert sweeps_link.get_attribute("href") == f"/static/sweeps.html?design={base['id']}"
    with page.expect_popup() as info:
        sweeps_link.click()
    sw = info.value
    sw.set_default_timeout(30_000)
    sw.wait_for_url(re.compile(r"/static/sweeps\.html\?design=[0-9a-f]{32}"))

    # the design is preselected as the base, with no sweeps yet
    assert sw.locator("#design-id").input_value() == base["id"]
    sw.get_by_text("base: “Sweep base robot” (tracked, revision 1)").wait_for()
    sw.get_by_text("No sweeps of this design yet.").wait_for()
    assert sw.locator("#family").input_value() == "tracked"

    # a small grid sweep: 4 diameters × 3 ring angles
    sw.locator("#parameters").fill(json.dumps(PARAMETERS))
    sw.locator("#analyses").fill("fit")
    sw.get_by_role("button", name="Start sweep").click()
    sw.locator("#status").filter(has_text=f"done: {N} / {N} points").wait_for()
    assert re.search(r"[?&]id=[0-9a-f]{32}", sw.url) and f"design={base['id']}" in sw.url
    sweep_id = re.search(r"id=([0-9a-f]{32})", sw.url).group(1)

    # the plot: one circle per point, all of them plotted (the poll that sees the end says
    # "done" first and fetches the rows once more: the plot may still be an earlier poll's)
    sw.locator("#plotted").filter(has_text=re.compile(f"^plotted {N} of {N} points$")).wait_for()
    assert sw.locator("#plot circle").count() == N

    # the summary statistics of the results route, as a table
    summary = sw.locator("#summary")
    summary.locator("tr[data-column='fit.fits']").wait_for()
    status, body = live.request("GET", f"/api/sweeps/{sweep_id}?summary=true&limit=0")
    assert status == 200, body
    expected = body["summary"]
    diameter = summary.locator("tr[data-column='pipe.diameter'] td")
    assert [diameter.nth(i).inner_text() for i in (1, 2, 3)] == ["12", "0.2200", "0.3000"]
    fits = summary.locator("tr[data-column='fit.fits'] td")
    assert fits.nth(1).inner_text() == str(expected["fit.fits"]["count"])
    assert fits.nth(6).inner_text() == f"{100 * expected['fit.fits']['true_fraction']:.1f} %"
    mean = summary.locator("tr[data-column='fit.min_clearance'] td").nth(4).inner_text()
    assert float(mean) == pytest.approx(expected["fit.min_clearance"]["mean"], rel=1e-3)
    assert sw.locator("#summary-errors").inner_text() == "rows with an error: 0"

    # the design's sweeps list it: status, size, created, open
    row = sw.locator(f"#history tr[data-sweep-id='{sweep_id}']")
    row.wait_for()
    cells = row.locator("td")
    assert cells.nth(0).inner_text() == "done"
    assert cells.nth(1).inner_text() == f"{N} points"
    assert cells.nth(2).inner_text().strip()
    assert row.get_by_role("link", name="open").count() == 1
    screenshot(sw, artifacts, "60-sweeps-page-done")

    # the base design changes after the sweep: the point's design must be the swept one
    status, current = live.request("GET", f"/api/designs/{base['id']}")
    tracked = dict(current["tracked"])
    tracked["mechanism"] = {**tracked["mechanism"], "arm_length": 0.06}
    status, body = live.request(
        "PUT", f"/api/designs/{base['id']}", {"revision": current["revision"], "tracked": tracked}
    )
    assert status == 200, body

    # "Open in studio" twice on one point: the same design, made once
    point = sw.locator("#plot circle[data-index='7']")
    point.click()
    assert "sel" in point.get_attribute("class")
    first = _open_point(sw, sweep_id, 7, 201)
    second = _open_point(sw, sweep_id, 7, 200)
    assert first == second
    name = f"Sweep {sweep_id[:8]} · point 7"
    assert [d["id"] for d in _designs_named(live, name)] == [first]

    status, made = live.request("GET", f"/api/designs/{first}")
    assert status == 200
    status, rows = live.request("GET", f"/api/sweeps/{sweep_id}?offset=7&limit=1")
    point_row = rows["rows"][0]
    assert point_row["index"] == 7
    assert made["tracked"]["pipe"]["diameter"] == pytest.approx(point_row["pipe.diameter"])
    assert made["tracked"]["joints"]["left_front_ring"] == pytest.approx(
        point_row["joints.left_front_ring"]
    )
    assert made["tracked"]["pipe"]["shape"] == "circular"
    # built from the base design as swept (revision 1), not its current state
    assert made["tracked"]["mechanism"]["arm_length"] == pytest.approx(
        base["tracked"]["mechanism"]["arm_length"]
    )
    assert made["forked_from"] == base["id"]
    screenshot(sw, artifacts, "61-sweeps-page-point")

    # a reload (or a new tab) finds the sweep in the design's list and reopens it
    fresh = new_page()
    fresh.goto(f"{live.base_url}/static/sweeps.html?design={base['id']}")
    fresh.locator(f"#history tr[data-sweep-id='{sweep_id}']").get_by_role(
        "link", name="open"
    ).click()
    fresh.locator("#status").filter(has_text=f"done: {N} / {N} points").wait_for()
    assert fresh.locator("#plot circle").count() == N
    fresh.locator("#plot circle[data-index='7']").click()
    assert _open_point(fresh, sweep_id, 7, 200) == first  # the sweep remembers it: no duplicate
    assert len(_designs_named(live, name)) == 1


def test_a_sweep_larger_than_the_rows_fetched_says_so(live, new_page, artifacts):
    page = new_page()
    page.set_default_timeout(60_000)
    page.goto(f"{live.base_url}/static/sweeps.html")
    params = {
        "pipe.diameter": {"grid": [0.22, 0.3, 143]},
        "joints.left_front_ring": {"grid": [1.4, 1.8, 141]},
    }
    page.locator("#parameters").fill(json.dumps(params))
    page.get_by_role("button", name="Start sweep").click()
    total = 143 * 141
    page.locator("#status").filter(has_text=f"done: {total} / {total} points").wait_for()
    note = page.locator("#plotted")
    note.filter(has_text=f"of {total} points").wait_for()
    assert note.inner_text().startswith(f"plotted 20000 of {total} points: only the first 20000")
    assert page.locator("#plot circle").count() == 20000
    # the summary covers all the points, not only those plotted
    counts = page.locator("#summary tr[data-column='pipe.diameter'] td").nth(1)
    assert counts.inner_text() == str(total)
    screenshot(page, artifacts, "62-sweeps-page-truncated")


def test_a_sweep_point_that_fits_opens_showing_fits(live, new_page, artifacts):
    """An ``autofit`` sweep point whose row says it fits opens in the studio at the joints
    auto-fit found there, and the Fit tab says "✓ Fits" (the base design's joints do not fit
    that pipe, so a point opened at them would say "Does not fit")."""
    from app.core.tracked.autofit import autofit
    from app.core.tracked.mechanism import Mechanism
    from app.core.tracked.pipes import Pipe
    from app.viewer import tracked_fit_scene as fs
    from app.viewer import tracked_scene as ts
    from tests.browser.conftest import close_webgl_notice, viewer_frame, wait_for_scene

    base = live.create_design("Autofit sweep base")
    diameters = [0.22, 0.28, 0.3]
    sw = new_page()
    sw.set_default_timeout(60_000)
    sw.goto(f"{live.base_url}/static/sweeps.html?design={base['id']}")
    sw.get_by_text("base: “Autofit sweep base” (tracked, revision 1)").wait_for()
    sw.locator("#parameters").fill(json.dumps({"pipe.diameter": {"values": diameters}}))
    sw.locator("#fixed").fill("{}")
    sw.locator("#analyses").fill("autofit")
    sw.get_by_role("button", name="Start sweep").click()
    sw.locator("#status").filter(has_text="done: 3 / 3 points").wait_for()
    sweep_id = re.search(r"id=([0-9a-f]{32})", sw.url).group(1)
    status, body = live.request("GET", f"/api/sweeps/{sweep_id}?limit=3")
    assert status == 200, body
    row = next(r for r in body["rows"] if r["pipe.diameter"] == pytest.approx(0.28))
    assert row["autofit.fits"] is True
    pipe = {**base["tracked"]["pipe"], "diameter": 0.28}
    status, at_base = live.request(
        "POST", "/api/tracked/fit", {"pipe": pipe, "joints": base["tracked"]["joints"]}
    )
    assert status == 200 and at_base["fits"] is False, at_base  # the base joints do not fit

    sw.locator(f"#plot circle[data-index='{row['index']}']").click()
    with sw.expect_popup() as info:
        sw.get_by_role("button", name="Open in studio").click()
    studio = info.value
    studio.set_default_timeout(60_000)
    studio.wait_for_url(re.compile(r"/studio/[0-9a-f]{32}$"))
    design_id = studio.url.rsplit("/", 1)[1]
    status, made = live.request("GET", f"/api/designs/{design_id}")
    assert made["tracked"]["pipe"]["diameter"] == pytest.approx(0.28)
    # the point's design holds auto-fit's joints (the core's, in this process: the API's
    # heavy routes share the loaded machine with the browser)
    found = autofit(Mechanism(**made["tracked"]["mechanism"]), Pipe(**pipe))
    assert found.joints is not None and found.fit.fits
    assert made["tracked"]["joints"] == pytest.approx(found.joints.model_dump())

    frame = viewer_frame(studio)
    wait_for_scene(frame, ts.ROBOT_NODES + (fs.NODE_PIPE,))
    frame.get_by_role("tab", name="Fit").click()
    close_webgl_notice(frame)
    frame.get_by_text("✓ Fits").first.wait_for()
    assert frame.get_by_text("Does not fit").count() == 0
    screenshot(studio, artifacts, "63-sweep-point-opens-fitting")


# ------------------------------------------------------------------------------ optimisation
def _variable_row(page, index: int = 0):
    return page.locator("#opt-variables .opt-row").nth(index)


def _set_variable(row, path: str, lo: float, hi: float) -> None:
    row.locator(".opt-path").select_option(path)
    row.locator(".opt-lo").fill(str(lo))
    row.locator(".opt-hi").fill(str(hi))


def test_optimise_the_base_design_from_the_sweeps_page(live, new_page, artifacts):
    """A small bounded optimisation end to end: a refused spec explained beside its field,
    then the search, its progress and result, checked against the envelope computed anew at
    the best parameters; the best design opened in the studio; a long search cancelled."""
    from app.viewer import tracked_scene as ts
    from tests.browser.conftest import capture_scene, viewer_frame, wait_for_scene

    base = live.create_design("Optimise base robot")
    page = new_page()
    page.set_default_timeout(60_000)
    page.goto(f"{live.base_url}/static/sweeps.html?design={base['id']}")
    page.get_by_text("base: “Optimise base robot” (tracked, revision 1)").wait_for()
    page.locator("#optimize-form[data-ready='true']").wait_for()
    page.get_by_text("optimises “Optimise base robot”").wait_for()

    # the form offers the server's outputs, goals and the design's fields with their bounds
    status, openapi = live.request("GET", "/openapi.json")
    limits = openapi["components"]["schemas"]["OptimizeSpec"]["properties"]["max_evaluations"]
    most = page.locator("#opt-max-evaluations")
    assert most.get_attribute("max") == str(int(limits["maximum"]))
    assert most.input_value() == str(limits["default"])
    arm = openapi["components"]["schemas"]["Mechanism"]["properties"]["arm_length"]
    page.locator("#opt-objective").select_option("envelope.round_min_diameter")
    page.locator("#opt-sense").select_option("min")
    row = _variable_row(page)
    row.locator(".opt-path").select_option("mechanism.arm_length")
    assert float(row.locator(".opt-lo").get_attribute("max")) == arm["maximum"]
    assert float(row.locator(".opt-lo").get_attribute("min")) == arm["minimum"]
    # the default bounds are around the base design's own value (±20 %)
    value = base["tracked"]["mechanism"]["arm_length"]
    assert float(row.locator(".opt-lo").input_value()) == pytest.approx(0.8 * value, rel=1e-5)
    assert float(row.locator(".opt-hi").input_value()) == pytest.approx(1.2 * value, rel=1e-5)

    # refused by the server: the reason in words beside the parameter, nothing started
    _set_variable(row, "mechanism.arm_length", 0.1, 0.05)
    most.fill("6")
    page.get_by_role("button", name="Start optimisation").click()
    error = row.locator(".field-error")
    error.filter(has_text="needs lo < hi").wait_for()
    assert error.inner_text() == "422: needs lo < hi"
    assert page.locator("#opt-status").inner_text() == "No optimisation yet."
    most.fill("100000")
    _set_variable(row, "mechanism.arm_length", 0.05, 0.1)
    page.get_by_role("button", name="Start optimisation").click()
    page.locator("#opt-max_evaluations-error").filter(has_text="500").wait_for()
    page.locator("#optimize-section").scroll_into_view_if_needed()
    screenshot(page, artifacts, "64-optimise-refused")

    # a bounded search: at most 6 evaluations
    most.fill("6")
    page.get_by_role("button", name="Start optimisation").click()
    page.locator("#opt-status").filter(has_text=re.compile(r"^done: \d+ of at most 6")).wait_for()
    assert "done" in page.locator("#opt-status").inner_text()
    job_id = re.search(r"opt=([0-9a-f]{32})", page.url).group(1)
    status, job = live.request("GET", f"/api/optimize/jobs/{job_id}")
    assert status == 200 and job["status"] == "done", job
    result = job["result"]
    best = page.locator("#opt-best tr[data-quantity='mechanism.arm_length'] td").nth(1)
    shown_arm = float(best.get_attribute("data-value"))
    objective = page.locator("#opt-best tr[data-quantity='objective'] td").nth(1)
    shown_objective = float(objective.get_attribute("data-value"))
    assert shown_arm == result["optimum"]["mechanism.arm_length"]
    assert 0.05 <= shown_arm <= 0.1
    # independent evaluation: the envelope route on the base mechanism at the best arm length
    mechanism = {**base["tracked"]["mechanism"], "arm_length": shown_arm}
    status, envelope = live.request("POST", "/api/tracked/envelope", {"mechanism": mechanism})
    assert status == 200, envelope
    assert shown_objective == pytest.approx(envelope["round_min_diameter"], rel=1e-9)
    # the best of all the evaluations made (minimised), each one a dot of the plot
    made = [e["objective"] for e in job["evaluations"] if e["objective"] is not None]
    assert shown_objective == min(made)
    assert page.locator("#opt-plot circle").count() == len(made)
    assert page.locator("#opt-evaluations tbody tr").count() == result["n_evaluations"]
    # the row marked best and the grey dots are the server's verdicts, not the page's
    marked = page.locator("#opt-evaluations tbody tr.best")
    assert marked.count() == 1 and marked.get_attribute("data-evaluation") == str(job["best"] + 1)
    infeasible = [e for e in job["evaluations"] if e["objective"] is not None and not e["feasible"]]
    assert page.locator("#opt-plot circle[fill='#bbb']").count() == len(infeasible)
    assert page.locator("#opt-best-line").count() == 1
    csv = page.locator("#opt-csv")
    assert csv.get_attribute("href") == f"/api/optimize/jobs/{job_id}/result.csv"
    screenshot(page, artifacts, "65-optimise-done")

    # the best design in the studio: made on the server from the base design and the optimum
    with page.expect_popup() as info:
        page.get_by_role("button", name="Open the best design in the studio").click()
    studio = info.value
    studio.wait_for_url(re.compile(r"/studio/[0-9a-f]{32}$"))
    design_id = studio.url.rsplit("/", 1)[1]
    status, opened = live.request("GET", f"/api/designs/{design_id}")
    assert opened["tracked"]["mechanism"]["arm_length"] == pytest.approx(shown_arm)
    assert opened["forked_from"] == base["id"]
    studio.get_by_text("Optimise base robot · optimum").first.wait_for()
    frame = viewer_frame(studio)
    wait_for_scene(frame, ts.ROBOT_NODES)
    capture_scene(
        studio, frame, artifacts, "66-optimise-best-in-studio", (0, 100, 820, 790), robot=False
    )
    studio.close()

    # a long search (up to 500 elbow passages over three variables: COBYLA takes tens of
    # them, one of them converges within a few) cancelled: the best point so far stays
    page.locator("#opt-objective").select_option("elbow.worst_clearance")
    page.locator("#opt-sense").select_option("max")
    _set_variable(row, "elbow.bend_radius", 0.2, 0.6)
    for index, (path, lo, hi) in enumerate(
        [("pipe.diameter", 0.2, 0.3), ("mechanism.arm_length", 0.05, 0.1)], start=1
    ):
        page.locator("#opt-add-variable").click()
        _set_variable(_variable_row(page, index), path, lo, hi)
    most.fill("500")
    page.get_by_role("button", name="Start optimisation").click()
    page.locator("#opt-status").filter(has_text=re.compile(r"^running: [1-9]\d* of")).wait_for()
    page.get_by_role("button", name="Cancel optimisation").click()
    page.locator("#opt-status").filter(has_text="cancelled:").wait_for()
    assert "cancelled after" in page.locator("#opt-message").inner_text()
    cancelled_id = re.search(r"opt=([0-9a-f]{32})", page.url).group(1)
    status, job = live.request("GET", f"/api/optimize/jobs/{cancelled_id}")
    assert job["status"] == "cancelled" and job["result"]["n_evaluations"] < 500
    assert page.locator("#opt-best tr[data-quantity='elbow.bend_radius']").count() == 1
    screenshot(page, artifacts, "67-optimise-cancelled")


def test_optimise_a_rolling_design_from_the_sweeps_page(live, new_page, artifacts):
    """The form follows the base design's family: an SQR design offers its shell's fields
    and the rolling outputs; the result is the analysis computed anew at the best point."""
    status, base = live.request(
        "POST", "/api/designs", {"name": "Ball to lighten", "family": "sqr"}
    )
    assert status == 201, base
    page = new_page()
    page.set_default_timeout(60_000)
    page.goto(f"{live.base_url}/static/sweeps.html?design={base['id']}")
    page.get_by_text("base: “Ball to lighten” (sqr, revision 1)").wait_for()
    page.locator("#optimize-form[data-ready='true']").wait_for()
    page.get_by_text("optimises “Ball to lighten”").wait_for()
    objectives = page.locator("#opt-objective option")
    names = {objectives.nth(i).get_attribute("value") for i in range(objectives.count())}
    assert "sqr.I" in names and not any(n.startswith(("envelope.", "fit.")) for n in names)
    page.locator("#opt-objective").select_option("sqr.I")
    row = _variable_row(page)
    mass = base["rolling"]["shell"]["M_ball"]
    _set_variable(row, "shell.M_ball", 0.5 * mass, 1.5 * mass)
    page.locator("#opt-max-evaluations").fill("4")
    page.get_by_role("button", name="Start optimisation").click()
    page.locator("#opt-status").filter(has_text=re.compile(r"^done: \d+ of at most 4")).wait_for()
    best = page.locator("#opt-best tr[data-quantity='shell.M_ball'] td").nth(1)
    shown_mass = float(best.get_attribute("data-value"))
    shown = float(
        page.locator("#opt-best tr[data-quantity='objective'] td")
        .nth(1)
        .get_attribute("data-value")
    )
    assert 0.5 * mass <= shown_mass <= 1.5 * mass
    # the analysis route on the design at the best shell mass: the same inertia
    rolling = {**base["rolling"], "shell": {**base["rolling"]["shell"], "M_ball": shown_mass}}
    status, analysis = live.request("POST", "/api/rolling/sqr/analyze", {"design": rolling})
    assert status == 200, analysis
    assert shown == pytest.approx(analysis["I"], rel=1e-9)
    page.locator("#opt-result").scroll_into_view_if_needed()
    screenshot(page, artifacts, "68-optimise-rolling-done")
