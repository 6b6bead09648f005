// Studio page header: download the design file and the 3D scene (GLB), fork the design, list
// revisions and restore one, open the Sweeps page on this design.
// Edits themselves autosave from the 3D viewer (its panel shows "Saved · revision N").
// The family's own panels load only for a design of that family: the positioning drives
// and robot exports ("Drives & export", drives.js) for a family whose vocabulary entry has
// drives (the tracked robot), nothing of it on a rolling quadruped.
import { $, api, el, embeddedVocabulary, showMessage } from "./common.js";
import { mountDrivesPanel } from "./drives.js";
import { keepViewState } from "./view_state.js";

const designId = document.body.dataset.designId;

function showError(message) {
  showMessage($("#studio-error"), message);
  if (message) $("#revisions").hidden = false;
}

export function reloadViewer() {
  // The viewer's session is rebuilt from the store on reconnect.
  const frame = $("#viewer");
  if (frame) frame.src = frame.src;
}

async function fork(button) {
  button.disabled = true;
  try {
    const copy = await api(`/api/designs/${encodeURIComponent(designId)}/fork`, { method: "POST" });
    window.location.assign(`/studio/${encodeURIComponent(copy.id)}`);
  } catch (err) {
    showError(`Could not fork the design: ${err.message}`);
    button.disabled = false;
  }
}

async function rename(button) {
  const current = $("#design-name").textContent;
  const name = window.prompt("New name of this design:", current);
  if (name === null || !name.trim() || name.trim() === current) return;
  button.disabled = true;
  try {
    // Rename on top of the latest saved revision; a concurrent save gets a 409 and one retry.
    for (let attempt = 0; ; attempt++) {
      const design = await api(`/api/designs/${encodeURIComponent(designId)}`);
      try {
        const saved = await api(`/api/designs/${encodeURIComponent(designId)}`, {
          method: "PUT",
          body: JSON.stringify({ revision: design.revision, name: name.trim() }),
        });
        $("#design-name").textContent = saved.name;
        document.title = `${saved.name} · Locomotion Studio`;
        reloadViewer(); // the viewer's session rebuilds from the renamed design
        break;
      } catch (err) {
        if (attempt > 0 || !err.message.startsWith("409")) throw err;
      }
    }
  } catch (err) {
    showError(`Could not rename the design: ${err.message}`);
  } finally {
    button.disabled = false;
  }
}

async function saveAs(button) {
  const name = window.prompt("Save a copy of this design as:", `${$("#design-name").textContent} (copy)`);
  if (name === null || !name.trim()) return;
  button.disabled = true;
  try {
    const copy = await api(`/api/designs/${encodeURIComponent(designId)}/fork`, {
      method: "POST",
      body: JSON.stringify({ name: name.trim() }),
    });
    window.location.assign(`/studio/${encodeURIComponent(copy.id)}`);
  } catch (err) {
    showError(`Could not save a copy: ${err.message}`);
    button.disabled = false;
  }
}

async function restore(revision, button) {
  button.disabled = true;
  try {
    const design = await api(
      `/api/designs/${encodeURIComponent(designId)}/revisions/${revision}/restore`,
      { method: "POST" },
    );
    $("#design-name").textContent = design.name;
    document.title = `${design.name} · Locomotion Studio`;
    reloadViewer();
    await loadRevisions();
    $("#revisions-status").textContent = `revision ${revision} restored as revision ${design.revision}`;
  } catch (err) {
    showError(`Could not restore revision ${revision}: ${err.message}`);
    button.disabled = false;
  }
}

const REVISION_PAGE = 50;

function revisionItem(r, current) {
  const item = el(
    "li",
    { "data-revision": String(r.revision) },
    el("span", { class: "rev" }, `r${r.revision}`),
    el("span", { class: "when" }, new Date(r.created).toLocaleString()),
    el("span", { class: "name" }, r.name),
    r.summary ? el("span", { class: "summary", title: r.summary }, r.summary) : null,
  );
  if (r.revision === current) {
    item.append(el("span", { class: "muted" }, "current"));
  } else {
    const button = el("button", { type: "button", class: "secondary" }, "Restore");
    button.addEventListener("click", () => restore(r.revision, button));
    item.append(button);
  }
  return item;
}

// The newest page first; "Older revisions" appends the next page (every kept one is reachable).
async function loadRevisions(offset = 0) {
  const list = $("#revisions-list");
  const status = $("#revisions-status");
  const older = $("#revisions-older");
  status.textContent = "loading…";
  older.disabled = true;
  try {
    const data = await api(
      `/api/designs/${encodeURIComponent(designId)}/revisions?limit=${REVISION_PAGE}&offset=${offset}`,
    );
    const items = data.items.map((r) => revisionItem(r, data.current));
    if (offset === 0) list.replaceChildren(...items);
    else list.append(...items);
    const shown = list.children.length;
    status.textContent = data.total > shown ? `latest ${shown} of ${data.total}` : "";
    older.hidden = shown >= data.total;
    older.disabled = false;
    older.onclick = () => loadRevisions(shown);
  } catch (err) {
    status.textContent = "";
    older.disabled = false;
    showError(`Could not load the revisions: ${err.message}`);
  }
}

// The tagline names the design's family, the scene download says what the GLB holds, and
// the family's panels are added (the page template is shared by all families; the server
// gives it the family and the vocabulary).
function setUpFamily() {
  const vocab = embeddedVocabulary();
  const family = vocab && vocab.families.find((f) => f.name === document.body.dataset.family);
  if (!family) throw new Error(`unknown family ${document.body.dataset.family}`);
  $("#tagline").textContent = family.title;
  $("#download-scene").title = `Download the 3D scene as a GLB file: ${family.scene}`;
  if (family.drives.length || family.export_formats.length) {
    mountDrivesPanel({ designId, vocab, family, nav: $("nav.design-actions"), reloadViewer });
  }
}

// A reload comes back to the same tab, camera, colour mode, result and playback time.
keepViewState($("#viewer"), designId);

try {
  setUpFamily();
} catch (err) {
  showError(`Could not set up the page for the design's family: ${err.message}`);
}

$("#fork").addEventListener("click", (e) => fork(e.currentTarget));
$("#rename").addEventListener("click", (e) => rename(e.currentTarget));
$("#save-as").addEventListener("click", (e) => saveAs(e.currentTarget));
$("#show-revisions").addEventListener("click", (e) => {
  const panel = $("#revisions");
  panel.hidden = !panel.hidden;
  e.currentTarget.setAttribute("aria-expanded", String(!panel.hidden));
  if (!panel.hidden) loadRevisions();
});
