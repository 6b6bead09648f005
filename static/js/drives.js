// Studio page: "Drives & export" panel (issue 4 §5). Outside the 3D viewer, plain DOM + SVG.
// Reads the current design (GET /api/designs/{id}) at every run, so edits made in the viewer
// (which autosave) are used: positioning-drive torques for a load case and an optional imposed
// trajectory (POST /api/tracked/drive-torques), traction in the design's pipe
// (POST /api/tracked/traction), and robot export downloads (POST /api/tracked/export/{fmt}).
"use strict";

(() => {
  const designId = document.body.dataset.designId;
  const DRIVES = [
    "left_front_ring",
    "left_rear_ring",
    "left_arm",
    "right_front_ring",
    "right_rear_ring",
    "right_arm",
  ];
  const COLOURS = ["#1f6feb", "#8250df", "#bf3989", "#1a7f37", "#bc4c00", "#0a7b83"];
  const SURFACES = [
    "steel", "steel_wet", "steel_oily",
    "pvc", "pvc_wet", "pvc_oily",
    "concrete", "concrete_wet", "concrete_oily",
  ];
  const SVG_NS = "http://www.w3.org/2000/svg";

  // ------------------------------------------------------------------ small DOM helpers
  function h(tag, attrs = {}, ...children) {
    const node = document.createElement(tag);
    for (const [key, value] of Object.entries(attrs)) {
      if (value === null || value === undefined || value === false) continue;
      if (key === "class") node.className = value;
      else if (key === "text") node.textContent = value;
      else node.setAttribute(key, value === true ? "" : value);
    }
    for (const child of children) if (child !== null && child !== undefined) node.append(child);
    return node;
  }

  function s(tag, attrs = {}, ...children) {
    const node = document.createElementNS(SVG_NS, tag);
    for (const [key, value] of Object.entries(attrs)) node.setAttribute(key, String(value));
    for (const child of children) node.append(child);
    return node;
  }

  const fmt = (x, digits = 3) =>
    x === null || x === undefined || Number.isNaN(x) ? "–" : Number(x).toFixed(digits);
  const pct = (x) => (x === null || x === undefined ? "–" : `${(100 * x).toFixed(1)} %`);
  const yesNo = (b) => h("span", { class: b ? "dp-pass" : "dp-fail" }, b ? "yes" : "no");

  // ------------------------------------------------------------------ requests and errors
  // An API error response, its text from common.js's apiErrorText ("status: field: message").
  class ApiError extends Error {}

  async function post(path, payload) {
    const response = await fetch(path, {
      method: "POST",
      headers: { "Content-Type": "application/json" },
      body: JSON.stringify(payload),
    });
    if (!response.ok) {
      const body = await response.json().catch(() => null);
      throw new ApiError(apiErrorText(response.status, body, response.statusText));
    }
    return response;
  }

  async function loadDesign() {
    const response = await fetch(`/api/designs/${encodeURIComponent(designId)}`, {
      headers: { Accept: "application/json" },
    });
    const body = await response.json().catch(() => null);
    if (!response.ok) throw new ApiError(apiErrorText(response.status, body, response.statusText));
    if (!body || !body.tracked) throw new ApiError("this design has no tracked-robot mechanism");
    return body.tracked;
  }

  function showError(box, err) {
    box.textContent = err ? (err instanceof ApiError ? err.message : `Error: ${err.message || err}`) : "";
    box.hidden = !err;
  }

  async function busy(button, fn) {
    button.disabled = true;
    try {
      await fn();
    } finally {
      button.disabled = false;
    }
  }

  // ------------------------------------------------------------------ trajectory presets
  // One entry per drive: a motion-function expression of `time` (rad), or a time–position
  // table written "t, q; t, q; …" (s, rad). Empty: the drive holds the design's position.
  const TABLE_RE = /^\s*-?[\d.eE+-]+\s*,\s*-?[\d.eE+-]+\s*(;\s*-?[\d.eE+-]+\s*,\s*-?[\d.eE+-]+\s*)*;?\s*$/;

  function clamp(x, lo, hi) {
    return Math.min(Math.max(x, lo), hi);
  }

  const r6 = (x) => Number(x.toFixed(4));

  const PRESETS = {
    // Paper Fig. 4 in spirit: the left track is swung up and out, extended and rolled (three
    // drives move with smooth STEP functions over 80 % of the run), body horizontal.
    lift_orient: {
      label: "Lift & orient left track",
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

  // ------------------------------------------------------------------ the panel's markup
  const panel = document.getElementById("drives-panel");
  const toggle = document.getElementById("show-drives");
  if (!panel || !toggle) return;

  const numberField = (id, label, attrs) =>
    h("label", { class: "dp-field", for: id }, h("span", { text: label }), h("input", { id, type: "number", ...attrs }));

  const loadCase = h(
    "select",
    { id: "dp-load-case" },
    h("option", { value: "lift_track", text: "lift_track – lift & orient a track (body horizontal)" }),
    h("option", { value: "vertical_press", text: "vertical_press – tracks press the wall (body vertical)" }),
    h("option", { value: "axial_gravity", text: "axial_gravity – gravity along the body axis" }),
  );
  const drivesError = h("p", { class: "error dp-error", id: "dp-drives-error", role: "alert", hidden: true });
  const runButton = h("button", { type: "button", id: "dp-run" }, "Run load case");
  const runTrajButton = h("button", { type: "button", id: "dp-run-trajectory" }, "Run trajectory");
  const presetButtons = Object.entries(PRESETS).map(([key, p]) =>
    h("button", { type: "button", class: "secondary dp-preset", "data-preset": key }, p.label),
  );
  const motionInputs = {};
  const motionRows = DRIVES.map((name) => {
    const input = h("input", {
      id: `dp-motion-${name}`,
      type: "text",
      class: "dp-motion",
      placeholder: "hold (or STEP(time, 0, q0, 2, q1) / 0, q0; 2, q1)",
      spellcheck: "false",
    });
    motionInputs[name] = input;
    return h("label", { class: "dp-motion-row", for: input.id }, h("code", { text: name }), input);
  });
  const result = h("div", { id: "dp-result", class: "dp-result" });
  const plot = h("div", { id: "dp-plot", class: "dp-plot" });

  const surface = h(
    "select",
    { id: "dp-surface" },
    h("option", { value: "", text: "the pipe's surface" }),
    ...SURFACES.map((v) => h("option", { value: v, text: v.replace("_", ", ") })),
  );
  const orientation = h(
    "select",
    { id: "dp-orientation" },
    h("option", { value: "", text: "the design's pipe" }),
    h("option", { value: "horizontal", text: "horizontal" }),
    h("option", { value: "vertical", text: "vertical" }),
    h("option", { value: "inclined", text: "inclined" }),
  );
  const tractionButton = h("button", { type: "button", id: "dp-traction-run" }, "Check traction");
  const tractionError = h("p", { class: "error dp-error", id: "dp-traction-error", role: "alert", hidden: true });
  const tractionResult = h("div", { id: "dp-traction-result", class: "dp-result" });

  const exportButtons = ["urdf", "mjcf", "stl", "glb"].map((f) =>
    h("button", { type: "button", class: "secondary dp-export", "data-format": f }, f.toUpperCase()),
  );
  const exportError = h("p", { class: "error dp-error", id: "dp-export-error", role: "alert", hidden: true });
  const exportStatus = h("span", { class: "muted", id: "dp-export-status" });

  panel.replaceChildren(
    h(
      "header",
      { class: "dp-head" },
      h("strong", { text: "Drives & export" }),
      h("span", { class: "muted", id: "dp-status" }),
      h("button", { type: "button", class: "secondary dp-close", "aria-label": "Close the panel" }, "×"),
    ),
    h(
      "section",
      { class: "dp-section", "aria-label": "Drive torques" },
      h("h2", { text: "Positioning-drive torques" }),
      h("div", { class: "dp-row" },
        h("label", { class: "dp-field dp-grow", for: "dp-load-case" }, h("span", { text: "Load case" }), loadCase),
        numberField("dp-payload", "Payload per track (N)", { min: "0", step: "any", placeholder: "robot's weight" }),
      ),
      h("div", { class: "dp-row" }, runButton),
      h(
        "details",
        { class: "dp-trajectory", id: "dp-trajectory", open: true },
        h("summary", { text: "Trajectory (imposed drive motions)" }),
        h("p", { class: "muted dp-hint" },
          "Per drive: a motion function of ", h("code", { text: "time" }),
          " (rad), or a time–position table ", h("code", { text: "t, q; t, q; …" }),
          " (s, rad). Empty drives hold the design's position."),
        h("div", { class: "dp-row" }, h("span", { class: "muted", text: "Presets:" }), ...presetButtons),
        h("div", { class: "dp-row" },
          numberField("dp-t-end", "t_end (s)", { min: "0", step: "any", value: "6" }),
          numberField("dp-dt", "dt (s)", { min: "0", step: "any", value: "0.02" }),
        ),
        ...motionRows,
        h("div", { class: "dp-row" }, runTrajButton),
      ),
      drivesError,
      result,
      plot,
    ),
    h(
      "section",
      { class: "dp-section", "aria-label": "Traction" },
      h("h2", { text: "Traction in the pipe" }),
      h("div", { class: "dp-row" },
        h("label", { class: "dp-field", for: "dp-surface" }, h("span", { text: "Surface" }), surface),
        numberField("dp-mu", "or μ", { min: "0", max: "5", step: "any", placeholder: "preset" }),
        numberField("dp-safety", "Safety factor", { min: "1", max: "10", step: "any", value: "1.5" }),
      ),
      h("div", { class: "dp-row" },
        h("label", { class: "dp-field", for: "dp-orientation" }, h("span", { text: "Pipe axis" }), orientation),
        numberField("dp-inclination", "Inclination (°)", { min: "-90", max: "90", step: "any", placeholder: "inclined only" }),
      ),
      h("div", { class: "dp-row" }, tractionButton),
      tractionError,
      tractionResult,
    ),
    h(
      "section",
      { class: "dp-section", "aria-label": "Export" },
      h("h2", { text: "Export the robot" }),
      h("p", { class: "muted dp-hint", text: "In the design's current configuration." }),
      h("div", { class: "dp-row" }, ...exportButtons, exportStatus),
      exportError,
    ),
  );

  const $ = (sel) => panel.querySelector(sel);
  const numberOrNull = (sel) => {
    const v = $(sel).value.trim();
    return v === "" ? null : Number(v);
  };

  // ------------------------------------------------------------------ drive torques
  function renderDrives(data) {
    const rows = data.drives.map((d) => {
      const limiting = d.name === data.limiting_drive;
      const tr = h(
        "tr",
        { "data-drive": d.name, class: [d.ok ? "dp-ok" : "dp-bad", limiting ? "dp-limiting" : ""].join(" ").trim() },
        h("td", {}, h("code", { text: d.name }), limiting ? h("span", { class: "dp-badge", text: "limiting" }) : null),
        h("td", { class: "num", text: fmt(d.torque) }),
        h("td", { class: "num", text: fmt(d.peak_torque) }),
        h("td", { class: "num", text: fmt(d.rated_torque) }),
        h("td", { class: "num", text: pct(d.margin) }),
        h("td", {}, d.ok === null ? "–" : h("span", { class: d.ok ? "dp-pass" : "dp-fail", text: d.ok ? "ok" : "over" })),
      );
      return tr;
    });
    const table = h(
      "table",
      { class: "dp-table", id: "dp-drives-table" },
      h("thead", {}, h("tr", {},
        ...["drive", "torque (N·m)", "peak (N·m)", "rated (N·m)", "margin", "ok"].map((t) => h("th", { text: t })),
      )),
      h("tbody", {}, ...rows),
    );
    const servo = data.servo || {};
    const summary = h(
      "p",
      { class: "dp-summary" },
      "Total mass ", h("strong", { id: "dp-total-mass", text: `${fmt(data.total_mass, 2)} kg` }),
      " · limiting drive ", h("strong", { id: "dp-limiting", text: data.limiting_drive || "–" }),
      servo.name ? ` · servo ${servo.name}, rated ${fmt(servo.rated_torque, 2)} N·m` : "",
      data.payload !== null && data.payload !== undefined ? ` · payload ${fmt(data.payload, 1)} N per track` : "",
    );
    const parts = [summary, table];
    if (Array.isArray(data.paper) && data.paper.length) {
      parts.push(
        h("table", { class: "dp-table dp-paper", id: "dp-paper" },
          h("thead", {}, h("tr", {}, ...["", "paper peak (N·m)", "studio peak (N·m)"].map((t) => h("th", { text: t })))),
          h("tbody", {}, ...data.paper.map((p) =>
            h("tr", { title: p.note || "" },
              h("td", { text: p.label || p.kind }),
              h("td", { class: "num", text: `≤ ${fmt(p.paper_peak, 1)}` }),
              h("td", { class: "num", text: fmt(p.studio_peak) }),
            ),
          )),
        ),
      );
    }
    const notes = [...(data.assumptions || []), ...((data.time_series && data.time_series.warnings) || [])];
    if (servo.rated_source) notes.push(`rated torque: ${servo.rated_source}`);
    if (notes.length) {
      parts.push(h("details", { class: "dp-notes" }, h("summary", { text: "Assumptions" }),
        h("ul", {}, ...notes.map((n) => h("li", { text: n })))));
    }
    result.replaceChildren(...parts);
  }

  function niceStep(span, target) {
    const raw = span / Math.max(target, 1);
    const p = 10 ** Math.floor(Math.log10(raw));
    const m = raw / p;
    return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
  }

  function renderPlot(data) {
    const series = data.time_series;
    if (!series || !Array.isArray(series.t) || series.t.length < 2) {
      plot.replaceChildren();
      return;
    }
    const W = 520, H = 260, L = 48, R = 10, T = 12, B = 34;
    const t = series.t;
    const rated = [...new Set(data.drives.map((d) => d.rated_torque).filter((x) => x))];
    let lo = 0, hi = 0;
    for (const name of DRIVES) for (const v of series.torques[name] || []) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
    for (const r of rated) { lo = Math.min(lo, -r); hi = Math.max(hi, r); }
    const pad = 0.06 * (hi - lo || 1);
    lo -= pad; hi += pad;
    const t0 = t[0], t1 = t[t.length - 1];
    const x = (v) => L + ((v - t0) / (t1 - t0)) * (W - L - R);
    const y = (v) => T + ((hi - v) / (hi - lo)) * (H - T - B);
    const svg = s("svg", { viewBox: `0 0 ${W} ${H}`, class: "dp-svg", id: "dp-torque-plot", role: "img",
      "aria-label": "Drive torques over time" });
    // grid and axes
    const ys = niceStep(hi - lo, 5);
    for (let v = Math.ceil(lo / ys) * ys; v <= hi; v += ys) {
      svg.append(s("line", { x1: L, x2: W - R, y1: y(v), y2: y(v), class: Math.abs(v) < ys / 2 ? "dp-zero" : "dp-grid" }));
      svg.append(s("text", { x: L - 4, y: y(v) + 3, class: "dp-tick", "text-anchor": "end" }, fmt(v, ys < 1 ? 1 : 0)));
    }
    const xs = niceStep(t1 - t0, 6);
    for (let v = Math.ceil(t0 / xs) * xs; v <= t1 + 1e-9; v += xs) {
      svg.append(s("line", { x1: x(v), x2: x(v), y1: T, y2: H - B, class: "dp-grid" }));
      svg.append(s("text", { x: x(v), y: H - B + 13, class: "dp-tick", "text-anchor": "middle" }, fmt(v, xs < 1 ? 1 : 0)));
    }
    svg.append(s("rect", { x: L, y: T, width: W - L - R, height: H - T - B, class: "dp-frame" }));
    svg.append(s("text", { x: (L + W - R) / 2, y: H - 4, class: "dp-axis", "text-anchor": "middle" }, "time (s)"));
    svg.append(s("text", { x: 11, y: (T + H - B) / 2, class: "dp-axis", "text-anchor": "middle",
      transform: `rotate(-90 11 ${(T + H - B) / 2})` }, "torque (N·m)"));
    // servo rated limits
    for (const r of rated) {
      for (const v of [r, -r]) {
        svg.append(s("line", { x1: L, x2: W - R, y1: y(v), y2: y(v), class: "dp-limit", "data-limit": String(v) }));
      }
      svg.append(s("text", { x: W - R - 4, y: y(r) - 4, class: "dp-limit-label", "text-anchor": "end" },
        `rated ±${fmt(r, 2)} N·m`));
    }
    // the six series (thinned to ≤ 600 points each)
    const stride = Math.max(1, Math.ceil(t.length / 600));
    DRIVES.forEach((name, k) => {
      const values = series.torques[name] || [];
      const pts = [];
      for (let i = 0; i < values.length; i += stride) pts.push(`${x(t[i]).toFixed(1)},${y(values[i]).toFixed(1)}`);
      const last = values.length - 1;
      if (last >= 0 && last % stride) pts.push(`${x(t[last]).toFixed(1)},${y(values[last]).toFixed(1)}`);
      const limiting = name === data.limiting_drive;
      svg.append(s("polyline", { points: pts.join(" "), class: `dp-series${limiting ? " dp-series-limiting" : ""}`,
        stroke: COLOURS[k], "data-series": name }, s("title", {}, name)));
    });
    const legend = h("ul", { class: "dp-legend" }, ...DRIVES.map((name, k) =>
      h("li", {}, h("span", { class: "dp-swatch", style: `background:${COLOURS[k]}` }), name)));
    plot.replaceChildren(svg, legend);
  }

  // The servo and its rated share are the design's drive set-up (edited in the viewer's Fit
  // tab, stored as tracked.drives); older designs without one use the API's defaults.
  function servoOf(tracked) {
    const d = tracked.drives;
    return d ? { servo: d.servo, rated_fraction: d.rated_fraction } : {};
  }

  async function runDrives(button, withTrajectory) {
    showError(drivesError, null);
    await busy(button, async () => {
      try {
        const tracked = await loadDesign();
        const payload = {
          mechanism: tracked.mechanism,
          joints: tracked.joints,
          load_case: loadCase.value,
          ...servoOf(tracked),
        };
        const p = numberOrNull("#dp-payload");
        if (p !== null) payload.payload = p;
        if (withTrajectory) {
          const drives = {};
          for (const name of DRIVES) {
            const m = motionOf(motionInputs[name].value);
            if (m) drives[name] = m;
          }
          payload.trajectory = { t_end: numberOrNull("#dp-t-end"), dt: numberOrNull("#dp-dt"), drives };
        }
        const data = await (await post("/api/tracked/drive-torques", payload)).json();
        renderDrives(data);
        renderPlot(data);
        $("#dp-status").textContent = `${data.load_case}${withTrajectory ? " + trajectory" : ""}`;
      } catch (err) {
        showError(drivesError, err);
      }
    });
  }

  function applyPreset(key) {
    showError(drivesError, null);
    loadDesign()
      .then((tracked) => {
        const p = PRESETS[key].build(tracked.mechanism, tracked.joints);
        $("#dp-t-end").value = String(p.t_end);
        $("#dp-dt").value = String(r6(p.dt));
        for (const name of DRIVES) motionInputs[name].value = p.drives[name] || "";
        loadCase.value = "lift_track";
        return runDrives(runTrajButton, true);
      })
      .catch((err) => showError(drivesError, err));
  }

  // ------------------------------------------------------------------ traction
  async function runTraction() {
    showError(tractionError, null);
    await busy(tractionButton, async () => {
      try {
        const tracked = await loadDesign();
        const pipe = { ...tracked.pipe };
        for (const k of Object.keys(pipe)) if (pipe[k] === null) delete pipe[k];
        if (orientation.value) {
          pipe.orientation = orientation.value;
          const inc = numberOrNull("#dp-inclination");
          if (orientation.value === "inclined") pipe.inclination = ((inc ?? 0) * Math.PI) / 180;
          else delete pipe.inclination;
        }
        // the design's own parameters (G, F_w, P_u, ...), as the sweeps' traction analysis uses
        const body = {
          mechanism: tracked.mechanism,
          joints: tracked.joints,
          pipe,
          params: tracked.params,
          ...servoOf(tracked),
        };
        const mu = numberOrNull("#dp-mu");
        if (mu !== null) body.mu = mu;
        else if (surface.value) body.surface = surface.value;
        const sf = numberOrNull("#dp-safety");
        if (sf !== null) body.safety_factor = sf;
        const d = await (await post("/api/tracked/traction", body)).json();
        const row = (label, value, id) => h("tr", {}, h("th", { text: label }), h("td", { id }, value));
        tractionResult.replaceChildren(
          h("table", { class: "dp-table dp-kv", id: "dp-traction-table" }, h("tbody", {},
            row("can hold", yesNo(d.can_hold), "dp-can-hold"),
            row("can climb", yesNo(d.can_climb), "dp-can-climb"),
            row("required press force", d.required_press_force === null ? "–" : `${fmt(d.required_press_force, 1)} N`),
            row("required drive torque", d.required_drive_torque === null ? "–" : `${fmt(d.required_drive_torque)} N·m`),
            row("sprocket torque", d.sprocket_torque === null ? "–" : `${fmt(d.sprocket_torque)} N·m`),
            row("limited by", d.limited_by || "nothing", "dp-limited-by"),
            row("μ", `${fmt(d.mu, 2)} (${d.mu_source})`),
            row("mode · γ", `${d.mode} · ${fmt((d.gamma * 180) / Math.PI, 1)}°`),
          )),
          d.notes && d.notes.length ? h("ul", { class: "dp-notes muted" }, ...d.notes.map((n) => h("li", { text: n }))) : "",
        );
      } catch (err) {
        showError(tractionError, err);
      }
    });
  }

  // ------------------------------------------------------------------ export
  function filenameOf(response, fallback) {
    const cd = response.headers.get("Content-Disposition") || "";
    const star = /filename\*\s*=\s*UTF-8''([^;]+)/i.exec(cd);
    if (star) return decodeURIComponent(star[1]);
    const plain = /filename\s*=\s*"?([^";]+)"?/i.exec(cd);
    return plain ? plain[1] : fallback;
  }

  async function runExport(button) {
    const format = button.dataset.format;
    showError(exportError, null);
    exportStatus.textContent = "";
    await busy(button, async () => {
      try {
        const tracked = await loadDesign();
        const response = await post(`/api/tracked/export/${format}`, {
          mechanism: tracked.mechanism,
          joints: tracked.joints,
        });
        const blob = await response.blob();
        const name = filenameOf(response, `tracked_robot.${format}`);
        const url = URL.createObjectURL(blob);
        const a = h("a", { href: url, download: name, hidden: true });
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

  // ------------------------------------------------------------------ wiring
  function setOpen(open) {
    panel.hidden = !open;
    toggle.setAttribute("aria-expanded", String(open));
    document.body.classList.toggle("drives-open", open);
  }

  toggle.addEventListener("click", () => setOpen(panel.hidden));
  $(".dp-close").addEventListener("click", () => setOpen(false));
  runButton.addEventListener("click", () => runDrives(runButton, false));
  runTrajButton.addEventListener("click", () => runDrives(runTrajButton, true));
  for (const b of presetButtons) b.addEventListener("click", () => applyPreset(b.dataset.preset));
  tractionButton.addEventListener("click", runTraction);
  for (const b of exportButtons) b.addEventListener("click", () => runExport(b));
  orientation.addEventListener("change", () => {
    $("#dp-inclination").disabled = orientation.value !== "inclined";
  });
  $("#dp-inclination").disabled = true;
  // Only the tracked robot has positioning drives: hide the toggle for other families.
  fetch(`/api/designs/${encodeURIComponent(designId)}`, { headers: { Accept: "application/json" } })
    .then((r) => (r.ok ? r.json() : null))
    .then((d) => {
      if (d && !d.tracked) toggle.hidden = true;
      const setup = d && d.tracked && d.tracked.drives;
      if (setup) {
        // start from the design's drive set-up; the fields stay editable for what-ifs
        loadCase.value = setup.load_case;
        if (setup.payload !== null && setup.payload !== undefined) $("#dp-payload").value = String(setup.payload);
        $("#dp-safety").value = String(setup.safety_factor);
      }
    })
    .catch(() => {});
})();
