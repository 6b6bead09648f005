"""The validation page in a real browser: opened from the landing page, the committed report
as tables per paper with verdicts and plots, the filters, and the HTML report downloaded."""

from __future__ import annotations

import json

import pytest

from app.core.validation.stored import STORED_REPORT
from tests.browser.conftest import screenshot

pytestmark = pytest.mark.browser


def test_validation_page(live, new_page, artifacts):
    report = json.loads(STORED_REPORT.read_text(encoding="utf-8"))
    rows = report["rows"]
    page = new_page()
    page.goto(f"{live.base_url}/")
    page.get_by_role("link", name="Validation").click()
    page.wait_for_url(f"{live.base_url}/validation")
    page.locator("table.vrows tbody tr[data-verdict]").first.wait_for()

    # every row of the report, in two tables (one per paper), with its verdict
    shown = page.locator("table.vrows tbody tr[data-verdict]")
    assert shown.count() == len(rows)
    assert page.locator("table.vrows[data-family='tracked'] tr[data-verdict]").count() == sum(
        r["family"] == "tracked" for r in rows
    )
    first = rows[0]
    cell = page.locator(f"tr[id='{first['id']}'] .verdict")
    assert cell.inner_text() == first["verdict"]
    meta = page.locator("#meta").inner_text()
    assert f"Locomotion Studio {report['studio_version']}" in meta and report["created"] in meta
    mujoco = next(e for e in report["engines"] if e["name"] == "MuJoCo")
    assert f"MuJoCo {mujoco['version']}" in meta

    screenshot(page, artifacts, "validation-page-top")

    # plots: one image per row with a plot, drawn from the SVG route
    with_plot = [r for r in rows if r["plot"]]
    imgs = page.locator("tr.plot img")
    assert imgs.count() == len(with_plot)
    img = imgs.first
    img.scroll_into_view_if_needed()
    page.wait_for_function("(el) => el.complete && el.naturalWidth > 0", arg=img.element_handle())
    screenshot(page, artifacts, "validation-page")

    # filters: the rows that differ from the paper, then a search
    page.locator("#verdict").select_option("differs")
    differs = [r for r in rows if r["verdict"] == "differs"]
    assert shown.count() == len(differs)
    assert page.locator("#count").inner_text() == f"{len(differs)} of {len(rows)} rows"
    page.locator("#verdict").select_option("")
    page.locator("#search").fill("Fig. 15")
    fig15 = [
        r
        for r in rows
        if "fig. 15" in f"{r['source']} {r['quantity']} {r['id']} {r['reason']}".lower()
    ]
    assert shown.count() == len(fig15) > 0
    page.locator("table.vrows").first.scroll_into_view_if_needed()
    screenshot(page, artifacts, "validation-page-fig15")

    # the downloadable report is the self-contained HTML file
    with page.expect_download() as info:
        page.locator("#download-html").click()
    path = info.value.path()
    html = open(path, encoding="utf-8").read()
    assert info.value.suggested_filename == "validation-report.html"
    assert "<script" not in html and html.count("<svg") == len(with_plot)
    status, body = live.request("GET", "/api/validation")
    assert status == 200 and body["created"] == report["created"]
