#include "sketch/page.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace drape::sketch {

namespace {

// The page. @CONFIG@ is replaced by the JSON the script reads (scale, views
// with their pictures, the body); everything else is static.
constexpr const char* kPage = R"HTML(<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>drape sketch</title>
<style>
  body { font: 14px/1.4 system-ui, sans-serif; margin: 0; background: #f4f3ef; color: #222; }
  header { padding: 8px 14px 0; }
  h1 { font-size: 18px; margin: 0; }
  #toolbar { display: flex; flex-wrap: wrap; gap: 6px 14px; align-items: center; padding: 8px 14px;
             position: sticky; top: 0; background: #f4f3ef; border-bottom: 1px solid #ccc; z-index: 1; }
  #kinds { display: flex; flex-wrap: wrap; gap: 4px; border: 0; padding: 0; margin: 0; }
  #kinds label { white-space: nowrap; }
  #kinds label { border: 1px solid #999; border-radius: 4px; padding: 4px 8px; cursor: pointer; user-select: none;
                 background: #fff; }
  #kinds input { position: absolute; opacity: 0; pointer-events: none; }
  #kinds label:has(input:checked) { background: #222; color: #fff; border-color: #222; }
  #kinds .swatch { display: inline-block; width: 10px; height: 10px; border-radius: 5px; margin-right: 5px; }
  #kinds .done::after { content: " \2713"; }
  button { font: inherit; padding: 4px 10px; }
  #toolbar .group { display: flex; flex-wrap: wrap; gap: 6px 14px; align-items: center; }
  #hint { margin: 6px 14px; min-height: 1.4em; }
  main { display: flex; gap: 12px; padding: 0 14px 14px; align-items: flex-start; flex-wrap: wrap; }
  figure { margin: 0; }
  figcaption { color: #555; }
  canvas { touch-action: none; background: #fff; border: 1px solid #bbb; display: block;
           max-width: 100%; height: auto; cursor: crosshair; }
  canvas.moving { cursor: move; }
  #status { margin: 0 14px 14px; color: #444; }
</style>
</head>
<body>
<header>
  <h1>drape sketch</h1>
  <p id="about"></p>
</header>
<div id="toolbar" role="toolbar">
  <fieldset id="kinds" aria-label="What to draw"></fieldset>
  <button id="undo" title="Undo (Ctrl+Z)">Undo</button>
  <button id="clear">Clear</button>
  <button id="save">Save</button>
  <span class="group">
    <label>Picture <input type="file" id="picture" accept="image/*"></label>
    <label>Size <input type="range" id="pic-size" min="10" max="400" value="100"></label>
    <label>See-through <input type="range" id="pic-opacity" min="10" max="100" value="55"></label>
  </span>
</div>
<p id="hint"></p>
<main>
  <figure><canvas id="front" data-view="front"></canvas><figcaption>Front: the wearer's left is on the right.</figcaption></figure>
  <figure><canvas id="side" data-view="side"></canvas><figcaption>Side, seen from the wearer's left: the front is on the left.</figcaption></figure>
</main>
<p id="status"></p>
<script type="application/json" id="drape-config">@CONFIG@</script>
<script>
"use strict";
const cfg = JSON.parse(document.getElementById("drape-config").textContent);
const ppm = cfg.pixels_per_metre;
const KINDS = [
  { id: "width", label: "Width", view: "front", hint: "Width: along the garment's waistline in the front view, side to side." },
  { id: "depth", label: "Depth", view: "side", hint: "Depth: across the body's waist in the side view, back to front." },
  { id: "height", label: "Height", view: "front", hint: "Height: down the garment's left or right edge, from the waistline to the hem (on to the shoulder if it goes over it)." },
  { id: "first_bottom", label: "First bottom", view: "front", hint: "First bottom: along the garment's lower edge." },
  { id: "second_bottom", label: "Second bottom", view: "front", hint: "Second bottom (optional): along the other leg's lower edge, when the legs are wrapped separately." },
  { id: "picture", label: "Move picture", view: "front", hint: "Move picture: drag the picture so its waistline meets the dashed line; Size scales it (or the mouse wheel)." },
];
const state = { kind: "width", strokes: [], history: [], drawing: null, pic: null, drag: null };
const views = {};
for (const name of ["front", "side"]) {
  const c = document.getElementById(name), v = cfg.views[name];
  c.width = v.width; c.height = v.height;
  const bg = new Image();
  bg.onload = () => redraw();
  bg.src = v.image;
  views[name] = { name, canvas: c, ctx: c.getContext("2d"), v, bg };
}
document.getElementById("about").textContent =
  `Body: ${cfg.body_description}. Scale: 1 m = ${ppm} px; the floor is y = 0, the body's waist (dashed) is at ` +
  `${cfg.waist_height.toFixed(2)} m. Load a picture of the drape, move and size it over the body, then draw the strokes.`;

// Body coordinates (h = x on the front, z on the side; y up, metres) and canvas pixels.
function toBody(view, px, py) {
  const v = view.v;
  return [v.centre_h + (px - v.width / 2) / (v.sign * ppm), v.centre_y - (py - v.height / 2) / ppm];
}
function toPixel(view, p) {
  const v = view.v;
  return [v.width / 2 + v.sign * (p[0] - v.centre_h) * ppm, v.height / 2 - (p[1] - v.centre_y) * ppm];
}
function eventPixel(view, e) {
  const r = view.canvas.getBoundingClientRect();
  return [(e.clientX - r.left) * view.canvas.width / r.width, (e.clientY - r.top) * view.canvas.height / r.height];
}
function kindOf(id) { return KINDS.find(k => k.id === id); }

// Toolbar.
const kindsBox = document.getElementById("kinds");
for (const k of KINDS) {
  const label = document.createElement("label");
  label.id = "kind-" + k.id;
  const input = document.createElement("input");
  input.type = "radio"; input.name = "kind"; input.value = k.id; input.checked = k.id === state.kind;
  input.addEventListener("change", () => selectKind(k.id));
  const sw = document.createElement("span");
  sw.className = "swatch"; sw.style.background = cfg.colors[k.id] || "transparent";
  label.append(input, sw, document.createTextNode(k.label));
  kindsBox.append(label);
}
function selectKind(id) {
  state.kind = id;
  document.querySelector(`#kinds input[value="${id}"]`).checked = true;
  document.getElementById("hint").textContent = kindOf(id).hint;
  views.front.canvas.classList.toggle("moving", id === "picture");
}
function refreshToolbar() {
  for (const k of KINDS)
    document.getElementById("kind-" + k.id).classList.toggle("done", state.strokes.some(s => s.kind === k.id));
  const missing = ["width", "depth", "height", "first_bottom"].filter(id => !state.strokes.some(s => s.kind === id));
  document.getElementById("status").textContent = missing.length
    ? "Still to draw: " + missing.map(id => kindOf(id).label).join(", ") + "."
    : "All the strokes needed are drawn; Save writes them as strokes.json.";
}

// Drawing.
function redraw() {
  for (const view of Object.values(views)) {
    const { ctx, canvas } = view;
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    if (view.bg.complete) ctx.drawImage(view.bg, 0, 0);
    if (view.name === "front" && state.pic) {
      const p = state.pic;
      ctx.globalAlpha = p.opacity;
      ctx.drawImage(p.img, p.x, p.y, p.img.naturalWidth * p.scale, p.img.naturalHeight * p.scale);
      ctx.globalAlpha = 1;
    }
    const wy = toPixel(view, [0, cfg.waist_height])[1];
    ctx.save();
    ctx.setLineDash([6, 6]); ctx.strokeStyle = "#777"; ctx.lineWidth = 1;
    ctx.beginPath(); ctx.moveTo(0, wy); ctx.lineTo(canvas.width, wy); ctx.stroke();
    ctx.restore();
    ctx.fillStyle = "#555"; ctx.font = "12px system-ui, sans-serif"; ctx.fillText("waist", 4, wy - 4);
    const all = state.drawing ? state.strokes.concat([state.drawing]) : state.strokes;
    for (const s of all) {
      if (s.view !== view.name || !s.points.length) continue;
      ctx.strokeStyle = cfg.colors[s.kind]; ctx.lineWidth = 3; ctx.lineJoin = "round"; ctx.lineCap = "round";
      ctx.beginPath();
      s.points.forEach((p, i) => { const q = toPixel(view, p); i ? ctx.lineTo(q[0], q[1]) : ctx.moveTo(q[0], q[1]); });
      ctx.stroke();
    }
  }
}

function addStroke(stroke) {
  const replaced = state.strokes.find(s => s.kind === stroke.kind) || null;
  state.strokes = state.strokes.filter(s => s !== replaced).concat([stroke]);
  state.history.push({ type: "add", stroke, replaced });
  const next = ["width", "depth", "height", "first_bottom"].find(id => !state.strokes.some(s => s.kind === id));
  if (next) selectKind(next);
}
function undo() {
  const h = state.history.pop();
  if (!h) return;
  if (h.type === "add") {
    state.strokes = state.strokes.filter(s => s !== h.stroke);
    if (h.replaced) state.strokes.push(h.replaced);
  } else if (h.type === "clear") {
    state.strokes = h.strokes;
  }
  refreshToolbar(); redraw();
}

for (const view of Object.values(views)) {
  const c = view.canvas;
  c.addEventListener("pointerdown", e => {
    if (e.button !== undefined && e.button > 0) return;
    const px = eventPixel(view, e);
    if (state.kind === "picture") {
      if (view.name !== "front" || !state.pic) {
        document.getElementById("hint").textContent = "Load a picture first; it lies over the front view.";
        return;
      }
      state.drag = { id: e.pointerId, from: px, x: state.pic.x, y: state.pic.y };
    } else {
      const k = kindOf(state.kind);
      if (k.view !== view.name) {
        document.getElementById("hint").textContent = `The ${k.label.toLowerCase()} stroke is drawn on the ${k.view} view.`;
        return;
      }
      state.drawing = { kind: k.id, view: view.name, points: [toBody(view, px[0], px[1])], id: e.pointerId, last: px };
    }
    // Keep the pointer while it draws, even off the canvas (synthetic events have no capture).
    try { c.setPointerCapture(e.pointerId); } catch (_) {}
    e.preventDefault();
  });
  c.addEventListener("pointermove", e => {
    if (state.drag && state.drag.id === e.pointerId) {
      const px = eventPixel(view, e);
      state.pic.x = state.drag.x + px[0] - state.drag.from[0];
      state.pic.y = state.drag.y + px[1] - state.drag.from[1];
      redraw();
      return;
    }
    const d = state.drawing;
    if (!d || d.id !== e.pointerId) return;
    const events = e.getCoalescedEvents ? e.getCoalescedEvents() : [e];
    for (const ev of (events.length ? events : [e])) {
      const px = eventPixel(view, ev);
      if (Math.hypot(px[0] - d.last[0], px[1] - d.last[1]) < 1.5) continue;
      d.points.push(toBody(view, px[0], px[1]));
      d.last = px;
    }
    redraw();
  });
  const finish = e => {
    if (state.drag && state.drag.id === e.pointerId) { state.drag = null; return; }
    const d = state.drawing;
    if (!d || d.id !== e.pointerId) return;
    state.drawing = null;
    if (d.points.length < 2) {
      document.getElementById("hint").textContent = "A stroke is a line: press and drag to draw it.";
    } else {
      addStroke({ kind: d.kind, view: d.view, points: d.points });
    }
    refreshToolbar(); redraw();
  };
  c.addEventListener("pointerup", finish);
  c.addEventListener("pointercancel", finish);
}

// The reference picture.
function setSize(percent) {
  const p = state.pic;
  if (!p) return;
  const cx = p.x + p.img.naturalWidth * p.scale / 2, cy = p.y + p.img.naturalHeight * p.scale / 2;
  p.scale = p.fit * percent / 100;
  p.x = cx - p.img.naturalWidth * p.scale / 2; p.y = cy - p.img.naturalHeight * p.scale / 2;
  redraw();
}
document.getElementById("picture").addEventListener("change", e => {
  const file = e.target.files && e.target.files[0];
  if (!file) return;
  const reader = new FileReader();
  reader.onload = () => {
    const img = new Image();
    img.onload = () => {
      const front = views.front.v;
      const fit = 0.9 * Math.min(front.width / img.naturalWidth, front.height / img.naturalHeight);
      state.pic = { img, fit, scale: fit, opacity: document.getElementById("pic-opacity").value / 100,
                    x: (front.width - img.naturalWidth * fit) / 2, y: (front.height - img.naturalHeight * fit) / 2 };
      document.getElementById("pic-size").value = 100;
      selectKind("picture");
      redraw();
    };
    img.onerror = () => { document.getElementById("hint").textContent = "That file is not a picture this browser can show."; };
    img.src = reader.result;
  };
  reader.readAsDataURL(file);
});
document.getElementById("pic-size").addEventListener("input", e => setSize(Number(e.target.value)));
document.getElementById("pic-opacity").addEventListener("input", e => {
  if (state.pic) { state.pic.opacity = e.target.value / 100; redraw(); }
});
views.front.canvas.addEventListener("wheel", e => {
  if (state.kind !== "picture" || !state.pic) return;
  e.preventDefault();
  const s = document.getElementById("pic-size");
  s.value = Math.min(400, Math.max(10, Number(s.value) * (e.deltaY < 0 ? 1.05 : 1 / 1.05)));
  setSize(Number(s.value));
}, { passive: false });

// Undo, clear, save.
document.getElementById("undo").addEventListener("click", undo);
document.addEventListener("keydown", e => {
  if ((e.ctrlKey || e.metaKey) && e.key === "z") { e.preventDefault(); undo(); }
});
document.getElementById("clear").addEventListener("click", () => {
  if (!state.strokes.length) return;
  state.history.push({ type: "clear", strokes: state.strokes });
  state.strokes = [];
  selectKind("width"); refreshToolbar(); redraw();
});
document.getElementById("save").addEventListener("click", () => {
  const round = v => Math.round(v * 1e4) / 1e4;
  const doc = {
    format: "drape-sketch", version: 1, units: "m", body: cfg.body,
    page: { pixels_per_metre: ppm },
    strokes: state.strokes.map(s => ({ kind: s.kind, view: s.view, points: s.points.map(p => [round(p[0]), round(p[1])]) })),
  };
  const blob = new Blob([JSON.stringify(doc, null, 1) + "\n"], { type: "application/json" });
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = "strokes.json";
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 10000);
});
selectKind("width"); refreshToolbar(); redraw();
</script>
</body>
</html>
)HTML";

}  // namespace

std::string base64(const std::string& bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16 | static_cast<unsigned char>(bytes[i + 1]) << 8 |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i < bytes.size()) {
    unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

bool make_page(const BodyViews& views, const SketchBody& body, const SketchBodyRef& ref, std::string* html,
               std::string* error) {
  nlohmann::json cfg;
  cfg["format"] = "drape-sketch";
  cfg["version"] = 1;
  cfg["pixels_per_metre"] = views.pixels_per_metre;
  cfg["body"] = ref.file.empty() ? nlohmann::json{{"preset", ref.preset.empty() ? "default" : ref.preset}}
                                 : nlohmann::json{{"file", ref.file}};
  cfg["body_description"] = body.description;
  cfg["waist_height"] = body.waist_height;
  for (View v : {View::Front, View::Side}) {
    const BodyView& bv = views.of(v);
    std::string png;
    if (!runtime::png_bytes(bv.image, &png, error)) return false;
    cfg["views"][std::string(view_name(v))] = {
        {"width", bv.image.width}, {"height", bv.image.height}, {"centre_h", bv.centre_h},
        {"centre_y", bv.centre_y}, {"sign", bv.sign},           {"image", "data:image/png;base64," + base64(png)}};
  }
  for (StrokeKind k :
       {StrokeKind::Width, StrokeKind::Depth, StrokeKind::Height, StrokeKind::FirstBottom, StrokeKind::SecondBottom})
    cfg["colors"][std::string(kind_name(k))] = std::string(kind_color(k));
  // "</" cannot close the script element from inside the JSON.
  std::string config = cfg.dump();
  for (size_t p = 0; (p = config.find("</", p)) != std::string::npos; p += 3) config.replace(p, 2, "<\\/");
  std::string page = kPage;
  page.replace(page.find("@CONFIG@"), 8, config);
  *html = std::move(page);
  return true;
}

}  // namespace drape::sketch
