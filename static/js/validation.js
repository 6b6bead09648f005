// The validation page: the committed report (GET /api/validation) as tables per paper, with
// each row's plot from GET /api/validation/plot.svg and filters by paper, verdict and text.
// The papers (their titles) and the verdicts: the vocabulary (GET /api/vocabulary).
import { $, api, el, vocabulary } from "./common.js";

// how a verdict looks (the page's style sheet); the verdicts themselves are the vocabulary's
const VERDICT_CLASS = { agrees: "ok", differs: "diff", fails: "bad", "not run": "skip" };
let papers = []; // [{name, label, description: the title}]
let verdicts = []; // [{name, description}]

function fmt(v) {
  if (v === null || v === undefined) return "—";
  if (v === 0) return "0";
  const a = Math.abs(v);
  return a < 1e-3 || a >= 1e5 ? v.toExponential(4) : String(Number(v.toPrecision(6)));
}

function fmtRel(v) {
  if (v === null || v === undefined) return "—";
  if (v === 0) return "0";
  const s = v.toExponential(1);
  return v > 0 ? `+${s}` : s;
}

function valueCell(v) {
  const parts = [];
  if (v.value !== null && v.value !== undefined) parts.push(fmt(v.value), " ");
  if (v.text) parts.push(el("span", { class: "label" }, v.text), " ");
  parts.push(el("span", { class: "label" }, v.label));
  return el("div", {}, ...parts);
}

function rowElements(row) {
  const why = el("div", { class: "why" }, row.reason || "");
  if (row.doc) why.append(" ", el("span", { class: "label" }, `(see ${row.doc})`));
  const tr = el(
    "tr",
    { id: row.id, "data-verdict": row.verdict },
    el("td", {}, row.source),
    el("td", {}, row.quantity, el("div", { class: "label" }, row.unit)),
    el("td", { class: "num" }, valueCell(row.paper)),
    el("td", { class: "num" }, ...row.studio.map(valueCell)),
    el("td", { class: "num" }, valueCell(row.check), el("div", { class: "label" }, row.check_method)),
    el("td", { class: "num" }, fmtRel(row.rel_diff), el("div", { class: "label" }, `paper ${fmtRel(row.paper_rel_diff)}`)),
    el("td", {}, el("span", { class: `verdict ${VERDICT_CLASS[row.verdict]}` }, row.verdict), why),
  );
  const out = [tr];
  if (row.plot) {
    const img = el("img", {
      src: `/api/validation/plot.svg?row=${encodeURIComponent(row.id)}`,
      alt: row.plot.title,
      loading: "lazy",
      width: "720",
      height: "320",
    });
    out.push(el("tr", { class: "plot", "data-for": row.id }, el("td", {}), el("td", { colspan: "6" }, img)));
  }
  return out;
}

function render(report) {
  const family = $("#family").value;
  const verdict = $("#verdict").value;
  const text = $("#search").value.trim().toLowerCase();
  const box = $("#report");
  box.replaceChildren();
  let shown = 0;
  for (const { name: fam, description: title } of papers) {
    if (family && fam !== family) continue;
    const rows = report.rows.filter(
      (r) =>
        r.family === fam &&
        (!verdict || r.verdict === verdict) &&
        (!text || `${r.source} ${r.quantity} ${r.id} ${r.reason}`.toLowerCase().includes(text)),
    );
    if (!rows.length) continue;
    shown += rows.length;
    const head = el(
      "tr",
      {},
      ...["source", "quantity", "paper", "studio", "independent check", "Δ rel", "verdict"].map((h) => el("th", {}, h)),
    );
    const body = el("tbody", {});
    for (const r of rows) body.append(...rowElements(r));
    const all = report.rows.filter((r) => r.family === fam);
    const summary = el(
      "p",
      { class: "counts family-counts" },
      ...verdicts.map(({ name: v }) =>
        el("span", { class: VERDICT_CLASS[v] }, `${all.filter((r) => r.verdict === v).length} ${v}`),
      ),
    );
    box.append(
      el("h2", { id: fam }, title),
      summary,
      el("table", { class: "vrows", "data-family": fam }, el("thead", {}, head), body),
    );
  }
  $("#count").textContent = `${shown} of ${report.rows.length} rows`;
}

function showMeta(report) {
  const counts = Object.fromEntries(verdicts.map((v) => [v.name, 0]));
  for (const r of report.rows) counts[r.verdict] += 1;
  const engines = report.engines.map((e) => `${e.name} ${e.version || "not installed"}`).join(", ");
  const times = Object.entries(report.seconds).map(([k, v]) => `${k} ${v.toFixed(1)} s`).join(", ");
  $("#title").textContent = report.title;
  $("#meta").replaceChildren(
    el("span", {}, `Locomotion Studio ${report.studio_version} · created ${report.created} · subset ${report.subset} (${times}) · engines: ${engines}`),
    el("br", {}),
    el("span", { class: "counts" }, ...Object.entries(counts).map(([v, n]) => el("span", { class: VERDICT_CLASS[v] }, `${n} ${v}`))),
  );
}

// The filters offer the vocabulary's papers and verdicts (after "both" / "all").
function fillFilters() {
  $("#family").append(...papers.map((p) => el("option", { value: p.name, title: p.description }, p.label)));
  $("#verdict").append(...verdicts.map((v) => el("option", { value: v.name, title: v.description }, v.name)));
}

async function main() {
  try {
    const vocab = await vocabulary();
    papers = vocab.papers;
    verdicts = vocab.verdicts;
    fillFilters();
    const report = await api("/api/validation");
    showMeta(report);
    render(report);
    for (const id of ["#family", "#verdict", "#search"]) $(id).addEventListener("input", () => render(report));
  } catch (err) {
    $("#meta").textContent = "";
    const box = $("#error");
    box.textContent = `Could not load the report: ${err.message}`;
    box.hidden = false;
  }
}

main();
