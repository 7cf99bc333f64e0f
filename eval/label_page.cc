#include "eval/label_page.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/check.h"
#include "core/text.h"

namespace ironkit::eval {

void TopViewOptions::Check() const {
  IRONKIT_CHECK_OPTION(max_height > min_height, "TopViewOptions.max_height", max_height, "> min_height");
  IRONKIT_CHECK_OPTION(relief_gain > 0, "TopViewOptions.relief_gain", relief_gain, "> 0");
}

TopView MakeTopView(const Scan& scan, const ImageGrid& grid, const TopViewOptions& options) {
  options.Check();
  IRONKIT_CHECK(grid.cols > 0 && grid.rows > 0, "MakeTopView: empty grid ", grid.cols, "x", grid.rows);
  TopView view;
  view.height = cv::Mat(grid.rows, grid.cols, CV_32F, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  view.from_colors = scan.has_colors();
  cv::Mat color(grid.rows, grid.cols, CV_8UC3, cv::Scalar(0, 0, 0));
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const Eigen::Vector3d p = grid.board_from_scan * scan.points[i].cast<double>();
    if (p.z() < options.min_height || p.z() > options.max_height) continue;
    const Eigen::Vector2i px = grid.PixelOf(p.x(), p.y());
    if (!grid.Contains(px.x(), px.y())) continue;
    float& h = view.height.at<float>(px.y(), px.x());
    if (!std::isnan(h) && h >= p.z()) continue;
    h = static_cast<float>(p.z());
    if (view.from_colors) color.at<cv::Vec3b>(px.y(), px.x()) = cv::Vec3b(scan.colors[i][2], scan.colors[i][1], scan.colors[i][0]);
  }
  // Hill shading: light from the top left of the image, slope from central differences of the
  // height (empty neighbours replaced by the centre), the height itself as a faint base tone.
  view.relief = cv::Mat(grid.rows, grid.cols, CV_8UC3, cv::Scalar(0, 0, 0));
  const double span = options.max_height - options.min_height;
  auto at = [&](int c, int r, float fallback) {
    if (c < 0 || r < 0 || c >= grid.cols || r >= grid.rows) return fallback;
    const float v = view.height.at<float>(r, c);
    return std::isnan(v) ? fallback : v;
  };
  for (int r = 0; r < grid.rows; ++r) {
    for (int c = 0; c < grid.cols; ++c) {
      const float h = view.height.at<float>(r, c);
      if (std::isnan(h)) continue;
      ++view.filled_pixels;
      const double dx = (at(c + 1, r, h) - at(c - 1, r, h)) / (2 * grid.pixel_size);
      const double dy = (at(c, r + 1, h) - at(c, r - 1, h)) / (2 * grid.pixel_size);
      const double shade = std::clamp(0.5 - options.relief_gain * 0.01 * (dx + dy), 0.0, 1.0);
      const double tone = std::clamp((h - options.min_height) / span, 0.0, 1.0);
      const int v = static_cast<int>(std::lround(255 * std::clamp(0.15 + 0.7 * shade + 0.3 * tone, 0.0, 1.0)));
      const std::uint8_t g = static_cast<std::uint8_t>(std::min(255, v));
      view.relief.at<cv::Vec3b>(r, c) = cv::Vec3b(static_cast<std::uint8_t>(std::min(255, v + 10)), g, g);
    }
  }
  view.color = view.from_colors ? color : view.relief.clone();
  return view;
}

std::string LabelStartText(bool start_from_detection, const std::string& detector, bool overlay_shown) {
  return (start_from_detection ? "detection:" + detector : std::string("empty")) +
         (overlay_shown ? "; detection overlay shown" : "; detection overlay never shown");
}

std::string Base64File(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path, "cannot open");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t b0 = static_cast<std::uint8_t>(bytes[i]);
    const std::uint32_t b1 = i + 1 < bytes.size() ? static_cast<std::uint8_t>(bytes[i + 1]) : 0;
    const std::uint32_t b2 = i + 2 < bytes.size() ? static_cast<std::uint8_t>(bytes[i + 2]) : 0;
    const std::uint32_t n = (b0 << 16) | (b1 << 8) | b2;
    out += kAlphabet[(n >> 18) & 63];
    out += kAlphabet[(n >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(n >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[n & 63] : '=';
  }
  return out;
}

namespace {

// The page. @CONFIG@ is replaced by a JSON object (name, scan, detector, cols, rows,
// pixel_size, layers as data URIs). Everything is inline: no network, no external script.
constexpr const char* kPage = R"HTML(<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta http-equiv="Content-Security-Policy" content="default-src 'none'; img-src data: blob:; style-src 'unsafe-inline'; script-src 'unsafe-inline'">
<title>ironkit label</title>
<style>
  body { margin: 0; font: 13px system-ui, sans-serif; background: #202124; color: #e8eaed; }
  #bar { position: sticky; top: 0; z-index: 2; display: flex; flex-wrap: wrap; gap: 6px 14px; align-items: center;
         padding: 8px 10px; background: #2d2e31; border-bottom: 1px solid #444; }
  #bar .group { display: flex; gap: 4px; align-items: center; }
  button { background: #3c4043; color: #e8eaed; border: 1px solid #5f6368; border-radius: 4px; padding: 3px 9px; cursor: pointer; font: inherit; }
  button.on { background: #8ab4f8; color: #202124; border-color: #8ab4f8; }
  button#save { background: #81c995; color: #202124; border-color: #81c995; font-weight: 600; }
  #wrap { overflow: auto; height: calc(100vh - 96px); position: relative; }
  #view { image-rendering: pixelated; display: block; margin: 12px; cursor: none; touch-action: none; }
  #brush { position: absolute; border: 1.5px solid #fff; border-radius: 50%; pointer-events: none; box-shadow: 0 0 0 1px #000; display: none; }
  #status { padding: 4px 10px; color: #bdc1c6; background: #2d2e31; border-top: 1px solid #444; white-space: nowrap; overflow: hidden; }
  .key { color: #9aa0a6; font-size: 11px; }
</style>
</head>
<body>
<div id="bar">
  <div class="group"><button id="paint" class="on" title="P">Paint</button><button id="erase" title="E (or right button)">Erase</button></div>
  <div class="group">Brush <input id="size" type="range" min="1" max="40" value="4"> <span id="sizeval"></span> <span class="key">[ ]</span></div>
  <div class="group"><label><input id="overlay" type="checkbox" checked> Overlay <span class="key">O</span></label>
    <label><input id="detection" type="checkbox"> Detection <span class="key">D</span></label>
    <select id="layer"><option value="top">top view</option><option value="relief">relief</option></select></div>
  <div class="group">Zoom <button id="zoomout" title="-">&minus;</button><span id="zoomval"></span><button id="zoomin" title="+">+</button><button id="fit">fit</button></div>
  <div class="group"><button id="undo" title="Ctrl+Z">Undo</button><button id="reset" title="back to the starting mask">Reset</button><button id="clear">Clear</button></div>
  <div class="group"><button id="save" title="S">Save</button></div>
</div>
<div id="wrap"><canvas id="view"></canvas><div id="brush"></div></div>
<div id="status"></div>
<script>
"use strict";
const CONFIG = @CONFIG@;
const W = CONFIG.cols, H = CONFIG.rows;
const mask = new Uint8Array(W * H);       // the labels being painted: 0 or 255
const detection = new Uint8Array(W * H);  // the detector's region: 0 or 255
const layers = {};                        // name -> Uint8ClampedArray RGBA
const view = document.getElementById("view");
const ctx = view.getContext("2d");
view.width = W; view.height = H;
const frame = ctx.createImageData(W, H);
let zoom = 1, mode = "paint", brush = 4, drawing = false, last = null, undo = [], saves = 0;
let detectionShown = false;  // provenance: was the detection overlay ever switched on?
const start = new Uint8Array(W * H);      // the starting mask: empty (blind) or the detection
const $ = (id) => document.getElementById(id);

function loadImage(uri) {
  return new Promise((resolve, reject) => {
    const img = new Image();
    img.onload = () => {
      const c = document.createElement("canvas");
      c.width = W; c.height = H;
      const g = c.getContext("2d");
      g.drawImage(img, 0, 0, W, H);
      resolve(g.getImageData(0, 0, W, H).data);
    };
    img.onerror = () => reject(new Error("cannot decode an embedded layer"));
    img.src = uri;
  });
}

function compose() {
  const base = layers[$("layer").value], out = frame.data;
  const showMask = $("overlay").checked, showDet = $("detection").checked;
  if (showDet) detectionShown = true;
  for (let i = 0, p = 0; i < W * H; ++i, p += 4) {
    let r = base[p], g = base[p + 1], b = base[p + 2];
    if (showMask && mask[i]) { r = 0.45 * r + 0.55 * 255; g = 0.45 * g + 0.55 * 30; b = 0.45 * b + 0.55 * 60; }
    if (showDet && detection[i]) {
      const x = i % W, y = (i / W) | 0;
      const edge = x === 0 || y === 0 || x === W - 1 || y === H - 1 || !detection[i - 1] || !detection[i + 1] ||
                   !detection[i - W] || !detection[i + W];
      if (edge) { r = 0; g = 230; b = 255; }
    }
    out[p] = r; out[p + 1] = g; out[p + 2] = b; out[p + 3] = 255;
  }
  ctx.putImageData(frame, 0, 0);
  let n = 0;
  for (let i = 0; i < W * H; ++i) if (mask[i]) ++n;
  $("status").textContent = `${CONFIG.name}: ${W}x${H} px of ${(CONFIG.pixel_size * 1000).toFixed(1)} mm, ` +
      `${n} px labelled (${(n * CONFIG.pixel_size * CONFIG.pixel_size * 1e4).toFixed(1)} cm²), started ` +
      `${CONFIG.start_from_detection ? "from the detection" : "empty (blind)"}, detection overlay by ` +
      `${CONFIG.detector} ${showDet ? "on" : "off"}; save writes ${CONFIG.name}.labels.png (grid in ${CONFIG.name}.result.json). Scan: ${CONFIG.scan}`;
}

function setZoom(z) {
  zoom = Math.max(0.25, Math.min(32, z));
  view.style.width = (W * zoom) + "px"; view.style.height = (H * zoom) + "px";
  $("zoomval").textContent = " " + (zoom >= 1 ? zoom.toFixed(zoom % 1 ? 1 : 0) : zoom.toFixed(2)) + "x ";
  updateBrushSize();
}
function fit() {
  const w = $("wrap").clientWidth - 30, h = $("wrap").clientHeight - 30;
  setZoom(Math.max(1, Math.floor(Math.min(w / W, h / H))));
}
function updateBrushSize() {
  $("sizeval").textContent = `${brush} px (${(brush * CONFIG.pixel_size * 100).toFixed(1)} cm radius)`;
  const d = (2 * brush + 1) * zoom;
  $("brush").style.width = d + "px"; $("brush").style.height = d + "px";
}
function setMode(m) { mode = m; $("paint").classList.toggle("on", m === "paint"); $("erase").classList.toggle("on", m === "erase"); }
function pushUndo() { undo.push(mask.slice()); if (undo.length > 100) undo.shift(); }

function gridPos(ev) {
  const rect = view.getBoundingClientRect();
  return { x: (ev.clientX - rect.left) * W / rect.width - 0.5, y: (ev.clientY - rect.top) * H / rect.height - 0.5 };
}
function dab(cx, cy, value) {
  const r = brush, r2 = (r + 0.5) * (r + 0.5);
  const x0 = Math.max(0, Math.floor(cx - r)), x1 = Math.min(W - 1, Math.ceil(cx + r));
  const y0 = Math.max(0, Math.floor(cy - r)), y1 = Math.min(H - 1, Math.ceil(cy + r));
  for (let y = y0; y <= y1; ++y)
    for (let x = x0; x <= x1; ++x)
      if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r2) mask[y * W + x] = value;
}
function stroke(a, b, value) {
  const n = Math.max(1, Math.ceil(Math.hypot(b.x - a.x, b.y - a.y) * 2));
  for (let k = 0; k <= n; ++k) dab(a.x + (b.x - a.x) * k / n, a.y + (b.y - a.y) * k / n, value);
}
function moveBrush(ev) {
  const wrap = $("wrap").getBoundingClientRect(), d = (2 * brush + 1) * zoom;
  const el = $("brush");
  el.style.display = "block";
  el.style.left = (ev.clientX - wrap.left + $("wrap").scrollLeft - d / 2) + "px";
  el.style.top = (ev.clientY - wrap.top + $("wrap").scrollTop - d / 2) + "px";
}

// PNG writer: 8-bit greyscale, no filter, zlib stored blocks (what eval and perceive's mask.png use).
const CRC = (() => { const t = new Uint32Array(256); for (let n = 0; n < 256; ++n) { let c = n;
  for (let k = 0; k < 8; ++k) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1; t[n] = c >>> 0; } return t; })();
function crc32(bytes) { let c = 0xffffffff; for (const b of bytes) c = CRC[(c ^ b) & 255] ^ (c >>> 8); return (c ^ 0xffffffff) >>> 0; }
function startText() {
  return (CONFIG.start_from_detection ? "detection:" + CONFIG.detector : "empty") +
         (detectionShown ? "; detection overlay shown" : "; detection overlay never shown");
}
function encodePng(values, w, h, text) {
  const raw = new Uint8Array((w + 1) * h);
  for (let y = 0; y < h; ++y) { raw[y * (w + 1)] = 0; raw.set(values.subarray(y * w, (y + 1) * w), y * (w + 1) + 1); }
  const blocks = Math.max(1, Math.ceil(raw.length / 65535));
  const z = new Uint8Array(2 + raw.length + 5 * blocks + 4);
  let o = 0; z[o++] = 0x78; z[o++] = 0x01;
  for (let k = 0; k < blocks; ++k) {
    const part = raw.subarray(k * 65535, Math.min(raw.length, (k + 1) * 65535));
    z[o++] = k === blocks - 1 ? 1 : 0; z[o++] = part.length & 255; z[o++] = part.length >> 8;
    z[o++] = ~part.length & 255; z[o++] = (~part.length >> 8) & 255; z.set(part, o); o += part.length;
  }
  let a = 1, b = 0; for (const v of raw) { a = (a + v) % 65521; b = (b + a) % 65521; }
  z[o++] = b >> 8; z[o++] = b & 255; z[o++] = a >> 8; z[o++] = a & 255;
  const chunk = (type, data) => {
    const out = new Uint8Array(12 + data.length), dv = new DataView(out.buffer);
    dv.setUint32(0, data.length); for (let i = 0; i < 4; ++i) out[4 + i] = type.charCodeAt(i);
    out.set(data, 8); dv.setUint32(8 + data.length, crc32(out.subarray(4, 8 + data.length))); return out;
  };
  const ihdr = new Uint8Array(13), dv = new DataView(ihdr.buffer);
  dv.setUint32(0, w); dv.setUint32(4, h); ihdr[8] = 8; ihdr[9] = 0; ihdr[10] = 0; ihdr[11] = 0; ihdr[12] = 0;
  const parts = [new Uint8Array([137, 80, 78, 71, 13, 10, 26, 10]), chunk("IHDR", ihdr)];
  if (text) parts.push(chunk("tEXt", new TextEncoder().encode("ironkit:label-start\0" + text)));
  parts.push(chunk("IDAT", z.subarray(0, o)), chunk("IEND", new Uint8Array(0)));
  const png = new Uint8Array(parts.reduce((s, p) => s + p.length, 0));
  let q = 0; for (const p of parts) { png.set(p, q); q += p.length; }
  return png;
}
function save() {
  const blob = new Blob([encodePng(mask, W, H, startText())], { type: "image/png" });
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = CONFIG.name + ".labels.png";
  document.body.appendChild(a); a.click(); a.remove();
  ++saves;
  $("status").textContent = `saved ${a.download}: put it beside the scan with ${CONFIG.name}.result.json ` +
                            `(or run: ironkit label --import ${a.download} DIR)`;
}

view.addEventListener("contextmenu", (ev) => ev.preventDefault());
view.addEventListener("pointerdown", (ev) => {
  view.setPointerCapture(ev.pointerId);
  pushUndo(); last = gridPos(ev);
  drawing = (ev.button === 2 || mode === "erase") ? 0 : 255;  // the value painted; false = not drawing
  stroke(last, last, drawing); compose();
});
view.addEventListener("pointermove", (ev) => {
  moveBrush(ev);
  if (drawing === false) return;
  const p = gridPos(ev); stroke(last, p, drawing); last = p; compose();
});
const end = () => { drawing = false; last = null; };
view.addEventListener("pointerup", end);
view.addEventListener("pointercancel", end);
view.addEventListener("pointerleave", () => { $("brush").style.display = "none"; });
$("wrap").addEventListener("wheel", (ev) => { if (!ev.ctrlKey && !ev.altKey) return; ev.preventDefault(); setZoom(zoom * (ev.deltaY < 0 ? 1.25 : 0.8)); }, { passive: false });
$("paint").onclick = () => setMode("paint");
$("erase").onclick = () => setMode("erase");
$("size").oninput = () => { brush = +$("size").value; updateBrushSize(); };
$("overlay").onchange = compose; $("detection").onchange = compose; $("layer").onchange = compose;
$("zoomin").onclick = () => setZoom(zoom * 1.25); $("zoomout").onclick = () => setZoom(zoom * 0.8); $("fit").onclick = fit;
$("undo").onclick = () => { if (undo.length) { mask.set(undo.pop()); compose(); } };
$("reset").onclick = () => { pushUndo(); mask.set(start); compose(); };
$("clear").onclick = () => { pushUndo(); mask.fill(0); compose(); };
$("save").onclick = save;
document.addEventListener("keydown", (ev) => {
  if (ev.target.tagName === "INPUT" && ev.target.type === "range") return;
  const k = ev.key;
  if ((ev.ctrlKey || ev.metaKey) && k.toLowerCase() === "z") { ev.preventDefault(); $("undo").click(); }
  else if (ev.ctrlKey || ev.metaKey || ev.altKey) return;
  else if (k === "p" || k === "P") setMode("paint");
  else if (k === "e" || k === "E") setMode("erase");
  else if (k === "[") { $("size").value = brush = Math.max(1, brush - 1); updateBrushSize(); }
  else if (k === "]") { $("size").value = brush = Math.min(40, brush + 1); updateBrushSize(); }
  else if (k === "o" || k === "O") { $("overlay").checked = !$("overlay").checked; compose(); }
  else if (k === "d" || k === "D") { $("detection").checked = !$("detection").checked; compose(); }
  else if (k === "+" || k === "=") setZoom(zoom * 1.25);
  else if (k === "-") setZoom(zoom * 0.8);
  else if (k === "s" || k === "S") save();
});

// For tests and scripts: the state of the page.
window.ironkitLabel = { config: CONFIG, mask, detection, encodePng, save, startText, get zoom() { return zoom; },
                        get saves() { return saves; }, get detectionShown() { return detectionShown; }, ready: false };
Promise.all([loadImage(CONFIG.layers.top), loadImage(CONFIG.layers.relief), loadImage(CONFIG.layers.detection)])
  .then(([top, relief, det]) => {
    layers.top = top; layers.relief = relief;
    for (let i = 0; i < W * H; ++i) detection[i] = det[4 * i] > 127 ? 255 : 0;
    if (CONFIG.start_from_detection) start.set(detection);  // else blind: the mask starts empty
    mask.set(start);
    $("size").value = brush; updateBrushSize(); fit(); compose();
    window.ironkitLabel.ready = true;
  })
  .catch((e) => { $("status").textContent = "error: " + e.message; });
</script>
</body>
</html>
)HTML";

}  // namespace

std::string LabelPageHtml(const LabelPageInput& input) {
  nlohmann::json config = {{"name", EscapeInvalidUtf8(input.name)}, {"scan", EscapeInvalidUtf8(input.scan)},
                           {"detector", input.detector}, {"cols", input.cols}, {"rows", input.rows},
                           {"pixel_size", input.pixel_size}, {"start_from_detection", input.start_from_detection}};
  config["layers"] = {{"top", "data:image/png;base64," + Base64File(input.top_png)},
                      {"relief", "data:image/png;base64," + Base64File(input.relief_png)},
                      {"detection", "data:image/png;base64," + Base64File(input.detection_png)}};
  // "</" cannot close the script element from inside a JSON string.
  std::string json = config.dump();
  for (std::size_t at = json.find("</"); at != std::string::npos; at = json.find("</", at + 2)) json.replace(at, 2, "<\\/");
  std::string page = kPage;
  page.replace(page.find("@CONFIG@"), 8, json);
  return page;
}

}  // namespace ironkit::eval
