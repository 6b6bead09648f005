"""The report as one self-contained HTML file: styles inline, plots as inline SVG, no
script and no network access, so the downloaded file reads the same anywhere."""

from __future__ import annotations

import math
from html import escape

from .rows import Plot, Report, Row, Value

COLOURS = ("#1f6fd1", "#d1481f", "#2a9d52", "#8a3ffc", "#b8860b", "#0f9fb0", "#c2185b", "#555")
VERDICT_CLASS = {"agrees": "ok", "differs": "diff", "fails": "bad", "not run": "skip"}

CSS = """
body { font: 14px/1.45 system-ui, sans-serif; margin: 0; color: #1d2430; background: #f6f7f9; }
main { max-width: 1280px; margin: 0 auto; padding: 1rem; }
h1 { font-size: 1.4rem; margin: .2rem 0 .6rem; } h2 { font-size: 1.1rem; margin: 1.4rem 0 .4rem; }
.meta { display: flex; flex-wrap: wrap; gap: .4rem 1.4rem; color: #445; }
.counts span { margin-right: 1rem; }
table.rows { border-collapse: collapse; width: 100%; background: #fff; font-size: 13px; }
table.rows th { text-align: left; background: #eef1f5; padding: 4px 6px; border-bottom: 1px solid #ccd; position: sticky; top: 0; }
table.rows { table-layout: fixed; }
table.rows th:nth-child(1) { width: 8%; } table.rows th:nth-child(2) { width: 21%; }
table.rows th:nth-child(3) { width: 12%; } table.rows th:nth-child(4) { width: 14%; }
table.rows th:nth-child(5) { width: 20%; } table.rows th:nth-child(6) { width: 7%; }
table.rows th:nth-child(7) { width: 18%; }
table.rows td { overflow-wrap: anywhere; padding: 4px 6px; border-bottom: 1px solid #e6e8ec; vertical-align: top; }
td.num { font-variant-numeric: tabular-nums; }
.label { color: #667; font-size: 12px; }
.verdict { font-weight: 600; white-space: nowrap; }
.ok { color: #1b7a3a; } .diff { color: #9a5a00; } .bad { color: #b00020; } .skip { color: #667; }
tr.plot td { background: #fbfcfd; }
svg.plot { max-width: 100%; height: auto; background: #fff; }
.why { font-size: 12px; color: #445; }
"""


def fmt(v: float | None) -> str:
    if v is None:
        return "—"
    if v == 0:
        return "0"
    a = abs(v)
    return f"{v:.4e}" if a < 1e-3 or a >= 1e5 else f"{v:.6g}"


def fmt_rel(v: float | None) -> str:
    if v is None:
        return "—"
    return "0" if v == 0 else f"{v:+.1e}"


def _value(v: Value, unit: str) -> str:
    number = "" if v.value is None else f"{fmt(v.value)}"
    text = f" <span class='label'>{escape(v.text)}</span>" if v.text else ""
    return f"<div>{number}{text} <span class='label'>{escape(v.label)}</span></div>"


# ----------------------------------------------------------------- SVG
def _ticks(lo: float, hi: float, n: int = 5) -> list[float]:
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi <= lo:
        return [lo]
    raw = (hi - lo) / n
    mag = 10 ** math.floor(math.log10(raw))
    step = next(m * mag for m in (1, 2, 2.5, 5, 10) if m * mag >= raw)
    start = math.ceil(lo / step) * step
    out, v = [], start
    while v <= hi + 1e-12 * step:
        out.append(round(v, 12))
        v += step
    return out


def svg_plot(plot: Plot, width: int = 720, height: int = 320) -> str:
    """An inline SVG of the plot's curves with axes, ticks and a legend."""
    xs = [x for c in plot.curves for x in c.x if math.isfinite(x)]
    ys = [y for c in plot.curves for y in c.y if math.isfinite(y)]
    if not xs or not ys:
        return ""
    x0, x1, y0, y1 = min(xs), max(xs), min(ys), max(ys)
    if x1 == x0:
        x0, x1 = x0 - 1, x1 + 1
    if y1 == y0:
        y0, y1 = y0 - 1, y1 + 1
    pad = 0.05 * (y1 - y0)
    y0, y1 = y0 - pad, y1 + pad
    left, right, top, bottom = 64, 180, 28, 44
    w, h = width - left - right, height - top - bottom

    def X(x: float) -> float:
        return left + (x - x0) / (x1 - x0) * w

    def Y(y: float) -> float:
        return top + (1 - (y - y0) / (y1 - y0)) * h

    out = [
        f'<svg class="plot" xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {width} {height}" '
        f'width="{width}" height="{height}" role="img" aria-label="{escape(plot.title)}">',
        f'<text x="{left}" y="18" font-size="13" font-weight="600">{escape(plot.title)}</text>',
        f'<rect x="{left}" y="{top}" width="{w}" height="{h}" fill="none" stroke="#99a"/>',
    ]
    for t in _ticks(x0, x1):
        out.append(
            f'<line x1="{X(t):.1f}" y1="{top + h}" x2="{X(t):.1f}" y2="{top + h + 4}" stroke="#99a"/>'
        )
        out.append(
            f'<text x="{X(t):.1f}" y="{top + h + 16}" font-size="11" text-anchor="middle">{t:g}</text>'
        )
    for t in _ticks(y0, y1):
        out.append(
            f'<line x1="{left}" y1="{Y(t):.1f}" x2="{left + w}" y2="{Y(t):.1f}" stroke="#eee"/>'
        )
        out.append(
            f'<text x="{left - 6}" y="{Y(t) + 4:.1f}" font-size="11" text-anchor="end">{t:g}</text>'
        )
    out.append(
        f'<text x="{left + w / 2}" y="{height - 8}" font-size="12" text-anchor="middle">{escape(plot.x_label)}</text>'
    )
    out.append(
        f'<text x="14" y="{top + h / 2}" font-size="12" text-anchor="middle" '
        f'transform="rotate(-90 14 {top + h / 2})">{escape(plot.y_label)}</text>'
    )
    for k, c in enumerate(plot.curves):
        colour = COLOURS[k % len(COLOURS)]
        pts = [
            (X(x), Y(y))
            for x, y in zip(c.x, c.y, strict=True)
            if math.isfinite(x) and math.isfinite(y)
        ]
        if c.style == "dots":
            out += [
                f'<circle cx="{px:.1f}" cy="{py:.1f}" r="3" fill="{colour}"/>' for px, py in pts
            ]
        else:
            dash = ' stroke-dasharray="6 4"' if c.style == "dashed" else ""
            path = " ".join(f"{px:.1f},{py:.1f}" for px, py in pts)
            out.append(
                f'<polyline points="{path}" fill="none" stroke="{colour}" stroke-width="1.6"{dash}/>'
            )
        ly = top + 12 + 16 * k
        out.append(
            f'<line x1="{left + w + 10}" y1="{ly}" x2="{left + w + 30}" y2="{ly}" stroke="{colour}" stroke-width="2"/>'
        )
        out.append(
            f'<text x="{left + w + 34}" y="{ly + 4}" font-size="11">{escape(c.label)}</text>'
        )
    out.append("</svg>")
    return "".join(out)


# ----------------------------------------------------------------- page
def _row_html(row: Row) -> str:
    cls = VERDICT_CLASS[row.verdict]
    why = escape(row.reason)
    if row.doc:
        why += f" <span class='label'>(see {escape(row.doc)})</span>"
    studio = "".join(_value(v, row.unit) for v in row.studio)
    html = (
        f"<tr id='{escape(row.id)}' data-verdict='{escape(row.verdict)}'>"
        f"<td>{escape(row.source)}</td>"
        f"<td>{escape(row.quantity)}<div class='label'>{escape(row.unit)}</div></td>"
        f"<td class='num'>{_value(row.paper, row.unit)}</td>"
        f"<td class='num'>{studio}</td>"
        f"<td class='num'>{_value(row.check, row.unit)}<div class='label'>{escape(row.check_method)}</div></td>"
        f"<td class='num'>{fmt_rel(row.rel_diff)}<div class='label'>paper {fmt_rel(row.paper_rel_diff)}</div></td>"
        f"<td><span class='verdict {cls}'>{escape(row.verdict)}</span><div class='why'>{why}</div></td>"
        "</tr>"
    )
    if row.plot is not None:
        html += f"<tr class='plot'><td></td><td colspan='6'>{svg_plot(row.plot)}</td></tr>"
    return html


FAMILY_TITLES = {
    "tracked": "Tracked in-pipe robot — Virtual prototyping, design and analysis of an in-pipe "
    "inspection mobile robot",
    "rolling": "Rolling quadrupeds SQR and CQR — Two bioinspired mobile manipulators with "
    "rolling locomotion",
}


def report_html(report: Report) -> str:
    """The whole report as a self-contained HTML document."""
    counts = report.counts()
    engines = ", ".join(f"{e.name} {e.version or 'not installed'}" for e in report.engines)
    times = ", ".join(f"{k} {v:.1f} s" for k, v in report.seconds.items())
    parts = [
        "<!doctype html><html lang='en'><head><meta charset='utf-8'>",
        "<meta name='viewport' content='width=device-width, initial-scale=1'>",
        f"<title>{escape(report.title)}</title><style>{CSS}</style></head><body><main>",
        f"<h1>{escape(report.title)}</h1>",
        "<div class='meta'>",
        f"<span>Locomotion Studio <b>{escape(report.studio_version)}</b></span>",
        f"<span>created <b>{escape(report.created)}</b></span>",
        f"<span>subset <b>{escape(report.subset)}</b> ({escape(times)})</span>",
        f"<span>engines: {escape(engines)}</span></div>",
        "<p class='counts'>"
        + "".join(
            f"<span class='{VERDICT_CLASS[v]}'>{n} {escape(v)}</span>" for v, n in counts.items()
        )
        + "</p>",
        "<p class='why'>Each row: the paper's value (its stated figure, or its printed equation "
        "evaluated), the studio's value(s), an independent check (MuJoCo on the studio's export "
        "or model, a closed form, a sympy derivation) and the relative difference studio − check. "
        "<b>agrees</b>: studio, check and paper match; <b>differs</b>: studio and check match, "
        "the paper does not, for the reason given; <b>fails</b>: the studio disagrees with its "
        "check; <b>not run</b>: the check's engine is not installed.</p>",
    ]
    head = (
        "<tr><th>source</th><th>quantity</th><th>paper</th><th>studio</th><th>independent check</th>"
        "<th>Δ rel</th><th>verdict</th></tr>"
    )
    for family, title in FAMILY_TITLES.items():
        rows = [r for r in report.rows if r.family == family]
        if not rows:
            continue
        parts.append(f"<h2 id='{family}'>{escape(title)}</h2>")
        parts.append(
            "<p class='counts'>"
            + "".join(
                f"<span class='{VERDICT_CLASS[v]}'>{sum(r.verdict == v for r in rows)} {escape(v)}</span>"
                for v in VERDICT_CLASS
            )
            + "</p>"
        )
        parts.append(f"<table class='rows' data-family='{family}'><thead>{head}</thead><tbody>")
        parts += [_row_html(r) for r in rows]
        parts.append("</tbody></table>")
    parts.append("</main></body></html>\n")
    return "".join(parts)
