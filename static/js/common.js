// Helpers shared by the pages' scripts (landing, studio): DOM building and API calls that
// turn an error response into "status: field: message" (the API's 422s name the field).
"use strict";

const $ = (sel) => document.querySelector(sel);

// el("button", {class: "x", onclick: fn}, "text", child, ...)
function el(tag, attrs = {}, ...children) {
  const node = document.createElement(tag);
  for (const [key, value] of Object.entries(attrs)) {
    if (key === "class") node.className = value;
    else if (key.startsWith("on")) node.addEventListener(key.slice(2), value);
    else node.setAttribute(key, value);
  }
  for (const child of children) node.append(child);
  return node;
}

function apiErrorText(status, body, fallback) {
  const first = body && Array.isArray(body.detail) ? body.detail[0] : null;
  if (first) {
    const loc = Array.isArray(first.loc) ? first.loc.filter((p) => p !== "body").join(".") : "";
    return `${status}: ${loc ? `${loc}: ` : ""}${first.msg}`;
  }
  if (body && typeof body.detail === "string") return `${status}: ${body.detail}`;
  return `${status}: ${fallback}`;
}

async function api(path, options = {}) {
  const response = await fetch(path, {
    headers: { "Content-Type": "application/json", Accept: "application/json" },
    ...options,
  });
  const body = await response.json().catch(() => null);
  if (!response.ok) throw new Error(apiErrorText(response.status, body, response.statusText));
  return body;
}
