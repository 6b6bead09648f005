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

    # the plot: one circle per point, all of them plotted
    assert sw.locator("#plot circle").count() == N
    assert sw.locator("#plotted").inner_text() == f"plotted {N} of {N} points"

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
