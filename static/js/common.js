// Helpers shared by the pages' modules (landing, studio, drives panel, sweeps): DOM building,
// API calls that turn an error response into "status: field: message" (the API's 422s name
// the field), the design and the studio's vocabulary (GET /api/vocabulary: the word lists
// the core declares; the pages keep no copy of them).

export const $ = (sel, root = document) => root.querySelector(sel);

// A message box: shows ``message`` (hidden when it is empty).
export function showMessage(box, message) {
  box.textContent = message || "";
  box.hidden = !message;
}

const SVG_NS = "http://www.w3.org/2000/svg";

function build(node, attrs, children, setAttribute) {
  for (const [key, value] of Object.entries(attrs)) {
    if (value === null || value === undefined || value === false) continue;
    if (key === "class") node.setAttribute("class", value);
    else if (key === "text") node.textContent = value;
    else if (key.startsWith("on") && typeof value === "function") node.addEventListener(key.slice(2), value);
    else setAttribute(key, value === true ? "" : String(value));
  }
  for (const child of children) if (child !== null && child !== undefined && child !== "") node.append(child);
  return node;
}

// el("button", {class: "x", onclick: fn, text: "label", hidden: true}, child, ...);
// null/undefined/false attributes and children are left out.
export function el(tag, attrs = {}, ...children) {
  const node = document.createElement(tag);
  return build(node, attrs, children, (k, v) => node.setAttribute(k, v));
}

// The same for SVG elements.
export function svg(tag, attrs = {}, ...children) {
  const node = document.createElementNS(SVG_NS, tag);
  return build(node, attrs, children, (k, v) => node.setAttribute(k, v));
}

// An error answered by the API; its message is apiErrorText's.
export class ApiError extends Error {}

export function apiErrorText(status, body, fallback) {
  const first = body && Array.isArray(body.detail) ? body.detail[0] : null;
  if (first) {
    const loc = Array.isArray(first.loc) ? first.loc.filter((p) => p !== "body").join(".") : "";
    return `${status}: ${loc ? `${loc}: ` : ""}${first.msg}`;
  }
  if (body && typeof body.detail === "string") return `${status}: ${body.detail}`;
  return `${status}: ${fallback}`;
}

// The response of a request (for files: .blob()); ApiError when it is not a success.
export async function request(path, options = {}) {
  const response = await fetch(path, {
    ...options,
    headers: { "Content-Type": "application/json", Accept: "application/json", ...(options.headers || {}) },
  });
  if (!response.ok) {
    const body = await response.json().catch(() => null);
    throw new ApiError(apiErrorText(response.status, body, response.statusText));
  }
  return response;
}

// The JSON answer of a request; ApiError when it is not a success.
export async function api(path, options = {}) {
  const response = await request(path, options);
  return response.status === 204 ? null : response.json().catch(() => null);
}

export const designPath = (id) => `/api/designs/${encodeURIComponent(id)}`;

export const getDesign = (id) => api(designPath(id));

let vocabularyPromise = null;

// The vocabulary a server-rendered page carries (<script type="application/json"
// id="vocabulary">), or null.
export function embeddedVocabulary() {
  const node = document.getElementById("vocabulary");
  if (!node) return null;
  try {
    return JSON.parse(node.textContent);
  } catch {
    return null;
  }
}

// The studio's word lists (cached for the page's life: they change with the server only).
export function vocabulary() {
  if (!vocabularyPromise) {
    const embedded = embeddedVocabulary();
    if (embedded) return (vocabularyPromise = Promise.resolve(embedded));
    vocabularyPromise = api("/api/vocabulary").catch((err) => {
      vocabularyPromise = null; // a later call tries again
      throw err;
    });
  }
  return vocabularyPromise;
}

// The vocabulary's entry for one family ({name, title, presets, drives, export_formats, ...}).
export async function familyOf(name) {
  const v = await vocabulary();
  return v.families.find((f) => f.name === name) || null;
}
