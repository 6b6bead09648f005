"""The validation routes serve the committed report: the typed JSON, the self-contained HTML
file to download, one row's plot as SVG, the page; a missing report or row is a 404 naming
what is missing."""

from __future__ import annotations

import json

import pytest

from app.core.validation import read_report, report_html
from app.core.validation.stored import STORED_REPORT


def test_report_json_is_the_committed_file(client):
    r = client.get("/api/validation")
    assert r.status_code == 200
    assert r.json() == json.loads(STORED_REPORT.read_text(encoding="utf-8"))


def test_report_html_downloads_the_self_contained_page(client):
    r = client.get("/api/validation/report.html")
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/html")
    assert r.headers["content-disposition"] == 'attachment; filename="validation-report.html"'
    assert r.text == report_html(read_report(STORED_REPORT))


def test_plot_of_a_row(client):
    row = next(r for r in read_report(STORED_REPORT).rows if r.plot is not None)
    r = client.get("/api/validation/plot.svg", params={"row": row.id})
    assert r.status_code == 200 and r.headers["content-type"] == "image/svg+xml"
    assert r.text.startswith("<svg") and row.plot.curves[0].label in r.text


@pytest.mark.parametrize("row", ["nope", "tracked/eq3.3/slip"])  # unknown; a row without plot
def test_plot_of_an_unknown_row_is_404(client, row):
    r = client.get("/api/validation/plot.svg", params={"row": row})
    assert r.status_code == 404 and r.json()["detail"][0]["loc"] == ["query", "row"]


def test_plot_needs_a_row_and_bounds_it(client):
    assert client.get("/api/validation/plot.svg").status_code == 422
    assert client.get("/api/validation/plot.svg", params={"row": "x" * 201}).status_code == 422


def test_missing_report_is_404(client, tmp_path, monkeypatch):
    monkeypatch.setattr("app.core.validation.stored.STORED_REPORT", tmp_path / "none.json")
    for path in ("/api/validation", "/api/validation/report.html"):
        r = client.get(path)
        assert r.status_code == 404 and "make validate" in r.json()["detail"][0]["msg"]


def test_page_and_links(client):
    page = client.get("/validation")
    assert page.status_code == 200 and 'src="/static/js/validation.js"' in page.text
    assert 'href="/api/validation/report.html"' in page.text
    for path in ("/", "/static/studio.html"):
        assert 'href="/validation"' in client.get(path).text, path
