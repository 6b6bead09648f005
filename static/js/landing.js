// Landing page: presets of the tracked robot and of the rolling quadrupeds, "Open in studio",
// the list of stored designs (open, download, delete with a confirmation and an undo), and the
// import of a design file.
// Families, their titles and presets: the vocabulary (GET /api/vocabulary).
import { $, api, el, showMessage, vocabulary } from "./common.js";
import { forgetDesign } from "./view_state.js";

const showError = (message) => showMessage($("#error"), message);

// The page's card of each robot (a family's design field): its preset list and name input.
const CARDS = {
  tracked: { presets: "#presets", name: "#design-name" },
  rolling: { presets: "#rolling-presets", name: "#rolling-design-name" },
};
// family name → its vocabulary entry (title, robot field), for a new design's default name
const families = {};
async function openInStudio(preset, button, family) {
  showError("");
  button.disabled = true;
  const typed = $(CARDS[families[family].robot_field].name).value.trim();
  // no name typed: the server names it after the preset, unique among the designs
  const body = typed ? { name: typed, family, preset } : { family, preset };
  try {
    const design = await api("/api/designs", { method: "POST", body: JSON.stringify(body) });
    window.location.assign(`/studio/${encodeURIComponent(design.id)}`);
  } catch (err) {
    showError(`Could not create the design: ${err.message}`);
    button.disabled = false;
  }
}

function presetItem(preset, family) {
  const button = el("button", { type: "button", "data-preset": preset.name }, "Open in studio");
  button.addEventListener("click", () => openInStudio(preset.name, button, family));
  return el(
    "li",
    { class: "preset", "data-preset": preset.name, "data-family": family },
    el("div", { class: "preset-head" }, el("span", { class: "preset-name" }, preset.name), button),
    el("p", {}, preset.description || ""),
  );
}

// The presets of each family, in the card of its robot (the tracked robot, the rolling
// quadrupeds); the family filter offers the vocabulary's families.
async function loadPresets() {
  const lists = Object.values(CARDS).map((card) => $(card.presets));
  try {
    const vocab = await vocabulary();
    for (const f of vocab.families) families[f.name] = f;
    $("#design-family").append(...vocab.families.map((f) => el("option", { value: f.name, title: f.title }, f.name)));
    const items = (family) => family.presets.map((preset) => presetItem(preset, family.name));
    for (const [field, card] of Object.entries(CARDS)) {
      $(card.presets).replaceChildren(...vocab.families.filter((f) => f.robot_field === field).flatMap(items));
    }
  } catch (err) {
    for (const list of lists) list.replaceChildren(el("li", { class: "error" }, `Could not load the presets: ${err.message}`));
  }
}

const PAGE_SIZE = 50;
const listing = { offset: 0, query: "", family: "" };
let listingRequest = 0; // only the newest answer is shown (typing sends several)

function designRow(d) {
  return el(
    "tr",
    { "data-design-id": d.id },
    el("td", {}, d.name),
    el("td", {}, d.family),
    el("td", {}, (d.tracked && d.tracked.preset) || ""),
    el("td", {}, String(d.revision)),
    el("td", {}, new Date(d.updated).toLocaleString()),
    el(
      "td",
      {},
      el("a", { class: "button secondary", href: `/studio/${encodeURIComponent(d.id)}` }, "Open"),
      el(
        "a",
        { class: "button secondary", href: `/api/designs/${encodeURIComponent(d.id)}/export`, download: "" },
        "Download",
      ),
      el("button", { type: "button", class: "button secondary danger", "data-action": "delete", onclick: () => deleteDesign(d) }, "Delete"),
    ),
  );
}

// Delete after a confirmation; the status line offers an undo (the server keeps deleted
// designs with their revisions: POST /api/designs/{id}/undelete brings one back as it was).
async function deleteDesign(d) {
  if (!window.confirm(`Delete “${d.name}”? You can undo it from this page.`)) return;
  try {
    await api(`/api/designs/${encodeURIComponent(d.id)}`, { method: "DELETE" });
  } catch (err) {
    showDeleted(`Could not delete “${d.name}”: ${err.message}`, null);
    return;
  }
  forgetDesign(d.id); // its studio view state (camera, tab, results) goes with it
  showDeleted(`Deleted “${d.name}”.`, d);
  await Promise.all([loadDesigns(), loadDeleted()]);
}

async function undoDelete(d) {
  try {
    await api(`/api/designs/${encodeURIComponent(d.id)}/undelete`, { method: "POST" });
    showDeleted(`Restored “${d.name}”.`, null);
  } catch (err) {
    showDeleted(`Could not restore “${d.name}”: ${err.message}`, null);
  }
  await Promise.all([loadDesigns(), loadDeleted()]);
}

// The most recently deleted designs, each with a Restore (the server keeps them with their
// revisions), so a delete can be undone after the page was left too.
const DELETED_SHOWN = 20;
async function loadDeleted() {
  const box = $("#deleted-designs");
  try {
    const data = await api(`/api/designs/deleted?limit=${DELETED_SHOWN}`);
    for (const d of data.items) forgetDesign(d.id); // deleted elsewhere too: their views go
    const items = data.items.map((d) =>
      el(
        "li",
        { "data-design-id": d.id },
        el("span", {}, `${d.name} · ${d.family} · deleted ${new Date(d.deleted).toLocaleString()}`),
        el("button", { type: "button", class: "button secondary", onclick: () => undoDelete(d) }, "Restore"),
      ),
    );
    $("#deleted-list").replaceChildren(...items);
    box.hidden = !items.length;
  } catch {
    box.hidden = true; // the list of designs shows the store's errors
  }
}

function showDeleted(message, undoable) {
  const box = $("#delete-status");
  const undo = undoable
    ? el("button", { type: "button", class: "secondary", id: "undo-delete", onclick: () => undoDelete(undoable) }, "Undo")
    : null;
  box.replaceChildren(...[el("span", {}, message), undo].filter(Boolean));
  box.hidden = false;
}

async function loadDesigns() {
  const status = $("#designs-status");
  const table = $("#designs");
  const pager = $("#designs-pager");
  const params = new URLSearchParams({ offset: String(listing.offset), limit: String(PAGE_SIZE) });
  if (listing.query) params.set("q", listing.query);
  if (listing.family) params.set("family", listing.family);
  const request = ++listingRequest;
  try {
    const data = await api(`/api/designs?${params}`);
    if (request !== listingRequest) return;
    status.className = "muted";
    const filtered = Boolean(listing.query || listing.family);
    if (!data.items.length && listing.offset > 0 && data.total > 0) {
      // the page emptied (designs deleted elsewhere): show the last one that has designs
      listing.offset = Math.max(0, (Math.ceil(data.total / PAGE_SIZE) - 1) * PAGE_SIZE);
      return loadDesigns();
    }
    if (!data.items.length) {
      status.textContent = filtered
        ? "No design matches."
        : "No designs yet: open a preset in the studio to create one.";
      status.hidden = false;
      table.hidden = true;
      pager.hidden = true;
      return;
    }
    const first = data.offset + 1;
    const last = data.offset + data.items.length;
    status.textContent = data.total > data.items.length ? `Designs ${first}–${last} of ${data.total}.` : "";
    status.hidden = !status.textContent;
    table.tBodies[0].replaceChildren(...data.items.map(designRow));
    table.dataset.query = listing.query; // which search the rows answer (tests wait on it)
    table.hidden = false;
    pager.hidden = data.total <= PAGE_SIZE;
    $("#designs-prev").disabled = data.offset === 0;
    $("#designs-next").disabled = last >= data.total;
    $("#designs-page").textContent = `page ${Math.floor(data.offset / PAGE_SIZE) + 1} of ${Math.ceil(data.total / PAGE_SIZE)}`;
  } catch (err) {
    if (request !== listingRequest) return;
    status.textContent = `Could not load the designs: ${err.message}`;
    status.className = "error";
    status.hidden = false;
  }
}

function filterDesigns() {
  listing.query = $("#design-search").value.trim();
  listing.family = $("#design-family").value;
  listing.offset = 0;
  loadDesigns();
}

$("#design-filter").addEventListener("submit", (e) => e.preventDefault());
$("#design-search").addEventListener("input", filterDesigns);
$("#design-family").addEventListener("change", filterDesigns);
$("#designs-prev").addEventListener("click", () => {
  listing.offset = Math.max(0, listing.offset - PAGE_SIZE);
  loadDesigns();
});
$("#designs-next").addEventListener("click", () => {
  listing.offset += PAGE_SIZE;
  loadDesigns();
});

function showImport(message, ok) {
  const box = $("#import-status");
  box.className = ok ? "ok" : "error";
  showMessage(box, message);
}

async function importFile(input) {
  const file = input.files && input.files[0];
  if (!file) return;
  showImport(`Importing ${file.name}…`, true);
  try {
    const text = await file.text();
    const design = await api("/api/designs/import", { method: "POST", body: text });
    showImport(`Imported “${design.name}” as a new design.`, true);
    listing.offset = 0; // the newest design is on the first page
    await loadDesigns();
  } catch (err) {
    showImport(`Could not import ${file.name}: ${err.message}`, false);
  } finally {
    input.value = "";
  }
}

$("#import-file").addEventListener("change", (e) => importFile(e.currentTarget));
loadPresets();
loadDesigns();
loadDeleted();
