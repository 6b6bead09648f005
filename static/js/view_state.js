// The studio's view state in this browser: what a reload brings back.
//
// The viewer (same origin, in the page's iframe) writes the camera, the colour mode, the
// result shown and its playback time under "<viser's prefix>studio-view/<design id>"
// (app/viewer/view_state.py). The active tab is kept here: viser's tab group tells the
// server nothing about it, so this module watches the tabs in the viewer's document and
// clicks the remembered ones again after a reload (until the user picks one first).
// Bounded: the designs opened last (MAX_DESIGNS) keep their records, older ones go, and
// a deleted design's records go with it (forgetDesign).

const INDEX_KEY = "studio-view-index";
const TABS_PREFIX = "studio-tabs/";
const VIEW_SUFFIX = "studio-view/"; // the viewer's key, after viser's own prefix
const MAX_DESIGNS = 30;
const MAX_TABS = 8;
const MAX_LABEL = 80;
const RESTORE_MS = 30_000; // the viewer's tabs appear once its session is built
const POLL_MS = 100;

function storage() {
  try {
    return window.localStorage;
  } catch {
    return null; // storage switched off: nothing is kept
  }
}

function readJson(key) {
  const s = storage();
  try {
    return s ? JSON.parse(s.getItem(key) ?? "null") : null;
  } catch {
    return null; // corrupt: ignored
  }
}

function writeJson(key, value) {
  try {
    storage()?.setItem(key, JSON.stringify(value));
  } catch {
    /* full or off: the view is simply not kept */
  }
}

// Every record of a design: the tabs' and the viewer's (whatever prefix viser gives it).
function keysOf(designId) {
  const s = storage();
  if (!s) return [];
  const keys = [TABS_PREFIX + designId];
  for (let i = 0; i < s.length; i++) {
    const key = s.key(i);
    if (key && key.endsWith(VIEW_SUFFIX + designId)) keys.push(key);
  }
  return keys;
}

export function forgetDesign(designId) {
  const s = storage();
  if (!s) return;
  for (const key of keysOf(designId)) s.removeItem(key);
  const index = readJson(INDEX_KEY);
  if (Array.isArray(index)) writeJson(INDEX_KEY, index.filter((id) => id !== designId));
}

// This design opened now: first in the index; designs beyond MAX_DESIGNS lose their records.
export function rememberDesign(designId) {
  const index = readJson(INDEX_KEY);
  const ids = [designId, ...(Array.isArray(index) ? index : []).filter(
    (id) => typeof id === "string" && id !== designId,
  )];
  for (const id of ids.slice(MAX_DESIGNS)) forgetDesign(id);
  writeJson(INDEX_KEY, ids.slice(0, MAX_DESIGNS));
}

function storedTabs(designId) {
  const tabs = readJson(TABS_PREFIX + designId);
  if (!Array.isArray(tabs)) return [];
  return tabs.filter((t) => typeof t === "string" && t.length <= MAX_LABEL).slice(0, MAX_TABS);
}

const tabLabel = (tab) => tab.textContent.trim();
const selectedTabs = (doc) =>
  [...doc.querySelectorAll('[role="tab"][aria-selected="true"]')].map(tabLabel);

// viser's tabs switch on a press and release of the pointer (a bare click() does nothing):
// what a user's click sends, built in the frame's own window.
function press(tab) {
  const win = tab.ownerDocument.defaultView;
  const init = { bubbles: true, cancelable: true, view: win, button: 0, isPrimary: true, pointerId: 1, pointerType: "mouse" };
  tab.dispatchEvent(new win.PointerEvent("pointerdown", init));
  tab.dispatchEvent(new win.MouseEvent("mousedown", init));
  tab.dispatchEvent(new win.PointerEvent("pointerup", init));
  tab.dispatchEvent(new win.MouseEvent("mouseup", init));
  tab.dispatchEvent(new win.MouseEvent("click", init));
}

// Select the remembered tabs in the viewer's document once they exist; stop when all are
// selected, when the user picks a tab, or after RESTORE_MS.
function restoreTabs(doc, designId, state) {
  const wanted = storedTabs(designId);
  if (!wanted.length) return;
  const started = Date.now();
  const step = () => {
    if (state.userPicked || Date.now() - started > RESTORE_MS) return;
    const tabs = [...doc.querySelectorAll('[role="tab"]')];
    let done = true;
    for (const label of wanted) {
      const tab = tabs.find((t) => tabLabel(t) === label);
      if (!tab) done = false;
      else if (tab.getAttribute("aria-selected") !== "true") {
        press(tab);
        done = false; // selected on the next look
      }
    }
    if (!done) window.setTimeout(step, POLL_MS);
  };
  step();
}

// The user's tab choices (clicks, keys), written once the tab group has switched; the
// restore's own presses are not the user's (and write nothing).
function watchTabs(doc, designId, state) {
  const onTab = (event) => {
    const target = event.target;
    // (the frame's elements are not the page's Element: no instanceof across documents)
    const tab = typeof target?.closest === "function" ? target.closest('[role="tab"]') : null;
    if (!tab || !event.isTrusted) return;
    state.userPicked = true;
    window.setTimeout(() => writeJson(TABS_PREFIX + designId, selectedTabs(doc).slice(0, MAX_TABS)), 50);
  };
  doc.addEventListener("click", onTab, true);
  doc.addEventListener("keyup", onTab, true);
}

// Keep the tabs of the viewer in `frame` for `designId`, across reloads of the page and of
// the frame alone (a restored revision reloads only the frame).
export function keepViewState(frame, designId) {
  if (!frame || !designId) return;
  rememberDesign(designId);
  const attach = () => {
    let doc;
    try {
      doc = frame.contentDocument;
    } catch {
      return; // not same-origin: nothing to watch
    }
    if (!doc || doc.location.href === "about:blank") return;
    const state = { userPicked: false };
    watchTabs(doc, designId, state);
    restoreTabs(doc, designId, state);
  };
  frame.addEventListener("load", attach);
  if (frame.contentDocument?.readyState === "complete") attach();
}
