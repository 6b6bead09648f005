// Studio page: the tracked robot's "Drives & export" panel, added by studio.js to a design
// whose family has positioning drives (never on a rolling quadruped). Plain DOM + SVG.
//
// The drive set-up is the design's own (tracked.drives), the one the viewer's Fit tab shows
// under "Drive margins": the panel reads it from the stored design when it opens and before
// every run, and a change made here is saved to the design (the viewer then reloads to show
// it). Positioning-drive torques for the set-up's load case and an optional imposed
// trajectory (POST /api/tracked/drive-torques), traction in the design's pipe
// (POST /api/tracked/traction) and robot files (POST /api/tracked/export/{format}).
// Word lists (drives, load cases, surfaces, orientations, servos, formats): the vocabulary.
import { $, ApiError, api, designPath, el, getDesign, request, showMessage, svg } from "./common.js";

const COLOURS = ["#1f6feb", "#8250df", "#bf3989", "#1a7f37", "#bc4c00", "#0a7b83"];

const fmt = (x, digits = 3) =>
  x === null || x === undefined || Number.isNaN(x) ? "–" : Number(x).toFixed(digits);
const pct = (x) => (x === null || x === undefined ? "–" : `${(100 * x).toFixed(1)} %`);
const yesNo = (b) => el("span", { class: b ? "dp-pass" : "dp-fail" }, b ? "yes" : "no");
const r6 = (x) => Number(x.toFixed(4));
const clamp = (x, lo, hi) => Math.min(Math.max(x, lo), hi);

function showError(box, err) {
  showMessage(box, err ? (err instanceof ApiError ? err.message : `Error: ${err.message || err}`) : "");
}

async function busy(button, fn) {
  button.disabled = true;
  try {
    await fn();
  } finally {
    button.disabled = false;
  }
}

const post = (path, payload) => request(path, { method: "POST", body: JSON.stringify(payload) });

// ------------------------------------------------------------------ trajectory presets
// One entry per drive: a motion-function expression of `time` (rad), or a time–position
// table written "t, q; t, q; …" (s, rad). Empty: the drive holds the design's position.
const TABLE_RE = /^\s*-?[\d.eE+-]+\s*,\s*-?[\d.eE+-]+\s*(;\s*-?[\d.eE+-]+\s*,\s*-?[\d.eE+-]+\s*)*;?\s*$/;

const PRESETS = {
  // Paper Fig. 4 in spirit: the left track is swung up and out, extended and rolled (three
  // drives move with smooth STEP functions over 80 % of the run), body horizontal: the
  // lift_track load case, which the preset makes the design's.
  lift_orient: {
    label: "Lift & orient left track",
    loadCase: "lift_track",
    build(mech, joints) {
      const T = 6;
      const spread = 0.5 * (mech.spread_min + mech.spread_max);
      const mean = (110 * Math.PI) / 180;
      const f = Math.min(mean + spread / 2, mech.ring_max - 1e-3);
      const r = Math.max(f - spread, mech.ring_min + 1e-3);
      const a = clamp((30 * Math.PI) / 180, mech.arm_min, mech.arm_max);
      const step = (q0, q1) => `STEP(time, 0, ${r6(q0)}, ${r6(T * 0.8)}, ${r6(q1)})`;
      return {
        t_end: T,
        dt: T / 300,
        drives: {
          left_front_ring: step(joints.left_front_ring, f),
          left_rear_ring: step(joints.left_rear_ring, r),
          left_arm: step(joints.left_arm, a),
        },
      };
    },
  },
  // A time–position table: both arms rolled out and back (spline through the points).
  roll_arms: {
    label: "Roll both arms (table)",
    loadCase: null,
    build(mech, joints) {
      const table = (q0) => {
        const q1 = clamp(q0 + 0.6, mech.arm_min + 1e-3, mech.arm_max - 1e-3);
        return `0, ${r6(q0)}; 1.5, ${r6(q1)}; 3, ${r6(q0)}`;
      };
      return {
        t_end: 3,
        dt: 0.01,
        drives: { left_arm: table(joints.left_arm), right_arm: table(joints.right_arm) },
      };
    },
  },
};

function motionOf(text) {
  const value = text.trim();
  if (!value) return null;
  if (TABLE_RE.test(value)) {
    const table = value
      .split(";")
      .map((row) => row.trim())
      .filter(Boolean)
      .map((row) => row.split(",").map((x) => Number(x.trim())));
    return { table };
  }
  return { expression: value };
}

function filenameOf(response, fallback) {
  const cd = response.headers.get("Content-Disposition") || "";
  const star = /filename\*\s*=\s*UTF-8''([^;]+)/i.exec(cd);
  if (star) return decodeURIComponent(star[1]);
  const plain = /filename\s*=\s*"?([^";]+)"?/i.exec(cd);
  return plain ? plain[1] : fallback;
}

// ------------------------------------------------------------------ results
// The drives' table (the limiting drive marked), the paper's peaks and the assumptions.
function renderDrives(result, data) {
  const rows = data.drives.map((d) => {
    const limiting = d.name === data.limiting_drive;
    const tr = el(
      "tr",
      { "data-drive": d.name, class: [d.ok ? "dp-ok" : "dp-bad", limiting ? "dp-limiting" : ""].join(" ").trim() },
      el("td", {}, el("code", { text: d.name }), limiting ? el("span", { class: "dp-badge", text: "limiting" }) : null),
      el("td", { class: "num", text: fmt(d.torque) }),
      el("td", { class: "num", text: fmt(d.peak_torque) }),
      el("td", { class: "num", text: fmt(d.rated_torque) }),
      el("td", { class: "num", text: pct(d.margin) }),
      el("td", {}, d.ok === null ? "–" : el("span", { class: d.ok ? "dp-pass" : "dp-fail", text: d.ok ? "ok" : "over" })),
    );
    return tr;
  });
  const table = el(
    "table",
    { class: "dp-table", id: "dp-drives-table" },
    el("thead", {}, el("tr", {},
      ...["drive", "torque (N·m)", "peak (N·m)", "rated (N·m)", "margin", "ok"].map((t) => el("th", { text: t })),
    )),
    el("tbody", {}, ...rows),
  );
  const servo = data.servo || {};
  const summary = el(
    "p",
    { class: "dp-summary" },
    "Total mass ", el("strong", { id: "dp-total-mass", text: `${fmt(data.total_mass, 2)} kg` }),
    " · limiting drive ", el("strong", { id: "dp-limiting", text: data.limiting_drive || "–" }),
    servo.name ? ` · servo ${servo.name}, rated ${fmt(servo.rated_torque, 2)} N·m` : "",
    data.payload !== null && data.payload !== undefined ? ` · payload ${fmt(data.payload, 1)} N per track` : "",
  );
  const parts = [summary, table];
  if (Array.isArray(data.paper) && data.paper.length) {
    parts.push(
      el("table", { class: "dp-table dp-paper", id: "dp-paper" },
        el("thead", {}, el("tr", {}, ...["", "paper peak (N·m)", "studio peak (N·m)"].map((t) => el("th", { text: t })))),
        el("tbody", {}, ...data.paper.map((p) =>
          el("tr", { title: p.note || "" },
            el("td", { text: p.label || p.kind }),
            el("td", { class: "num", text: `≤ ${fmt(p.paper_peak, 1)}` }),
            el("td", { class: "num", text: fmt(p.studio_peak) }),
          ),
        )),
      ),
    );
  }
  const notes = [...(data.assumptions || []), ...((data.time_series && data.time_series.warnings) || [])];
  if (servo.rated_source) notes.push(`rated torque: ${servo.rated_source}`);
  if (notes.length) {
    parts.push(el("details", { class: "dp-notes" }, el("summary", { text: "Assumptions" }),
      el("ul", {}, ...notes.map((n) => el("li", { text: n })))));
  }
  result.replaceChildren(...parts);
}

function niceStep(span, target) {
  const raw = span / Math.max(target, 1);
  const p = 10 ** Math.floor(Math.log10(raw));
  const m = raw / p;
  return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
}

// The six torque series over time with the servo's rated limits (SVG).
function renderPlot(plot, drives, data) {
  const series = data.time_series;
  if (!series || !Array.isArray(series.t) || series.t.length < 2) {
    plot.replaceChildren();
    return;
  }
  const W = 520, H = 260, L = 48, R = 10, T = 12, B = 34;
  const t = series.t;
  const rated = [...new Set(data.drives.map((d) => d.rated_torque).filter((x) => x))];
  let lo = 0, hi = 0;
  for (const name of drives) for (const v of series.torques[name] || []) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
  for (const r of rated) { lo = Math.min(lo, -r); hi = Math.max(hi, r); }
  const pad = 0.06 * (hi - lo || 1);
  lo -= pad; hi += pad;
  const t0 = t[0], t1 = t[t.length - 1];
  const x = (v) => L + ((v - t0) / (t1 - t0)) * (W - L - R);
  const y = (v) => T + ((hi - v) / (hi - lo)) * (H - T - B);
  const plotSvg = svg("svg", { viewBox: `0 0 ${W} ${H}`, class: "dp-svg", id: "dp-torque-plot", role: "img",
    "aria-label": "Drive torques over time" });
  // grid and axes
  const ys = niceStep(hi - lo, 5);
  for (let v = Math.ceil(lo / ys) * ys; v <= hi; v += ys) {
    plotSvg.append(svg("line", { x1: L, x2: W - R, y1: y(v), y2: y(v), class: Math.abs(v) < ys / 2 ? "dp-zero" : "dp-grid" }));
    plotSvg.append(svg("text", { x: L - 4, y: y(v) + 3, class: "dp-tick", "text-anchor": "end" }, fmt(v, ys < 1 ? 1 : 0)));
  }
  const xs = niceStep(t1 - t0, 6);
  for (let v = Math.ceil(t0 / xs) * xs; v <= t1 + 1e-9; v += xs) {
    plotSvg.append(svg("line", { x1: x(v), x2: x(v), y1: T, y2: H - B, class: "dp-grid" }));
    plotSvg.append(svg("text", { x: x(v), y: H - B + 13, class: "dp-tick", "text-anchor": "middle" }, fmt(v, xs < 1 ? 1 : 0)));
  }
  plotSvg.append(svg("rect", { x: L, y: T, width: W - L - R, height: H - T - B, class: "dp-frame" }));
  plotSvg.append(svg("text", { x: (L + W - R) / 2, y: H - 4, class: "dp-axis", "text-anchor": "middle" }, "time (s)"));
  plotSvg.append(svg("text", { x: 11, y: (T + H - B) / 2, class: "dp-axis", "text-anchor": "middle",
    transform: `rotate(-90 11 ${(T + H - B) / 2})` }, "torque (N·m)"));
  // servo rated limits
  for (const r of rated) {
    for (const v of [r, -r]) {
      plotSvg.append(svg("line", { x1: L, x2: W - R, y1: y(v), y2: y(v), class: "dp-limit", "data-limit": String(v) }));
    }
    plotSvg.append(svg("text", { x: W - R - 4, y: y(r) - 4, class: "dp-limit-label", "text-anchor": "end" },
      `rated ±${fmt(r, 2)} N·m`));
  }
  // the six series (thinned to ≤ 600 points each)
  const stride = Math.max(1, Math.ceil(t.length / 600));
  drives.forEach((name, k) => {
    const values = series.torques[name] || [];
    const pts = [];
    for (let i = 0; i < values.length; i += stride) pts.push(`${x(t[i]).toFixed(1)},${y(values[i]).toFixed(1)}`);
    const last = values.length - 1;
    if (last >= 0 && last % stride) pts.push(`${x(t[last]).toFixed(1)},${y(values[last]).toFixed(1)}`);
    const limiting = name === data.limiting_drive;
    plotSvg.append(svg("polyline", { points: pts.join(" "), class: `dp-series${limiting ? " dp-series-limiting" : ""}`,
      stroke: COLOURS[k], "data-series": name }, svg("title", {}, name)));
  });
  const legend = el("ul", { class: "dp-legend" }, ...drives.map((name, k) =>
    el("li", {}, el("span", { class: "dp-swatch", style: `background:${COLOURS[k]}` }), name)));
  plot.replaceChildren(plotSvg, legend);
}


// ------------------------------------------------------------------ the panel
const numberField = (id, label, attrs) =>
  el("label", { class: "dp-field", for: id }, el("span", { text: label }), el("input", { id, type: "number", ...attrs }));

// An input's min, max and hint from a field of the vocabulary (the core's declaration, SI),
// shown as SI × ``factor`` (100 for %, 180/π for degrees).
const shownRound = (x) => String(Number(x.toPrecision(12)));
function bounds(field, factor = 1) {
  return {
    min: field.minimum === null ? null : shownRound(field.minimum * factor),
    max: field.maximum === null ? null : shownRound(field.maximum * factor),
    title: field.description || null,
    step: "any",
  };
}

const option = (value, text) => el("option", { value, text });

// The fields of the design's drive set-up (tracked.drives) ⇄ the panel's inputs.
class DriveSetUp {
  constructor(vocab) {
    this.loadCase = el("select", { id: "dp-load-case" },
      ...vocab.load_cases.map((c) => el("option", { value: c.name, text: c.name, title: c.description })));
    this.servo = el("select", { id: "dp-servo" }, ...vocab.servos.map((s) => option(s.name, s.description)));
    this.inputs = [this.loadCase, this.servo];
  }

  // after the panel's markup exists
  bind(root) {
    this.payload = $("#dp-payload", root);
    this.rated = $("#dp-rated", root);
    this.safety = $("#dp-safety", root);
    this.inputs.push(this.payload, this.rated, this.safety);
  }

  // the stored set-up in the inputs (not in one being edited: its change is saved next)
  show(setup) {
    const set = (input, text) => {
      if (input !== document.activeElement) input.value = text;
    };
    set(this.loadCase, setup.load_case);
    set(this.payload, setup.payload === null || setup.payload === undefined ? "" : String(setup.payload));
    set(this.servo, setup.servo);
    set(this.rated, String(r6(100 * setup.rated_fraction)));
    set(this.safety, String(setup.safety_factor));
  }

  // the field an input edits and its value as the input says (the API checks it and names
  // it when it is bad)
  field(input) {
    const number = () => (input.value.trim() === "" ? null : Number(input.value));
    if (input === this.loadCase) return { load_case: input.value };
    if (input === this.servo) return { servo: input.value };
    if (input === this.payload) return { payload: number() };
    if (input === this.safety) return { safety_factor: number() };
    const rated = number();
    return { rated_fraction: rated === null ? null : rated / 100 };
  }
}

// The panel and its toggle (in ``nav``) for the design ``designId`` of ``family`` (its
// vocabulary entry); ``reloadViewer`` after the set-up is saved. Returns the panel at once;
// its fields show the stored set-up when the design has been read.
export function mountDrivesPanel({ designId, vocab, family, nav, reloadViewer }) {
  const drives = family.drives;
  const field = (path, factor) => bounds(vocab.fields[path], factor);
  const DEG = 180 / Math.PI;
  const setUp = new DriveSetUp(vocab);

  const toggle = el("button", {
    type: "button", class: "secondary", id: "show-drives", "aria-expanded": "false", "aria-controls": "drives-panel",
  }, "Drives & export");
  const sweeps = $("#open-sweeps", nav);
  nav.insertBefore(toggle, sweeps);
  const panel = el("aside", { class: "drives-panel", id: "drives-panel", hidden: true, "aria-label": "Drives and export" });
  document.body.append(panel);
  const q = (sel) => $(sel, panel);

  const drivesError = el("p", { class: "error dp-error", id: "dp-drives-error", role: "alert", hidden: true });
  const runButton = el("button", { type: "button", id: "dp-run" }, "Run load case");
  const runTrajButton = el("button", { type: "button", id: "dp-run-trajectory" }, "Run trajectory");
  const presetButtons = Object.entries(PRESETS).map(([key, p]) =>
    el("button", { type: "button", class: "secondary dp-preset", "data-preset": key }, p.label),
  );
  const motionInputs = {};
  const motionRows = drives.map((name) => {
    const input = el("input", {
      id: `dp-motion-${name}`,
      type: "text",
      class: "dp-motion",
      placeholder: "hold (or STEP(time, 0, q0, 2, q1) / 0, q0; 2, q1)",
      spellcheck: "false",
    });
    motionInputs[name] = input;
    return el("label", { class: "dp-motion-row", for: input.id }, el("code", { text: name }), input);
  });
  const result = el("div", { id: "dp-result", class: "dp-result" });
  const plot = el("div", { id: "dp-plot", class: "dp-plot" });

  const surface = el("select", { id: "dp-surface" }, option("", "the pipe's surface"),
    ...vocab.surfaces.map((v) => el("option", { value: v.name, text: v.name.replace("_", ", "), title: v.description })));
  const orientation = el("select", { id: "dp-orientation" }, option("", "the design's pipe"),
    ...vocab.orientations.map((v) => option(v, v)));
  const tractionButton = el("button", { type: "button", id: "dp-traction-run" }, "Check traction");
  const tractionError = el("p", { class: "error dp-error", id: "dp-traction-error", role: "alert", hidden: true });
  const tractionResult = el("div", { id: "dp-traction-result", class: "dp-result" });

  const exportButtons = family.export_formats.map((f) =>
    el("button", { type: "button", class: "secondary dp-export", "data-format": f }, f.toUpperCase()),
  );
  const exportError = el("p", { class: "error dp-error", id: "dp-export-error", role: "alert", hidden: true });
  const exportStatus = el("span", { class: "muted", id: "dp-export-status" });

  panel.replaceChildren(
    el("header", { class: "dp-head" },
      el("strong", { text: "Drives & export" }),
      el("span", { class: "muted", id: "dp-status" }),
      el("button", { type: "button", class: "secondary dp-close", "aria-label": "Close the panel" }, "×"),
    ),
    el("section", { class: "dp-section", "aria-label": "Drive set-up" },
      el("h2", { text: "Drive set-up" }),
      el("p", { class: "muted dp-hint" },
        "The design's drive set-up, also under “Drive margins” in the viewer's Fit tab: a change here is saved."),
      el("div", { class: "dp-row" },
        el("label", { class: "dp-field dp-grow", for: "dp-load-case" }, el("span", { text: "Load case" }), setUp.loadCase),
        numberField("dp-payload", "Payload per track (N)", { ...field("drives.payload"), placeholder: "robot's weight" }),
      ),
      el("div", { class: "dp-row" },
        el("label", { class: "dp-field dp-grow", for: "dp-servo" }, el("span", { text: "Servo" }), setUp.servo),
        numberField("dp-rated", "Rated / stall (%)", field("drives.rated_fraction", 100)),
        numberField("dp-safety", "Safety factor", field("drives.safety_factor")),
      ),
      el("p", { class: "muted dp-hint", id: "dp-setup-status" }),
    ),
    el("section", { class: "dp-section", "aria-label": "Drive torques" },
      el("h2", { text: "Positioning-drive torques" }),
      el("div", { class: "dp-row" }, runButton),
      el("details", { class: "dp-trajectory", id: "dp-trajectory", open: true },
        el("summary", { text: "Trajectory (imposed drive motions)" }),
        el("p", { class: "muted dp-hint" },
          "Per drive: a motion function of ", el("code", { text: "time" }),
          " (rad), or a time–position table ", el("code", { text: "t, q; t, q; …" }),
          " (s, rad). Empty drives hold the design's position."),
        el("div", { class: "dp-row" }, el("span", { class: "muted", text: "Presets:" }), ...presetButtons),
        el("div", { class: "dp-row" },
          numberField("dp-t-end", "t_end (s)", { ...field("trajectory.t_end"), value: "6" }),
          numberField("dp-dt", "dt (s)", { ...field("trajectory.dt"), value: String(vocab.fields["trajectory.dt"].default) }),
        ),
        ...motionRows,
        el("div", { class: "dp-row" }, runTrajButton),
      ),
      drivesError,
      result,
      plot,
    ),
    el("section", { class: "dp-section", "aria-label": "Traction" },
      el("h2", { text: "Traction in the pipe" }),
      el("div", { class: "dp-row" },
        el("label", { class: "dp-field", for: "dp-surface" }, el("span", { text: "Surface" }), surface),
        numberField("dp-mu", "or μ", { ...field("traction.mu"), placeholder: "preset" }),
      ),
      el("div", { class: "dp-row" },
        el("label", { class: "dp-field", for: "dp-orientation" }, el("span", { text: "Pipe axis" }), orientation),
        numberField("dp-inclination", "Inclination (°)", { ...field("pipe.inclination", DEG), placeholder: "inclined only" }),
      ),
      el("div", { class: "dp-row" }, tractionButton),
      tractionError,
      tractionResult,
    ),
    el("section", { class: "dp-section", "aria-label": "Export" },
      el("h2", { text: "Export the robot" }),
      el("p", { class: "muted dp-hint", text: "In the design's current configuration." }),
      el("div", { class: "dp-row" }, ...exportButtons, exportStatus),
      exportError,
    ),
  );
  setUp.bind(panel);
  const numberOrNull = (sel) => {
    const v = q(sel).value.trim();
    return v === "" ? null : Number(v);
  };

  // ---------------------------------------------------------------- the stored set-up
  // Saves run one after the other; each resolves to whether it was stored.
  let saving = Promise.resolve(true);

  // The stored design's tracked part, its set-up shown (after any save in flight).
  async function stored() {
    await saving;
    const design = await getDesign(designId);
    setUp.show(design.tracked.drives);
    return design;
  }

  async function put(changes) {
    // on top of the latest revision; a concurrent save (the viewer) gets one retry
    for (let attempt = 0; ; attempt++) {
      const design = await getDesign(designId);
      const drivesNow = { ...design.tracked.drives, ...changes };
      if (JSON.stringify(drivesNow) === JSON.stringify(design.tracked.drives)) return { design, changed: false };
      const tracked = { ...design.tracked, drives: drivesNow };
      try {
        const saved = await api(designPath(designId), {
          method: "PUT",
          body: JSON.stringify({ revision: design.revision, tracked }),
        });
        return { design: saved, changed: true };
      } catch (err) {
        if (attempt > 0 || !err.message.startsWith("409")) throw err;
      }
    }
  }

  function save(changes) {
    showError(drivesError, null);
    const status = q("#dp-setup-status");
    saving = saving.then(async () => {
      try {
        const { design, changed } = await put(changes);
        setUp.show(design.tracked.drives);
        status.textContent = `✓ Saved · revision ${design.revision}`;
        if (changed) reloadViewer(); // the viewer's Fit tab shows the stored set-up
        return true;
      } catch (err) {
        showError(drivesError, err);
        status.textContent = "not saved: the stored set-up is kept";
        return false;
      }
    });
    return saving;
  }

  for (const input of setUp.inputs) {
    input.addEventListener("change", () => save(setUp.field(input)));
  }

  // ---------------------------------------------------------------- drive torques
  async function runDrives(button, withTrajectory) {
    if (!(await saving)) return; // a change that was refused: its message stays
    showError(drivesError, null);
    await busy(button, async () => {
      try {
        const design = await stored();
        const t = design.tracked;
        const d = t.drives;
        const payload = {
          mechanism: t.mechanism,
          joints: t.joints,
          load_case: d.load_case,
          placement: d.placement,
          servo: d.servo,
          rated_fraction: d.rated_fraction,
        };
        if (d.payload !== null && d.payload !== undefined) payload.payload = d.payload;
        if (withTrajectory) {
          const motions = {};
          for (const name of drives) {
            const m = motionOf(motionInputs[name].value);
            if (m) motions[name] = m;
          }
          payload.trajectory = { t_end: numberOrNull("#dp-t-end"), dt: numberOrNull("#dp-dt"), drives: motions };
        }
        const data = await (await post("/api/tracked/drive-torques", payload)).json();
        renderDrives(result, data);
        renderPlot(plot, drives, data);
        q("#dp-status").textContent = `${data.load_case}${withTrajectory ? " + trajectory" : ""}`;
      } catch (err) {
        showError(drivesError, err);
      }
    });
  }

  async function applyPreset(key) {
    showError(drivesError, null);
    try {
      const preset = PRESETS[key];
      if (preset.loadCase && setUp.loadCase.value !== preset.loadCase) {
        setUp.loadCase.value = preset.loadCase;
        if (!(await save(setUp.field(setUp.loadCase)))) return;
      }
      const t = (await stored()).tracked;
      const p = preset.build(t.mechanism, t.joints);
      q("#dp-t-end").value = String(p.t_end);
      q("#dp-dt").value = String(r6(p.dt));
      for (const name of drives) motionInputs[name].value = p.drives[name] || "";
      await runDrives(runTrajButton, true);
    } catch (err) {
      showError(drivesError, err);
    }
  }

  // ---------------------------------------------------------------- traction
  async function runTraction() {
    showError(tractionError, null);
    await busy(tractionButton, async () => {
      try {
        const t = (await stored()).tracked;
        const pipe = { ...t.pipe };
        for (const k of Object.keys(pipe)) if (pipe[k] === null) delete pipe[k];
        if (orientation.value) {
          pipe.orientation = orientation.value;
          const inc = numberOrNull("#dp-inclination");
          if (orientation.value === "inclined") pipe.inclination = ((inc ?? 0) * Math.PI) / 180;
          else delete pipe.inclination;
        }
        // the design's own parameters (G, F_w, P_u, ...), as the sweeps' traction analysis uses
        const body = {
          mechanism: t.mechanism,
          joints: t.joints,
          pipe,
          params: t.params,
          servo: t.drives.servo,
          rated_fraction: t.drives.rated_fraction,
          safety_factor: t.drives.safety_factor,
        };
        const mu = numberOrNull("#dp-mu");
        if (mu !== null) body.mu = mu;
        else if (surface.value) body.surface = surface.value;
        const d = await (await post("/api/tracked/traction", body)).json();
        const row = (label, value, id) => el("tr", {}, el("th", { text: label }), el("td", { id }, value));
        tractionResult.replaceChildren(
          el("table", { class: "dp-table dp-kv", id: "dp-traction-table" }, el("tbody", {},
            row("can hold", yesNo(d.can_hold), "dp-can-hold"),
            row("can climb", yesNo(d.can_climb), "dp-can-climb"),
            row("required press force", d.required_press_force === null ? "–" : `${fmt(d.required_press_force, 1)} N`),
            row("required drive torque", d.required_drive_torque === null ? "–" : `${fmt(d.required_drive_torque)} N·m`),
            row("sprocket torque", d.sprocket_torque === null ? "–" : `${fmt(d.sprocket_torque)} N·m`),
            row("limited by", d.limited_by || "nothing", "dp-limited-by"),
            row("μ", `${fmt(d.mu, 2)} (${d.mu_source})`),
            row("mode · γ", `${d.mode} · ${fmt((d.gamma * 180) / Math.PI, 1)}°`),
          )),
          d.notes && d.notes.length ? el("ul", { class: "dp-notes muted" }, ...d.notes.map((n) => el("li", { text: n }))) : null,
        );
      } catch (err) {
        showError(tractionError, err);
      }
    });
  }

  // ---------------------------------------------------------------- export
  async function runExport(button) {
    const format = button.dataset.format;
    showError(exportError, null);
    exportStatus.textContent = "";
    await busy(button, async () => {
      try {
        const design = await stored();
        const t = design.tracked;
        const named = `?${new URLSearchParams({ name: design.name })}`; // the file is named after the design
        const response = await post(`/api/tracked/export/${format}${named}`, { mechanism: t.mechanism, joints: t.joints });
        const blob = await response.blob();
        const name = filenameOf(response, `robot.${format}`);
        const url = URL.createObjectURL(blob);
        const a = el("a", { href: url, download: name, hidden: true });
        document.body.append(a);
        a.click();
        a.remove();
        setTimeout(() => URL.revokeObjectURL(url), 10_000);
        exportStatus.textContent = `downloaded ${name} (${(blob.size / 1024).toFixed(1)} kB)`;
      } catch (err) {
        showError(exportError, err);
      }
    });
  }

  // ---------------------------------------------------------------- wiring
  function setOpen(open) {
    panel.hidden = !open;
    toggle.setAttribute("aria-expanded", String(open));
    document.body.classList.toggle("drives-open", open);
    if (open) stored().catch((err) => showError(drivesError, err)); // the set-up as stored now
  }

  toggle.addEventListener("click", () => setOpen(panel.hidden));
  q(".dp-close").addEventListener("click", () => setOpen(false));
  runButton.addEventListener("click", () => runDrives(runButton, false));
  runTrajButton.addEventListener("click", () => runDrives(runTrajButton, true));
  for (const b of presetButtons) b.addEventListener("click", () => applyPreset(b.dataset.preset));
  tractionButton.addEventListener("click", runTraction);
  for (const b of exportButtons) b.addEventListener("click", () => runExport(b));
  orientation.addEventListener("change", () => {
    q("#dp-inclination").disabled = orientation.value !== "inclined";
  });
  q("#dp-inclination").disabled = true;
  stored().catch((err) => showError(drivesError, err));
  return panel;
}
