// Sweeps page: define a sweep (POST /api/sweeps) of a base design (`?design=<id>`, preselected
// from the studio's "Sweeps" button), list the design's earlier sweeps (GET /api/sweeps?design_id=),
// follow a sweep's progress (`?id=<sweep>`), plot its rows (SVG; "plotted N of M" when only the
// first rows are fetched), show its summary statistics (`?summary=true`) and open a point in the
// studio: POST /api/sweeps/{id}/points/{index}/design makes the point's design on the server
// (once per point, from the design as it was swept, with the fixed and the point's values).
// Families, samplings and each family's analyses: the vocabulary (GET /api/vocabulary); the
// analyses' descriptions and outputs: GET /api/sweeps/analyses. The optimisation form below
// it (optimize.js) optimises the same base design.
import { $, api, el, svg as svgEl, vocabulary } from "./common.js";
import { mountOptimizer, refreshOptimizer } from "./optimize.js";

// Example parameters and fixed values of a new sweep, per robot (the family's design field);
// its analysis: the family's first (the vocabulary's).
const EXAMPLES = {
  tracked: {
    parameters: '{\n  "pipe.diameter": {"grid": [0.2, 0.32, 25]},\n  "joints.left_front_ring": {"grid": [1.4, 2.1, 25]}\n}',
    fixed: '{"pipe.shape": "circular"}',
  },
  rolling: { parameters: '{\n  "shell.R1": {"grid": [0.12, 0.16, 9]}\n}', fixed: "{}" },
};
const ROWS = 20000; // rows fetched (and plotted) per poll: the first ones
const ROWS_EVERY_MS = 2000; // while a sweep runs, its rows are fetched at most this often
let analyses = null; // [{name, families, description, outputs}] once loaded
let current = null; // {id, spec} of the sweep followed
let rows = [];
let rowsTotal = 0;
let selected = null;
let timer = null;
let base = null; // the stored base design shown ({id, name, family}) or null
let baseDoc = null; // ... and its document (the optimisation form reads its values)

// The family and sampling choices (the vocabulary's), before anything reads them.
const vocab = await vocabulary();
const families = Object.fromEntries(vocab.families.map((f) => [f.name, f]));
const option = (value, title) => el("option", { value, title }, value);
$("#family").replaceChildren(...vocab.families.map((f) => option(f.name, f.title)));
$("#sampling").replaceChildren(...vocab.samplings.map((s) => option(s.name, s.description)));
for (const name of ["n", "seed"]) { // the spec's bounds (the vocabulary's)
  const f = vocab.fields[`sweep.${name}`];
  for (const [attr, v] of [["min", f.minimum], ["max", f.maximum]]) if (v !== null) $(`#${name}`).setAttribute(attr, String(v));
  $(`#${name}`).title = f.description;
}

function addAnalysis(name) {
  const list = $("#analyses").value.split(",").map((x) => x.trim()).filter(Boolean);
  if (!list.includes(name)) list.push(name);
  $("#analyses").value = list.join(", ");
}

function showKnown() {
  const family = $("#family").value;
  const box = $("#known");
  if (!analyses) {
    const known = families[family];
    box.textContent = known ? "available: " + known.analyses.join(", ") : "";
    return;
  }
  const items = analyses.filter((a) => a.families.includes(family));
  box.replaceChildren(
    document.createTextNode("available (click to add):"),
    ...items.map((a) => {
      const onclick = (ev) => { ev.preventDefault(); addAnalysis(a.name); };
      const title = "outputs: " + Object.keys(a.outputs).join(", ");
      return el("div", { class: "analysis", "data-analysis": a.name, title },
        el("a", { href: "#", onclick }, a.name), ` — ${a.description}`);
    }),
  );
}
api("/api/sweeps/analyses").then((body) => { analyses = body.items; showKnown(); }).catch(() => {});
function setFamily(family) {
  const known = families[family];
  const d = (known && EXAMPLES[known.robot_field]) || { parameters: "{}", fixed: "{}" };
  $("#family").value = family;
  $("#parameters").value = d.parameters;
  $("#fixed").value = d.fixed;
  $("#analyses").value = known ? known.analyses[0] || "" : "";
  showKnown();
  refreshOptimizer();
}
$("#family").addEventListener("change", () => setFamily($("#family").value));

showKnown();

// ------------------------------------------------------------------ base design, history
const when = (iso) => { const d = new Date(iso); return Number.isNaN(d.getTime()) ? String(iso) : d.toLocaleString(); };

async function loadDesign(id, { keepForm = false } = {}) {
  const info = $("#design-info");
  base = null;
  baseDoc = null;
  if (!id) { info.textContent = ""; $("#history-box").hidden = true; refreshOptimizer(); return; }
  try {
    const d = await api(`/api/designs/${encodeURIComponent(id)}`);
    base = { id: d.id, name: d.name, family: d.family };
    baseDoc = d;
    info.textContent = `base: “${d.name}” (${d.family}, revision ${d.revision})`;
    if (!keepForm && $("#family").value !== d.family) setFamily(d.family);
  } catch (e) {
    info.textContent = "";
    $("#error").textContent = `Base design: ${e.message}`;
    $("#history-box").hidden = true;
    refreshOptimizer();
    return;
  }
  refreshOptimizer();
  await loadHistory();
}

async function loadHistory() {
  if (!base) return;
  let items;
  try { items = (await api(`/api/sweeps?design_id=${encodeURIComponent(base.id)}`)).items; } catch (e) { $("#error").textContent = e.message; return; }
  $("#history-box").hidden = false;
  $("#history-empty").hidden = items.length > 0;
  $("#history").hidden = items.length === 0;
  $("#history").tBodies[0].replaceChildren(...items.map((j) => {
    const p = j.progress;
    const size = p.done === p.total ? `${p.total} points` : `${p.done} / ${p.total} points`;
    const link = el("a", {
      href: `?design=${encodeURIComponent(base.id)}&id=${encodeURIComponent(j.id)}`,
      onclick: (ev) => { ev.preventDefault(); openSweep(j.id); },
    }, "open");
    const cell = (text) => el("td", { text });
    const attrs = { "data-sweep-id": j.id, class: current && current.id === j.id ? "current" : null };
    return el("tr", attrs, cell(j.status), cell(size), cell(when(j.created)), el("td", {}, link));
  }));
}

function openSweep(id) {
  current = { id, spec: null, fill: true };
  selected = null;
  $("#point").hidden = true;
  updateUrl();
  follow();
  loadHistory();
}

function updateUrl() {
  const q = new URLSearchParams();
  const d = $("#design-id").value.trim();
  if (d) q.set("design", d);
  if (current) q.set("id", current.id);
  const opt = new URLSearchParams(location.search).get("opt"); // the optimisation followed
  if (opt) q.set("opt", opt);
  const s = q.toString();
  history.replaceState(null, "", s ? `?${s}` : location.pathname);
}

$("#design-id").addEventListener("change", () => { $("#error").textContent = ""; updateUrl(); loadDesign($("#design-id").value.trim()); });

function fillForm(spec) {
  // the form shows the sweep followed (to start a variant of it)
  $("#family").value = spec.family;
  showKnown();
  refreshOptimizer();
  $("#parameters").value = JSON.stringify(spec.parameters, (k, v) => (v === null ? undefined : v), 2);
  $("#fixed").value = JSON.stringify(spec.fixed || {});
  $("#analyses").value = spec.analyses.join(", ");
  $("#sampling").value = spec.sampling;
  $("#n").value = spec.n != null ? spec.n : "";
  $("#seed").value = spec.seed != null ? spec.seed : "";
  if (spec.design_id && $("#design-id").value.trim() !== spec.design_id) {
    $("#design-id").value = spec.design_id;
    updateUrl();
    loadDesign(spec.design_id, { keepForm: true });
  }
}

function parse(id) {
  try { return JSON.parse($(`#${id}`).value || "{}"); } catch (e) { throw new Error(`${id}: not valid JSON (${e.message})`); }
}

$("#sweep-form").addEventListener("submit", async (ev) => {
  ev.preventDefault();
  $("#error").textContent = "";
  try {
    const spec = {
      family: $("#family").value,
      parameters: parse("parameters"),
      fixed: parse("fixed"),
      analyses: $("#analyses").value.split(",").map((s) => s.trim()).filter(Boolean),
      sampling: $("#sampling").value,
    };
    if ($("#design-id").value.trim()) spec.design_id = $("#design-id").value.trim();
    if ($("#n").value) spec.n = Number($("#n").value);
    if ($("#seed").value) spec.seed = Number($("#seed").value);
    const created = await api("/api/sweeps", { method: "POST", body: JSON.stringify(spec) });
    current = { id: created.id, spec };
    selected = null;
    $("#point").hidden = true;
    updateUrl();
    follow();
    loadHistory();
  } catch (e) { $("#error").textContent = e.message; }
});

$("#cancel").addEventListener("click", async () => {
  if (current) await api(`/api/sweeps/${current.id}`, { method: "DELETE" }).catch((e) => ($("#error").textContent = e.message));
});

async function follow() {
  clearTimeout(timer);
  if (!current) return;
  const job = current;
  // While it runs, the 0.5 s polls ask for the progress only; the rows and the summary
  // (up to 20 000 rows built per request) at most every 2 s, and once more at the end.
  const now = Date.now();
  const wantRows = !job.running || now - (job.rowsAt || 0) >= ROWS_EVERY_MS;
  const query = wantRows ? `limit=${ROWS}&summary=true` : "limit=0";
  let body;
  try { body = await api(`/api/sweeps/${encodeURIComponent(job.id)}?${query}`); } catch (e) { $("#error").textContent = e.message; return; }
  if (current !== job) return; // another sweep was opened meanwhile
  current.spec = body.spec;
  if (current.fill) { current.fill = false; fillForm(body.spec); }
  const p = body.progress;
  $("#progress").value = p.fraction;
  const eta = p.eta_s != null ? `, ETA ${p.eta_s.toFixed(1)} s` : "";
  $("#status").textContent = `${body.status}: ${p.done} / ${p.total} points (${p.elapsed_s.toFixed(1)} s${eta})` + (body.error ? ` — ${body.error}` : "");
  const running = body.status === "queued" || body.status === "running";
  $("#cancel").disabled = !running;
  $("#start").disabled = running;
  $("#downloads").hidden = running;
  $("#csv").href = `/api/sweeps/${current.id}/result.csv`;
  $("#parquet").href = `/api/sweeps/${current.id}/result.parquet`;
  const finished = !running && current.running; // the poll that saw it end: fetch again
  if (wantRows && !finished) {
    job.rowsAt = now;
    rows = body.rows;
    rowsTotal = body.rows_total;
    axes(body.columns.filter((c) => c !== "index" && c !== "error"));
    plot();
    showSummary(body.summary);
  }
  if (finished) { current.running = false; loadHistory(); return follow(); }
  if (running) { current.running = true; timer = setTimeout(follow, 500); }
}

const fmt = (v) => (v == null ? "" : typeof v === "number" ? (Number.isInteger(v) ? String(v) : v.toPrecision(4)) : String(v));

function showSummary(summary) {
  const box = $("#summary-box");
  if (!summary) { box.hidden = true; return; }
  box.hidden = false;
  const names = Object.keys(summary).filter((k) => k !== "errors");
  $("#summary").tBodies[0].replaceChildren(...names.map((k) => {
    const s = summary[k];
    const cells = [k, s.count, s.min, s.max, s.mean, s.std, s.true_fraction != null ? `${(100 * s.true_fraction).toFixed(1)} %` : null];
    return el("tr", { "data-column": k },
      ...cells.map((v, i) => el("td", { text: i === 0 ? v : fmt(v), class: i === 0 ? null : "num" })));
  }));
  const errors = summary.errors ? summary.errors.count : 0;
  $("#summary-errors").textContent = `rows with an error: ${errors}`;
}

function axes(cols) {
  for (const [id, pick] of [["x", 0], ["y", 1], ["c", cols.length - 1]]) {
    const sel = $(`#${id}`);
    const old = sel.value;
    if ([...sel.options].map((o) => o.value).join() === cols.join()) continue;
    sel.replaceChildren(...cols.map((c) => new Option(c, c)));
    sel.value = cols.includes(old) ? old : cols[Math.min(pick, cols.length - 1)] || "";
  }
  if (current && current.spec) {
    const inputs = Object.keys(current.spec.parameters);
    if ($("#y").value === $("#x").value && inputs.length > 1) $("#y").value = inputs[1];
    const firstOut = cols.find((c) => !inputs.includes(c));
    if (firstOut && inputs.includes($("#c").value)) $("#c").value = firstOut;
  }
}
for (const id of ["x", "y", "c"]) $(`#${id}`).addEventListener("change", plot);

const num = (v) => (typeof v === "boolean" ? (v ? 1 : 0) : typeof v === "number" ? v : NaN);

function colour(t) { // t in [0,1] → blue..red
  const h = 240 - 240 * Math.max(0, Math.min(1, t));
  return `hsl(${h}, 75%, 48%)`;
}

function plot() {
  const svg = $("#plot");
  svg.replaceChildren();
  const [xk, yk, ck] = [$("#x").value, $("#y").value, $("#c").value];
  const pts = rows.filter((r) => Number.isFinite(num(r[xk])) && Number.isFinite(num(r[yk])));
  const plotted = $("#plotted");
  plotted.className = rows.length < rowsTotal ? "note" : "muted";
  plotted.textContent = !rowsTotal ? "" : rows.length < rowsTotal
    ? `plotted ${pts.length} of ${rowsTotal} points: only the first ${rows.length} rows are fetched (download CSV or Parquet for all)`
    : `plotted ${pts.length} of ${rowsTotal} points` + (pts.length < rowsTotal ? ` (${rowsTotal - pts.length} without a numeric ${xk} or ${yk})` : "");
  if (!pts.length) return;
  const W = 800, H = 480, L = 70, B = 40, T = 10, R = 10;
  const ext = (k) => { const v = pts.map((r) => num(r[k])); let a = Math.min(...v), b = Math.max(...v); if (a === b) { a -= 0.5; b += 0.5; } return [a, b]; };
  const [x0, x1] = ext(xk), [y0, y1] = ext(yk);
  const cv = rows.map((r) => num(r[ck])).filter(Number.isFinite);
  const c0 = cv.length ? Math.min(...cv) : 0, c1 = cv.length ? Math.max(...cv) : 1;
  const sx = (v) => L + ((v - x0) / (x1 - x0)) * (W - L - R);
  const sy = (v) => H - B - ((v - y0) / (y1 - y0)) * (H - B - T);
  const add = (tag, attrs, text) => svg.appendChild(svgEl(tag, attrs, text ?? null));
  add("line", { x1: L, y1: H - B, x2: W - R, y2: H - B, stroke: "#888" });
  add("line", { x1: L, y1: T, x2: L, y2: H - B, stroke: "#888" });
  for (let i = 0; i <= 4; i++) {
    const xv = x0 + ((x1 - x0) * i) / 4, yv = y0 + ((y1 - y0) * i) / 4;
    add("text", { x: sx(xv), y: H - B + 16, "text-anchor": "middle", "font-size": 11 }, xv.toPrecision(3));
    add("text", { x: L - 6, y: sy(yv) + 4, "text-anchor": "end", "font-size": 11 }, yv.toPrecision(3));
  }
  add("text", { x: (W + L) / 2, y: H - 6, "text-anchor": "middle", "font-size": 12 }, xk);
  add("text", { x: 14, y: (H - B) / 2, transform: `rotate(-90 14 ${(H - B) / 2})`, "text-anchor": "middle", "font-size": 12 }, yk);
  const r = Math.max(2, Math.min(8, 300 / Math.sqrt(pts.length)));
  for (const row of pts) {
    const v = num(row[ck]);
    const fill = row.error ? "#bbb" : Number.isFinite(v) ? colour((v - c0) / (c1 - c0 || 1)) : "#ddd";
    const e = add("circle", { cx: sx(num(row[xk])), cy: sy(num(row[yk])), r, fill, "data-index": row.index });
    if (selected && selected.index === row.index) e.classList.add("sel");
    e.addEventListener("click", () => select(row));
    e.appendChild(svgEl("title", {}, `${xk}=${row[xk]}\n${yk}=${row[yk]}\n${ck}=${row[ck]}` + (row.error ? `\n${row.error}` : "")));
  }
  $("#legend").textContent = `colour: ${ck} from ${c0.toPrecision(3)} (blue) to ${c1.toPrecision(3)} (red); grey: row error`;
}

function select(row) {
  selected = row;
  $("#point").hidden = false;
  $("#studio-link").hidden = true;
  $("#point-table").replaceChildren(
    ...Object.entries(row).map(([k, v]) => el("tr", {}, el("td", { text: k }), el("td", { text: String(v) }))),
  );
  plot();
}

$("#open").addEventListener("click", async () => {
  if (!selected || !current) return;
  $("#error").textContent = "";
  const button = $("#open");
  button.disabled = true;
  try {
    // the server makes the point's design from the sweep as it ran, once per point (201),
    // and gives the same design again on later clicks (200)
    const url = `/api/sweeps/${encodeURIComponent(current.id)}/points/${selected.index}/design`;
    const designId = (await api(url, { method: "POST" })).id;
    const a = $("#studio-link");
    a.href = `/studio/${designId}`;
    a.textContent = `/studio/${designId}`;
    a.hidden = false;
    window.open(a.href, "_blank");
  } catch (e) { $("#error").textContent = e.message; }
  finally { button.disabled = false; }
});

const params = new URLSearchParams(location.search);
const designParam = params.get("design");
const id = params.get("id");
if (designParam) { $("#design-id").value = designParam; }
if (id) { current = { id, spec: null, fill: true }; follow(); } else setFamily($("#family").value);
if (designParam) loadDesign(designParam, { keepForm: Boolean(id) });

mountOptimizer({
  vocab,
  family: () => $("#family").value,
  designId: () => $("#design-id").value.trim(),
  design: () => baseDoc,
}).catch((e) => ($("#opt-error").textContent = `The optimisation form could not load: ${e.message}`));
