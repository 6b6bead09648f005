// The sweeps page's optimisation form: optimise the base design (or the family's default) over
// a few of its number fields, for one output, with constraints on others. It starts a job
// (POST /api/optimize/jobs), follows its progress and evaluations (GET …/jobs/{id}), cancels it
// (DELETE), shows the best point, a convergence plot and the evaluations, and opens the best
// design in the studio (POST …/jobs/{id}/design: the server stores the optimum as a design).
// What the form offers is the server's: the design's number fields with their bounds and units
// from the OpenAPI schema (/openapi.json), the outputs from GET /api/sweeps/analyses, the
// goals, operators and the evaluation limit from the optimisation's own schema. A 422 is shown
// in words beside the field it names.
import { $, api, apiErrorText, el, svg as svgEl } from "./common.js";

const POLL_MS = 400;
let ctx = null; // {family(), designId(), design()}: the page's base design
let components = {}; // the OpenAPI schema's components
let outputs = []; // [{name, analysis, description, families}] (float outputs)
let fields = []; // the family's number fields: {path, group, title, min, max, unit, description, value}
let job = null; // {id, timer, spec}
let last = null; // the last status shown

// ------------------------------------------------------------------------------ schema
const deref = (s) => {
  let node = s || {};
  for (let i = 0; node.$ref && i < 20; i++) node = components[node.$ref.split("/").pop()] || {};
  return node;
};
// a schema's object or number arm (an optional field: anyOf [x, null])
const arm = (s) => {
  const d = deref(s);
  if (!d.anyOf) return d;
  return deref(d.anyOf.find((o) => deref(o).type && deref(o).type !== "null") || {});
};

function numberFields(schema, prefix, depth, out) {
  for (const [name, sub] of Object.entries(schema.properties || {})) {
    const a = arm(sub);
    const path = prefix ? `${prefix}.${name}` : name;
    if (a.type === "object" && a.properties && depth < 4) numberFields(a, path, depth + 1, out);
    else if (a.type === "number" || a.type === "integer") {
      const both = { ...a, ...deref(sub) };
      out.push({
        path,
        group: path.split(".")[0],
        title: both.title || name,
        min: both.minimum ?? both.exclusiveMinimum ?? null,
        max: both.maximum ?? both.exclusiveMaximum ?? null,
        unit: both.unit || "",
        description: both.description || "",
        default: typeof both.default === "number" ? both.default : null,
      });
    }
  }
  return out;
}

// The family's design model: the component whose `family` is the family's and that holds the
// family's robot field (the vocabulary says which).
function robotSchema(family) {
  const known = ctx.vocab.families.find((f) => f.name === family);
  if (!known) return null;
  for (const c of Object.values(components)) {
    const fam = c.properties && deref(c.properties.family);
    if (fam && (fam.const === family || (fam.enum && fam.enum.length === 1 && fam.enum[0] === family))) {
      const robot = c.properties[known.robot_field];
      if (robot) return arm(robot);
    }
  }
  return null;
}

const spec = () => components.OptimizeSpec || {};
const specField = (name) => arm((spec().properties || {})[name]);
const item = (name) => arm(specField(name).additionalProperties || specField(name).items);

// ------------------------------------------------------------------------------ values
function valueAt(doc, path) {
  let node = doc;
  for (const p of path.split(".")) {
    if (node === null || typeof node !== "object") return null;
    node = node[p];
  }
  return typeof node === "number" ? node : null;
}

function defaultBounds(f) {
  const v = f.value ?? f.default;
  let lo = f.min, hi = f.max;
  if (v !== null && v !== undefined) {
    const span = v !== 0 ? Math.abs(v) * 0.2 : 0.1;
    lo = f.min !== null ? Math.max(f.min, v - span) : v - span;
    hi = f.max !== null ? Math.min(f.max, v + span) : v + span;
  }
  const r = (x) => (x === null ? "" : String(Number(x.toPrecision(6))));
  return [r(lo), r(hi)];
}

// ------------------------------------------------------------------------------ rows
const fieldOf = (path) => fields.find((f) => f.path === path);

function pathSelect(selected) {
  const groups = {};
  for (const f of fields) (groups[f.group] = groups[f.group] || []).push(f);
  const select = el("select", { class: "opt-path", "aria-label": "parameter" });
  for (const [g, list] of Object.entries(groups)) {
    const og = el("optgroup", { label: g });
    for (const f of list) og.append(el("option", { value: f.path, title: f.description }, f.path + (f.unit ? ` [${f.unit}]` : "")));
    select.append(og);
  }
  if (selected) select.value = selected;
  return select;
}

function boundInput(label, cls, value) {
  const input = el("input", { type: "number", step: "any", class: cls, "aria-label": label });
  input.value = value;
  return el("label", {}, label, input);
}

function setLimits(row) {
  const f = fieldOf(row.querySelector(".opt-path").value);
  for (const input of row.querySelectorAll("input")) {
    input.removeAttribute("min");
    input.removeAttribute("max");
    if (f && f.min !== null) input.min = String(f.min);
    if (f && f.max !== null) input.max = String(f.max);
    input.title = f ? `${f.description}${f.unit ? ` (${f.unit})` : ""}; allowed ${f.min ?? "−∞"} … ${f.max ?? "∞"}` : "";
  }
}

function addVariable(path) {
  const box = $("#opt-variables");
  const limit = specField("variables").maxProperties;
  if (limit && box.children.length >= limit) {
    $("#opt-variables-error").textContent = `at most ${limit} parameters`;
    return null;
  }
  const used = new Set([...box.querySelectorAll(".opt-path")].map((s) => s.value));
  const chosen = path || (fields.find((f) => !used.has(f.path)) || fields[0] || {}).path;
  const select = pathSelect(chosen);
  const [lo, hi] = fieldOf(chosen) ? defaultBounds(fieldOf(chosen)) : ["", ""];
  const row = el(
    "div",
    { class: "opt-row variable" },
    el("label", {}, "parameter", select),
    boundInput("lower", "opt-lo", lo),
    boundInput("upper", "opt-hi", hi),
    boundInput("start", "opt-start", ""),
    el("button", { type: "button", title: "Remove this parameter", "aria-label": "Remove parameter", onclick: () => { row.remove(); } }, "×"),
    el("div", { class: "field-error" }),
  );
  select.addEventListener("change", () => {
    const [l, h] = defaultBounds(fieldOf(select.value));
    row.querySelector(".opt-lo").value = l;
    row.querySelector(".opt-hi").value = h;
    row.querySelector(".opt-start").value = "";
    setLimits(row);
  });
  setLimits(row);
  box.append(row);
  return row;
}

function outputSelect(cls, label, selected) {
  const family = ctx.family();
  const select = el("select", { class: cls, "aria-label": label });
  const mine = outputs.filter((o) => o.families.includes(family));
  const byAnalysis = {};
  for (const o of mine) (byAnalysis[o.analysis] = byAnalysis[o.analysis] || []).push(o);
  for (const [a, list] of Object.entries(byAnalysis)) {
    const og = el("optgroup", { label: a });
    for (const o of list) og.append(el("option", { value: o.name, title: o.description }, o.name));
    select.append(og);
  }
  if (selected && mine.some((o) => o.name === selected)) select.value = selected;
  return select;
}

function addConstraint(c = {}) {
  const box = $("#opt-constraints");
  const limit = specField("constraints").maxItems;
  if (limit && box.children.length >= limit) {
    $("#opt-constraints-error").textContent = `at most ${limit} constraints`;
    return null;
  }
  const op = el("select", { class: "opt-op", "aria-label": "comparison" },
    ...(arm(item("constraints").properties.op).enum || []).map((v) => el("option", { value: v }, v)));
  if (c.op) op.value = c.op;
  const value = el("input", { type: "number", step: "any", class: "opt-value", "aria-label": "bound" });
  value.value = c.value ?? "";
  const row = el(
    "div",
    { class: "opt-row constraint" },
    el("label", {}, "output", outputSelect("opt-output", "constrained output", c.output)),
    el("label", {}, "", op),
    el("label", {}, "bound", value),
    el("button", { type: "button", title: "Remove this constraint", "aria-label": "Remove constraint", onclick: () => row.remove() }, "×"),
    el("div", { class: "field-error" }),
  );
  box.append(row);
  return row;
}

// ------------------------------------------------------------------------------ set-up
async function loadFields() {
  const family = ctx.family();
  const schema = robotSchema(family);
  fields = schema ? numberFields(schema, "", 0, []) : [];
  const design = await ctx.design();
  const known = ctx.vocab.families.find((f) => f.name === family);
  const doc = design && design.family === family && known ? design[known.robot_field] : null;
  for (const f of fields) f.value = doc ? valueAt(doc, f.path) : null;
  $("#opt-base").textContent = design && design.family === family
    ? `optimises “${design.name}” (its stored fields; the search changes only the parameters below)`
    : `optimises the ${family} family's default design (enter a base design above to optimise it)`;
}

// The form for the page's family (called when the family or the base design changes).
export async function refreshOptimizer() {
  if (!ctx) return;
  await loadFields();
  const objective = $("#opt-objective");
  const old = objective.value;
  objective.replaceChildren(...outputSelect("", "objective", old).children);
  if (old) objective.value = old;
  if (!objective.value && objective.options.length) objective.selectedIndex = 0;
  showObjective();
  const keep = [...$("#opt-variables").querySelectorAll(".opt-path")].map((s) => s.value).filter(fieldOf);
  $("#opt-variables").replaceChildren();
  for (const p of keep.length ? keep : [null]) addVariable(p);
  const constraints = [...$("#opt-constraints").children].map(readConstraint);
  $("#opt-constraints").replaceChildren();
  for (const c of constraints) addConstraint(c);
}

function showObjective() {
  const o = outputs.find((x) => x.name === $("#opt-objective").value);
  $("#opt-objective-info").textContent = o ? `${o.analysis}: ${o.description}` : "";
}

export async function mountOptimizer(context) {
  const [openapi, analyses] = await Promise.all([api("/openapi.json"), api("/api/sweeps/analyses")]);
  ctx = context; // from now on the page's changes of family and design refresh the form
  components = (openapi.components && openapi.components.schemas) || {};
  outputs = analyses.items.flatMap((a) =>
    Object.entries(a.outputs)
      .filter(([, kind]) => kind === "float")
      .map(([name]) => ({ name, analysis: a.name, description: a.description, families: a.families })),
  );
  const sense = specField("sense");
  $("#opt-sense").replaceChildren(...(sense.enum || []).map((v) => el("option", { value: v }, v)));
  if (sense.default) $("#opt-sense").value = sense.default;
  $("#opt-sense").title = sense.description || "";
  const most = specField("max_evaluations");
  const input = $("#opt-max-evaluations");
  if (most.minimum != null) input.min = String(most.minimum);
  if (most.maximum != null) input.max = String(most.maximum);
  if (most.default != null) input.value = String(most.default);
  input.title = `from ${most.minimum} to ${most.maximum}; the search also stops at the server's time budget`;
  $("#opt-objective").addEventListener("change", showObjective);
  $("#opt-add-variable").addEventListener("click", () => addVariable(null));
  $("#opt-add-constraint").addEventListener("click", () => addConstraint());
  $("#optimize-form").addEventListener("submit", (ev) => { ev.preventDefault(); start(); });
  $("#opt-cancel").addEventListener("click", cancel);
  $("#opt-open").addEventListener("click", openBest);
  await refreshOptimizer();
  $("#optimize-form").dataset.ready = "true";
  const id = new URLSearchParams(location.search).get("opt");
  if (id) followJob(id);
}

// ------------------------------------------------------------------------------ errors
function clearErrors() {
  $("#opt-error").textContent = "";
  for (const e of document.querySelectorAll("#optimize-form .field-error")) e.textContent = "";
  for (const e of document.querySelectorAll("#optimize-form .invalid")) e.classList.remove("invalid");
}

// Each error of a 422 beside the field its `loc` names (the rest in the form's error line).
function showErrors(status, body) {
  const detail = body && Array.isArray(body.detail) ? body.detail : [];
  if (!detail.length) { $("#opt-error").textContent = apiErrorText(status, body, "request failed"); return; }
  for (const d of detail) {
    const loc = (d.loc || []).filter((p) => p !== "body");
    let box = null, mark = null;
    if (loc[0] === "variables" && loc.length > 1) {
      const row = [...$("#opt-variables").children].find((r) => r.querySelector(".opt-path").value === String(loc[1]));
      if (row) { box = row.querySelector(".field-error"); mark = row; }
    } else if (loc[0] === "constraints" && Number.isInteger(loc[1])) {
      const row = $("#opt-constraints").children[loc[1]];
      if (row) { box = row.querySelector(".field-error"); mark = row; }
    } else if (loc[0] === "variables" || loc[0] === "constraints") {
      box = $(`#opt-${loc[0]}-error`);
    } else if (["objective", "sense", "max_evaluations"].includes(loc[0])) {
      box = $(`#opt-${loc[0]}-error`);
      mark = $(loc[0] === "max_evaluations" ? "#opt-max-evaluations" : `#opt-${loc[0]}`);
    }
    const where = loc.join(".");
    if (box) { box.textContent = `${status}: ${d.msg}`; if (mark) mark.classList.add("invalid"); }
    else $("#opt-error").textContent = `${status}: ${where ? `${where}: ` : ""}${d.msg}`;
  }
}

// ------------------------------------------------------------------------------ job
const numberOrText = (v) => (v.trim() === "" ? null : Number.isFinite(Number(v)) ? Number(v) : v);

function readConstraint(row) {
  return {
    output: row.querySelector(".opt-output").value,
    op: row.querySelector(".opt-op").value,
    value: numberOrText(row.querySelector(".opt-value").value),
  };
}

function readSpec() {
  const variables = {};
  for (const row of $("#opt-variables").children) {
    const v = {
      lo: numberOrText(row.querySelector(".opt-lo").value),
      hi: numberOrText(row.querySelector(".opt-hi").value),
    };
    const s = numberOrText(row.querySelector(".opt-start").value);
    if (s !== null) v.start = s;
    variables[row.querySelector(".opt-path").value] = v;
  }
  const body = {
    family: ctx.family(),
    variables,
    objective: $("#opt-objective").value,
    sense: $("#opt-sense").value,
    constraints: [...$("#opt-constraints").children].map(readConstraint),
    max_evaluations: numberOrText($("#opt-max-evaluations").value),
  };
  const id = ctx.designId();
  if (id) body.design_id = id;
  return body;
}

async function start() {
  clearErrors();
  const body = readSpec();
  $("#opt-start").disabled = true;
  let response;
  try {
    response = await fetch("/api/optimize/jobs", {
      method: "POST",
      headers: { "Content-Type": "application/json", Accept: "application/json" },
      body: JSON.stringify(body),
    });
  } catch (e) {
    $("#opt-error").textContent = `Could not start the optimisation: ${e.message}`;
    $("#opt-start").disabled = false;
    return;
  }
  const answer = await response.json().catch(() => null);
  if (!response.ok) {
    showErrors(response.status, answer);
    $("#opt-start").disabled = false;
    return;
  }
  followJob(answer.id);
}

function setUrl(id) {
  const q = new URLSearchParams(location.search);
  if (id) q.set("opt", id); else q.delete("opt");
  history.replaceState(null, "", `?${q.toString()}`);
}

function followJob(id) {
  if (job) clearTimeout(job.timer);
  job = { id, timer: null };
  setUrl(id);
  $("#opt-studio-link").hidden = true;
  poll();
}

async function poll() {
  const mine = job;
  let body;
  try {
    body = await api(`/api/optimize/jobs/${encodeURIComponent(mine.id)}`);
  } catch (e) {
    $("#opt-error").textContent = `Optimisation: ${e.message}`;
    $("#opt-start").disabled = false;
    $("#opt-cancel").disabled = true;
    return;
  }
  if (job !== mine) return;
  last = body;
  show(body);
  if (body.status === "running") mine.timer = setTimeout(poll, POLL_MS);
}

async function cancel() {
  if (!job) return;
  $("#opt-cancel").disabled = true;
  try { await api(`/api/optimize/jobs/${encodeURIComponent(job.id)}`, { method: "DELETE" }); }
  catch (e) { $("#opt-error").textContent = `Could not cancel: ${e.message}`; }
}

async function openBest() {
  if (!last || !last.result || !last.result.optimum) return;
  const button = $("#opt-open");
  button.disabled = true;
  try {
    const design = await api(`/api/optimize/jobs/${encodeURIComponent(last.id)}/design`, { method: "POST" });
    const a = $("#opt-studio-link");
    a.href = `/studio/${design.id}`;
    a.textContent = `“${design.name}” in the studio`;
    a.hidden = false;
    window.open(a.href, "_blank");
  } catch (e) { $("#opt-error").textContent = `Could not make the best design: ${e.message}`; }
  finally { button.disabled = false; }
}

// ------------------------------------------------------------------------------ display
const fmt = (v) => (v === null || v === undefined ? "—" : typeof v === "number" ? (Number.isInteger(v) ? String(v) : v.toPrecision(5)) : String(v));
const unitOf = (path) => (fieldOf(path) || {}).unit || "";

function show(body) {
  const p = body.progress;
  const running = body.status === "running";
  $("#opt-progress").value = p.fraction;
  $("#opt-status").textContent =
    `${body.status}: ${p.evaluations} of at most ${p.max_evaluations} evaluations, ` +
    `${p.elapsed_s.toFixed(1)} s of the ${fmt(p.budget_s)} s budget` + (body.error ? ` — ${body.error}` : "");
  $("#opt-start").disabled = running;
  $("#opt-cancel").disabled = !running;
  $("#opt-result").hidden = false;
  const r = body.result;
  $("#opt-message").textContent = r
    ? r.message
    : running ? "running: the best point so far is marked in the table" : body.error || body.status;
  const rows = [];
  if (r && r.optimum) {
    for (const [path, v] of Object.entries(r.optimum)) {
      rows.push(el("tr", { "data-quantity": path },
        el("td", { text: path }), el("td", { class: "num", text: fmt(v), "data-value": String(v) }),
        el("td", { text: unitOf(path) }), el("td", { text: r.bounds_active[path] ? "at a bound" : "" })));
    }
    rows.push(el("tr", { "data-quantity": "objective" },
      el("td", { text: `${body.spec.objective} (${body.spec.sense})` }),
      el("td", { class: "num", text: fmt(r.objective), "data-value": String(r.objective) }), el("td"), el("td")));
    for (const c of r.constraints) {
      rows.push(el("tr", { "data-quantity": c.output },
        el("td", { text: `${c.output} ${c.op} ${fmt(c.bound)}` }),
        el("td", { class: "num", text: fmt(c.value), "data-value": String(c.value) }), el("td"),
        el("td", { text: c.active ? "active" : `slack ${fmt(c.slack)}` })));
    }
  } else if (r) {
    rows.push(el("tr", {}, el("td", { text: "no feasible point found" })));
  }
  $("#opt-best").tBodies[0].replaceChildren(...rows);
  $("#opt-open").hidden = !(r && r.optimum);
  const csv = $("#opt-csv");
  csv.hidden = !r;
  csv.href = `/api/optimize/jobs/${encodeURIComponent(body.id)}/result.csv`;
  evaluations(body);
  plot(body);
}

function evaluations(body) {
  const names = Object.keys(body.spec.variables);
  const outs = body.spec.constraints.map((c) => c.output);
  const best = body.best ?? -1; // the server's choice (as its optimum), never re-derived here
  $("#opt-evaluations").tHead.replaceChildren(el("tr", {}, ...["#", ...names, body.spec.objective, ...outs, "error"].map((t) => el("th", { text: t }))));
  $("#opt-evaluations").tBodies[0].replaceChildren(...body.evaluations.map((e, i) =>
    el("tr", { class: i === best ? "best" : null, "data-evaluation": String(i + 1) },
      el("td", { class: "num", text: String(i + 1) }),
      ...names.map((n) => el("td", { class: "num", text: fmt(e.point[n]) })),
      el("td", { class: "num", text: fmt(e.objective) }),
      ...e.constraints.map((v) => el("td", { class: "num", text: fmt(v) })),
      el("td", { text: e.error || "" }))));
}

// The objective of each evaluation (grey: infeasible or failed, the server's verdict) and the
// best feasible so far (the server's best_so_far).
function plot(body) {
  const svg = $("#opt-plot");
  svg.replaceChildren();
  const ev = body.evaluations;
  const W = 800, H = 300, L = 70, B = 36, T = 10, R = 10;
  const ys = ev.map((e) => e.objective).filter((v) => v !== null && Number.isFinite(v));
  $("#opt-legend").textContent = ev.length
    ? `${body.spec.objective} per evaluation (dots; grey: infeasible or failed) and the best feasible so far (line)`
    : "no evaluation yet";
  if (!ys.length) return;
  let y0 = Math.min(...ys), y1 = Math.max(...ys);
  if (y0 === y1) { const d = Math.abs(y0) * 0.05 || 0.5; y0 -= d; y1 += d; }
  const n = Math.max(ev.length, 2);
  const sx = (i) => L + (i / (n - 1)) * (W - L - R);
  const sy = (v) => H - B - ((v - y0) / (y1 - y0)) * (H - B - T);
  const add = (tag, attrs, text) => svg.appendChild(svgEl(tag, attrs, text ?? null));
  add("line", { x1: L, y1: H - B, x2: W - R, y2: H - B, stroke: "#888" });
  add("line", { x1: L, y1: T, x2: L, y2: H - B, stroke: "#888" });
  for (let k = 0; k <= 4; k++) {
    const yv = y0 + ((y1 - y0) * k) / 4;
    add("text", { x: L - 6, y: sy(yv) + 4, "text-anchor": "end", "font-size": 11 }, yv.toPrecision(4));
  }
  for (let k = 1; k <= n; k += Math.max(1, Math.ceil(n / 10))) {
    add("text", { x: sx(k - 1), y: H - B + 15, "text-anchor": "middle", "font-size": 11 }, String(k));
  }
  add("text", { x: (W + L) / 2, y: H - 4, "text-anchor": "middle", "font-size": 12 }, "evaluation");
  const line = [];
  let best = null;
  ev.forEach((e, i) => {
    const ok = e.feasible;
    if (best !== null) line.push(`${sx(i)},${sy(best)}`); // a step: it changes at an evaluation
    const k = (body.best_so_far || [])[i];
    best = k === null || k === undefined ? null : ev[k].objective;
    if (best !== null) line.push(`${sx(i)},${sy(best)}`);
    if (e.objective === null || !Number.isFinite(e.objective)) return;
    const dot = add("circle", { cx: sx(i), cy: sy(e.objective), r: 4, fill: ok ? "#2764c5" : "#bbb", "data-evaluation": String(i + 1) });
    dot.appendChild(svgEl("title", {}, `#${i + 1}: ${fmt(e.objective)}${e.error ? ` (${e.error})` : ok ? "" : " (infeasible)"}`));
  });
  if (line.length) add("polyline", { points: line.join(" "), fill: "none", stroke: "#1a8a3a", "stroke-width": 2, id: "opt-best-line" });
}
