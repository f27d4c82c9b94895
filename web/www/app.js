// The page: two panes (SPH-i and textbook SPH) stepped by the WebAssembly module through its
// plain exports (web/src/ffi.rs), drawn on canvases, with live plots of the kinetic energy and,
// for the Taylor–Green vortex, of the error against the analytic solution.
//
// URL parameters fill the form (scene, filter, order, resolution, t_end, outputs); `run=test`
// runs both panes to the end at once and writes the numbers into #result (tests/page.rs).
"use strict";

const SCENES = { "taylor-green": 0, "double-shear-layer": 1, "dam-break": 2 };
const FILTERS = { "rational-9": 0, "wendland-c6": 1 };
const COLOURS = { sphi: "#1f77b4", textbook: "#d62728" };

let wasm = null;
let panes = null; // { sphi: Pane, textbook: Pane } while a configuration runs
let playing = false;

const $ = (id) => document.getElementById(id);

function text() {
  const [ptr, len] = [wasm.sphi_text(), wasm.sphi_text_len()];
  return new TextDecoder().decode(new Uint8Array(wasm.memory.buffer, ptr, len));
}

function showError(message) {
  $("error").textContent = message;
}

class Pane {
  constructor(name, handle, label) {
    this.name = name;
    this.handle = handle;
    this.label = label;
    this.seconds = 0;
    this.particleSteps = 0;
    this.history = []; // [t, kinetic energy, exact, l2]
    this.failure = null;
    this.record();
  }
  get done() {
    return wasm.sphi_done(this.handle) === 1;
  }
  // Steps for about `ms` milliseconds (at least one), timing them.
  run(ms) {
    const start = performance.now();
    const n = wasm.sphi_len(this.handle);
    while (!this.done && performance.now() - start < ms) {
      const taken = wasm.sphi_advance(this.handle, 1);
      if (taken < 0) {
        this.failure = text();
        break;
      }
      this.particleSteps += taken * n;
    }
    this.seconds += (performance.now() - start) / 1000;
    this.record();
  }
  record() {
    const h = this.handle;
    this.history.push([wasm.sphi_time(h), wasm.sphi_kinetic_energy(h),
      wasm.sphi_exact_kinetic_energy(h), wasm.sphi_l2_error(h)]);
  }
  summary() {
    return wasm.sphi_summary(this.handle) >= 0 ? text() : "";
  }
  stats() {
    const h = this.handle;
    const rate = this.seconds > 0 ? this.particleSteps / this.seconds : NaN;
    const [t, ke, exact, l2] = this.history[this.history.length - 1];
    let s = `t = ${t.toFixed(4)}, ${wasm.sphi_steps(h)} steps, ${wasm.sphi_len(h)} particles\n`;
    s += `kinetic energy ${ke.toExponential(6)}`;
    if (!Number.isNaN(exact)) s += ` (exact ${exact.toExponential(6)})`;
    if (!Number.isNaN(l2)) s += `\nL2 velocity error ${l2.toExponential(3)}`;
    s += Number.isFinite(rate)
      ? `\n${rate.toExponential(3)} particle-steps/s in this browser`
      : "\nparticle-steps/s: no time measured (a browser in virtual time)";
    s += `\nat the last output: ${this.summary()}`;
    if (this.failure) s += `\nSTOPPED: ${this.failure}`;
    return s;
  }
  // The particles in the domain's box, scaled to fit, coloured by speed over the scene's
  // velocity scale; wall particles grey.
  draw(canvas) {
    const h = this.handle;
    const n = wasm.sphi_len(h);
    const [x0, y0, x1, y1] = [0, 1, 2, 3].map((k) => wasm.sphi_bounds(h, k));
    const [scale, spacing] = [wasm.sphi_speed_scale(h), wasm.sphi_spacing(h)];
    // Every call first: one that allocates may grow the memory and detach older views.
    const [pxy, psp] = [wasm.sphi_positions(h), wasm.sphi_speeds(h)];
    const xy = new Float64Array(wasm.memory.buffer, pxy, 2 * n);
    const speed = new Float64Array(wasm.memory.buffer, psp, n);
    const ctx = canvas.getContext("2d");
    const w = canvas.width, hgt = canvas.height;
    ctx.fillStyle = "#fff";
    ctx.fillRect(0, 0, w, hgt);
    const px = Math.min(w / (x1 - x0), hgt / (y1 - y0));
    const size = Math.max(1.5, spacing * px);
    for (let i = 0; i < n; i++) {
      ctx.fillStyle = Number.isNaN(speed[i]) ? "#888" : colour(speed[i] / scale);
      const x = (xy[2 * i] - x0) * px, y = hgt - (xy[2 * i + 1] - y0) * px;
      ctx.fillRect(x - size / 2, y - size / 2, size, size);
    }
  }
}

// A perceptual ramp from dark blue (0) through green to yellow (1 and above).
function colour(v) {
  const s = Math.min(1, Math.max(0, v));
  const stops = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];
  const f = s * (stops.length - 1);
  const k = Math.min(stops.length - 2, Math.floor(f));
  const a = f - k;
  const c = stops[k].map((x, j) => Math.round(x + a * (stops[k + 1][j] - x)));
  return `rgb(${c[0]},${c[1]},${c[2]})`;
}

function plot(canvas, series, logarithmic) {
  const ctx = canvas.getContext("2d");
  const w = canvas.width, h = canvas.height, pad = 34;
  ctx.fillStyle = "#fff";
  ctx.fillRect(0, 0, w, h);
  const points = series.flatMap((s) => s.points).filter(([, y]) => Number.isFinite(y) && (!logarithmic || y > 0));
  if (points.length < 2) return;
  const tr = (y) => (logarithmic ? Math.log10(y) : y);
  const xs = points.map((p) => p[0]), ys = points.map((p) => tr(p[1]));
  const [x0, x1] = [Math.min(...xs), Math.max(...xs) || 1];
  let [y0, y1] = [Math.min(...ys), Math.max(...ys)];
  if (y1 - y0 < 1e-12) { y0 -= 0.5; y1 += 0.5; }
  const px = (x) => pad + (w - 2 * pad) * (x - x0) / (x1 - x0 || 1);
  const py = (y) => h - pad + (2 * pad - h) * (tr(y) - y0) / (y1 - y0);
  ctx.strokeStyle = "#999";
  ctx.strokeRect(pad, pad, w - 2 * pad, h - 2 * pad);
  ctx.fillStyle = "#555";
  ctx.font = "11px sans-serif";
  const label = (y) => (logarithmic ? `1e${y.toFixed(1)}` : y.toPrecision(3));
  ctx.fillText(label(y1), 2, pad + 4);
  ctx.fillText(label(y0), 2, h - pad);
  ctx.fillText(`t = ${x1.toFixed(2)}`, w - pad - 40, h - pad + 14);
  for (const s of series) {
    const pts = s.points.filter(([, y]) => Number.isFinite(y) && (!logarithmic || y > 0));
    if (pts.length < 2) continue;
    ctx.strokeStyle = s.colour;
    ctx.setLineDash(s.dashed ? [5, 4] : []);
    ctx.beginPath();
    pts.forEach(([x, y], i) => (i ? ctx.lineTo(px(x), py(y)) : ctx.moveTo(px(x), py(y))));
    ctx.stroke();
  }
  ctx.setLineDash([]);
}

function config() {
  return {
    scene: $("scene").value,
    filter: $("filter").value,
    order: Number($("order").value),
    resolution: Number($("resolution").value),
    t_end: Number($("t_end").value),
    outputs: Number(new URLSearchParams(location.search).get("outputs") || 20),
  };
}

// Builds both panes from the form; a refusal shows the library's message and runs nothing.
function reset() {
  for (const p of Object.values(panes || {})) wasm.sphi_drop(p.handle);
  panes = null;
  playing = false;
  $("play").textContent = "play";
  showError("");
  const c = config();
  const whole = (v) => Number.isInteger(v) && v >= 0 && v <= 0xffffffff;
  if (!whole(c.order) || !whole(c.resolution) || !whole(c.outputs)) {
    showError("order, resolution and outputs must be whole non-negative numbers");
    return false;
  }
  const make = (filter, order, baseline) =>
    wasm.sphi_new(SCENES[c.scene], FILTERS[filter], order, baseline, c.resolution, c.t_end, c.outputs);
  const sphi = make(c.filter, c.order, 0);
  if (sphi < 0) {
    showError(`SPH-i: ${text()}`);
    return false;
  }
  const textbook = make("wendland-c6", 0, 1);
  if (textbook < 0) {
    wasm.sphi_drop(sphi);
    showError(`textbook SPH: ${text()}`);
    return false;
  }
  panes = {
    sphi: new Pane("sphi", sphi, `SPH-i, ${c.filter}, n = ${c.order}`),
    textbook: new Pane("textbook", textbook, "textbook SPH, wendland-c6, n = 0"),
  };
  draw();
  return true;
}

function draw() {
  if (!panes) return;
  for (const p of Object.values(panes)) {
    $(`title-${p.name}`).textContent = p.label;
    p.draw($(`flow-${p.name}`));
    $(`stats-${p.name}`).textContent = p.stats();
  }
  const all = Object.values(panes);
  plot($("plot-energy"), all.flatMap((p) => [
    { colour: COLOURS[p.name], points: p.history.map((r) => [r[0], r[1]]) },
    { colour: "#444", dashed: true, points: p.history.map((r) => [r[0], r[2]]) },
  ]), false);
  plot($("plot-error"), all.map((p) => ({ colour: COLOURS[p.name], points: p.history.map((r) => [r[0], r[3]]) })), true);
}

function frame() {
  if (!playing || !panes) return;
  // About 12 ms of stepping per pane per frame, so the page stays responsive.
  for (const p of Object.values(panes)) if (!p.done && !p.failure) p.run(12);
  draw();
  if (Object.values(panes).every((p) => p.done || p.failure)) {
    playing = false;
    $("play").textContent = "play";
    return;
  }
  requestAnimationFrame(frame);
}

// Both panes to the end at once; the numbers into #result, one line per pane.
function runTest() {
  if (!panes) return;
  const lines = [];
  for (const p of Object.values(panes)) {
    // In slices of a few milliseconds, so that the plots get their points.
    while (!p.done && !p.failure) p.run(5);
    lines.push(`pane ${p.name} steps=${wasm.sphi_steps(p.handle)} time=${wasm.sphi_time(p.handle)} ` +
      `kinetic_energy=${wasm.sphi_kinetic_energy(p.handle)} rate=${p.particleSteps / p.seconds} ` +
      `summary=${p.summary()}${p.failure ? ` stopped=${p.failure}` : ""}`);
  }
  draw();
  $("result").textContent = lines.join("\n");
}

async function main() {
  const params = new URLSearchParams(location.search);
  for (const key of ["scene", "filter", "order", "resolution", "t_end"]) {
    if (params.has(key)) $(key).value = params.get(key);
  }
  try {
    const bytes = await (await fetch("sphi_web.wasm")).arrayBuffer();
    wasm = (await WebAssembly.instantiate(bytes, {})).instance.exports;
  } catch (e) {
    showError(`could not load sphi_web.wasm (build it with web/build.sh): ${e}`);
    $("result").textContent = "failed to load";
    return;
  }
  // A scene's own resolution and end time, the driver's defaults, when it is chosen.
  const defaults = () => {
    const k = SCENES[$("scene").value];
    $("resolution").value = wasm.sphi_scene_default(k, 0);
    $("t_end").value = Number(wasm.sphi_scene_default(k, 1).toPrecision(6));
  };
  $("scene").addEventListener("change", () => {
    defaults();
    reset();
  });
  if (!params.has("resolution") && !params.has("t_end")) defaults();
  $("form").addEventListener("submit", (ev) => {
    ev.preventDefault();
    reset();
  });
  $("play").addEventListener("click", () => {
    if (!panes && !reset()) return;
    playing = !playing;
    $("play").textContent = playing ? "pause" : "play";
    if (playing) requestAnimationFrame(frame);
  });
  const ok = reset();
  if (params.get("run") === "test") {
    if (ok) runTest();
    else $("result").textContent = `refused: ${$("error").textContent}`;
  }
}

main();
