// Sweeps page: define a sweep (POST /api/sweeps), follow its progress, plot the rows (SVG),
// open a point in the studio (POST /api/designs + PUT with the point's values).
"use strict";
// api (errors "status: field: message"): common.js
(() => {
  const $ = (id) => document.getElementById(id);
  const NS = "http://www.w3.org/2000/svg";
  // Fallback names; the list with descriptions comes from GET /api/sweeps/analyses.
  const KNOWN = {
    tracked: ["fit", "autofit", "envelope", "elbow", "simulate", "drives", "traction"],
    sqr: ["sqr"],
    cqr: ["cqr"],
  };
  let analyses = null; // [{name, families, description, outputs}] once loaded
  let current = null; // {id, spec}
  let rows = [];
  let selected = null;
  let timer = null;

  function addAnalysis(name) {
    const list = $("analyses").value.split(",").map((x) => x.trim()).filter(Boolean);
    if (!list.includes(name)) list.push(name);
    $("analyses").value = list.join(", ");
  }

  function showKnown() {
    const family = $("family").value;
    const box = $("known");
    if (!analyses) { box.textContent = "available: " + KNOWN[family].join(", "); return; }
    const items = analyses.filter((a) => a.families.includes(family));
    box.replaceChildren(
      document.createTextNode("available (click to add):"),
      ...items.map((a) => {
        const row = document.createElement("div");
        row.className = "analysis";
        row.dataset.analysis = a.name;
        const name = Object.assign(document.createElement("a"), { href: "#", textContent: a.name });
        name.addEventListener("click", (ev) => { ev.preventDefault(); addAnalysis(a.name); });
        row.title = "outputs: " + Object.keys(a.outputs).join(", ");
        row.append(name, document.createTextNode(" — " + a.description));
        return row;
      }),
    );
  }
  api("/api/sweeps/analyses").then((body) => { analyses = body.items; showKnown(); }).catch(() => {});
  $("family").addEventListener("change", () => {
    if ($("family").value !== "tracked") {
      $("parameters").value = '{\n  "shell.R1": {"grid": [0.12, 0.16, 9]}\n}';
      $("fixed").value = "{}";
      $("analyses").value = $("family").value;
    }
    showKnown();
  });
  showKnown();

  function parse(id) {
    try { return JSON.parse($(id).value || "{}"); } catch (e) { throw new Error(`${id}: not valid JSON (${e.message})`); }
  }

  $("sweep-form").addEventListener("submit", async (ev) => {
    ev.preventDefault();
    $("error").textContent = "";
    try {
      const spec = {
        family: $("family").value,
        parameters: parse("parameters"),
        fixed: parse("fixed"),
        analyses: $("analyses").value.split(",").map((s) => s.trim()).filter(Boolean),
        sampling: $("sampling").value,
      };
      if ($("design-id").value.trim()) spec.design_id = $("design-id").value.trim();
      if ($("n").value) spec.n = Number($("n").value);
      if ($("seed").value) spec.seed = Number($("seed").value);
      const created = await api("/api/sweeps", { method: "POST", body: JSON.stringify(spec) });
      current = { id: created.id, spec };
      history.replaceState(null, "", `?id=${created.id}`);
      follow();
    } catch (e) { $("error").textContent = e.message; }
  });

  $("cancel").addEventListener("click", async () => {
    if (current) await api(`/api/sweeps/${current.id}`, { method: "DELETE" }).catch((e) => ($("error").textContent = e.message));
  });

  async function follow() {
    clearTimeout(timer);
    if (!current) return;
    let body;
    try { body = await api(`/api/sweeps/${current.id}?limit=20000`); } catch (e) { $("error").textContent = e.message; return; }
    current.spec = body.spec;
    const p = body.progress;
    $("progress").value = p.fraction;
    const eta = p.eta_s != null ? `, ETA ${p.eta_s.toFixed(1)} s` : "";
    $("status").textContent = `${body.status}: ${p.done} / ${p.total} points (${p.elapsed_s.toFixed(1)} s${eta})` + (body.error ? ` — ${body.error}` : "");
    const running = body.status === "queued" || body.status === "running";
    $("cancel").disabled = !running;
    $("start").disabled = running;
    $("downloads").hidden = running;
    $("csv").href = `/api/sweeps/${current.id}/result.csv`;
    $("parquet").href = `/api/sweeps/${current.id}/result.parquet`;
    rows = body.rows;
    axes(body.columns.filter((c) => c !== "index" && c !== "error"));
    plot();
    if (running) timer = setTimeout(follow, 500);
  }

  function axes(cols) {
    for (const [id, pick] of [["x", 0], ["y", 1], ["c", cols.length - 1]]) {
      const sel = $(id);
      const old = sel.value;
      if ([...sel.options].map((o) => o.value).join() === cols.join()) continue;
      sel.replaceChildren(...cols.map((c) => new Option(c, c)));
      sel.value = cols.includes(old) ? old : cols[Math.min(pick, cols.length - 1)] || "";
    }
    if (current && current.spec) {
      const inputs = Object.keys(current.spec.parameters);
      if ($("y").value === $("x").value && inputs.length > 1) $("y").value = inputs[1];
      const firstOut = cols.find((c) => !inputs.includes(c));
      if (firstOut && inputs.includes($("c").value)) $("c").value = firstOut;
    }
  }
  for (const id of ["x", "y", "c"]) $(id).addEventListener("change", plot);

  const num = (v) => (typeof v === "boolean" ? (v ? 1 : 0) : typeof v === "number" ? v : NaN);

  function colour(t) { // t in [0,1] → blue..red
    const h = 240 - 240 * Math.max(0, Math.min(1, t));
    return `hsl(${h}, 75%, 48%)`;
  }

  function plot() {
    const svg = $("plot");
    svg.replaceChildren();
    const [xk, yk, ck] = [$("x").value, $("y").value, $("c").value];
    const pts = rows.filter((r) => Number.isFinite(num(r[xk])) && Number.isFinite(num(r[yk])));
    if (!pts.length) return;
    const W = 800, H = 480, L = 70, B = 40, T = 10, R = 10;
    const ext = (k) => { const v = pts.map((r) => num(r[k])); let a = Math.min(...v), b = Math.max(...v); if (a === b) { a -= 0.5; b += 0.5; } return [a, b]; };
    const [x0, x1] = ext(xk), [y0, y1] = ext(yk);
    const cv = rows.map((r) => num(r[ck])).filter(Number.isFinite);
    const c0 = cv.length ? Math.min(...cv) : 0, c1 = cv.length ? Math.max(...cv) : 1;
    const sx = (v) => L + ((v - x0) / (x1 - x0)) * (W - L - R);
    const sy = (v) => H - B - ((v - y0) / (y1 - y0)) * (H - B - T);
    const add = (tag, attrs, text) => { const e = document.createElementNS(NS, tag); for (const k in attrs) e.setAttribute(k, attrs[k]); if (text != null) e.textContent = text; svg.appendChild(e); return e; };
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
      const t = document.createElementNS(NS, "title");
      t.textContent = `${xk}=${row[xk]}\n${yk}=${row[yk]}\n${ck}=${row[ck]}` + (row.error ? `\n${row.error}` : "");
      e.appendChild(t);
    }
    $("legend").textContent = `colour: ${ck} from ${c0.toPrecision(3)} (blue) to ${c1.toPrecision(3)} (red); grey: row error`;
  }

  function select(row) {
    selected = row;
    $("point").hidden = false;
    $("studio-link").hidden = true;
    $("point-table").replaceChildren(...Object.entries(row).map(([k, v]) => {
      const tr = document.createElement("tr");
      tr.append(Object.assign(document.createElement("td"), { textContent: k }), Object.assign(document.createElement("td"), { textContent: String(v) }));
      return tr;
    }));
    plot();
  }

  function setPath(doc, family, path, value) {
    const root = family === "tracked" ? "tracked" : "rolling";
    const parts = (path.startsWith("tracked.") || path.startsWith("rolling.") ? path : `${root}.${path}`).split(".");
    let node = doc;
    for (const p of parts.slice(0, -1)) node = node[p];
    node[parts[parts.length - 1]] = value;
  }

  $("open").addEventListener("click", async () => {
    if (!selected || !current) return;
    $("error").textContent = "";
    try {
      const spec = current.spec;
      const name = `Sweep point ${selected.index}`;
      let source = null;
      if (spec.design_id) source = await api(`/api/designs/${spec.design_id}`);
      const made = await api("/api/designs", { method: "POST", body: JSON.stringify({ family: spec.family, name }) });
      const doc = { tracked: (source || made).tracked, rolling: (source || made).rolling };
      for (const [k, v] of Object.entries(spec.fixed || {})) setPath(doc, spec.family, k, v);
      for (const k of Object.keys(spec.parameters)) setPath(doc, spec.family, k, selected[k]);
      const update = { revision: made.revision, name };
      if (spec.family === "tracked") update.tracked = doc.tracked; else update.rolling = doc.rolling;
      await api(`/api/designs/${made.id}`, { method: "PUT", body: JSON.stringify(update) });
      const a = $("studio-link");
      a.href = `/studio/${made.id}`;
      a.textContent = `/studio/${made.id}`;
      a.hidden = false;
      window.open(a.href, "_blank");
    } catch (e) { $("error").textContent = e.message; }
  });

  const id = new URLSearchParams(location.search).get("id");
  if (id) { current = { id, spec: null }; follow(); }
})();
