// The playground page: the config is the one state; the form, the JSON text and the drawing all
// show it. Every edit goes to /api/validate and /api/render; Run opens an SSE stream.
"use strict";

const $ = (id) => document.getElementById(id);
let config = {};          // what the user set (merged over the paper's defaults by the server)
let view = null;          // where the drawing puts the data rectangle (from /api/validate)
let examples = [];
let drawingWall = null;   // the polyline being clicked, while "draw a wall" is on
let run = null;           // the live run: {id, source, start, times, ...}
let lastSummary = null;
let editSeq = 0;
let editStarted = 0;
// What a measurement (or a test) reads: the last redraw's latency and the frames received.
window.playground = { redrawMs: [], frames: 0, framesDrawn: 0 };
window.playgroundView = () => view;

function getPath(obj, key) {
  return key.split(".").reduce((o, k) => (o == null ? undefined : o[k]), obj);
}

function setPath(obj, key, value) {
  const parts = key.split(".");
  let o = obj;
  for (const k of parts.slice(0, -1)) {
    if (typeof o[k] !== "object" || o[k] === null) o[k] = {};
    o = o[k];
  }
  o[parts[parts.length - 1]] = value;
}

function fields() {
  return Array.from(document.querySelectorAll("[data-key]"));
}

// The form shows `scenario` (the merged one when known), except the field being typed in.
function fillForm(scenario) {
  for (const el of fields()) {
    if (el === document.activeElement) continue;
    const v = getPath(scenario, el.dataset.key);
    el.value = v == null ? "" : v;
  }
  showKindRows();
}

function showKindRows() {
  const kind = $("kind").value;
  for (const row of document.querySelectorAll("[data-kinds]")) {
    row.classList.toggle("hidden", !row.dataset.kinds.split(" ").includes(kind));
  }
}

function writeJson() {
  $("json").value = JSON.stringify(config, null, 2);
  $("json").classList.remove("invalid");
  $("json-err").textContent = "";
}

function clearErrors() {
  for (const e of document.querySelectorAll(".err")) e.textContent = "";
  for (const e of document.querySelectorAll(".invalid")) e.classList.remove("invalid");
}

// The server's message names the key (`barrier.aperture`) or the primitive (`barrier.extra[0]`):
// it is shown next to that field, else above the drawing.
function showError(message) {
  clearErrors();
  const m = /`([^`]+)`/.exec(message);
  const key = m ? m[1] : "";
  const el = fields().find((f) => f.dataset.key === key);
  if (el) {
    el.classList.add("invalid");
    el.parentElement.querySelector(".err").textContent = message;
  } else if (key.startsWith("barrier.extra") || key.startsWith("barrier.outlets")) {
    $("walls-err").textContent = message;
  } else {
    $("global-err").textContent = message;
  }
}

function edited() {
  editStarted = performance.now();
  const seq = ++editSeq;
  setTimeout(() => refresh(seq), 120);
}

async function post(url, body) {
  return fetch(url, { method: "POST", headers: { "Content-Type": "application/json" }, body });
}

// Validates, then draws; a newer edit makes an older answer moot.
async function refresh(seq) {
  if (seq !== editSeq) return;
  const body = JSON.stringify(config);
  const v = await post("/api/validate", body);
  if (seq !== editSeq) return;
  const answer = await v.json();
  if (!v.ok) {
    showError(answer.error);
    return;
  }
  clearErrors();
  view = answer.view;
  fillForm(answer.scenario);
  const r = await post("/api/render", body);
  if (seq !== editSeq) return;
  if (!r.ok) {
    showError((await r.json()).error);
    return;
  }
  const url = URL.createObjectURL(await r.blob());
  const img = $("drawing");
  img.onload = () => {
    URL.revokeObjectURL(url);
    const ms = performance.now() - editStarted;
    window.playground.redrawMs.push(ms);
    $("redraw").textContent = `redrawn ${ms.toFixed(0)} ms after the edit`;
  };
  img.src = url;
}

function onField(el) {
  const key = el.dataset.key;
  let value = el.value;
  if (el.type === "number") {
    if (value === "") {
      return;
    }
    value = Number(value);
  }
  setPath(config, key, value);
  if (key === "barrier.kind") showKindRows();
  writeJson();
  edited();
}

function onJson() {
  try {
    const parsed = JSON.parse($("json").value);
    if (typeof parsed !== "object" || parsed === null || Array.isArray(parsed)) {
      throw new Error("the config must be a JSON object");
    }
    config = parsed;
    $("json").classList.remove("invalid");
    $("json-err").textContent = "";
    edited();
  } catch (e) {
    $("json").classList.add("invalid");
    $("json-err").textContent = "JSON: " + e.message;
  }
}

function loadExample(name) {
  const ex = examples.find((e) => e.name === name);
  if (!ex) return;
  config = JSON.parse(JSON.stringify(ex.config));
  drawingWall = null;
  setDrawing(false);
  writeJson();
  edited();
}

// Clicks on the drawing add points to the wall being drawn, in d, snapped to 0.25 d.
function onDrawingClick(ev) {
  if (!drawingWall || !view) return;
  const img = $("drawing");
  const px = (ev.offsetX * img.naturalWidth) / img.clientWidth;
  const py = (ev.offsetY * img.naturalHeight) / img.clientHeight;
  const x = view.lo[0] + ((px - view.left) / view.width) * (view.hi[0] - view.lo[0]);
  const y = view.hi[1] - ((py - view.top) / view.height) * (view.hi[1] - view.lo[1]);
  const snap = (u) => Math.round(u * 4) / 4;
  drawingWall.points.push([snap(x), snap(y)]);
  if (drawingWall.points.length === 2) {
    const barrier = config.barrier || (config.barrier = {});
    barrier.extra = barrier.extra || [];
    barrier.extra.push(drawingWall);
  }
  $("draw-hint").textContent = `wall "${drawingWall.name}": ${drawingWall.points.length} point(s), last (${snap(x)} d, ${snap(y)} d)`;
  if (drawingWall.points.length >= 2) {
    writeJson();
    edited();
  }
}

function setDrawing(on) {
  $("draw-wall").classList.toggle("on", on);
  $("draw-wall").textContent = on ? "finish wall" : "draw a wall";
  $("drawing").classList.toggle("drawing-walls", on);
}

function toggleWall() {
  if (drawingWall) {
    drawingWall = null;
    setDrawing(false);
    return;
  }
  const n = ((config.barrier || {}).extra || []).length + 1;
  drawingWall = { type: "polyline", name: `wall ${n}`, points: [] };
  setDrawing(true);
}

function undoWall() {
  const extra = (config.barrier || {}).extra;
  if (!extra || extra.length === 0) return;
  extra.pop();
  drawingWall = null;
  setDrawing(false);
  writeJson();
  edited();
}

function download(name, value) {
  const blob = new Blob([JSON.stringify(value, null, 2) + "\n"], { type: "application/json" });
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = name;
  a.click();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

// ---- the live run ----

function fmt(x, digits) {
  return x == null ? "–" : Number(x).toFixed(digits);
}

async function startRun() {
  if (run) return;
  const r = await post("/api/runs", JSON.stringify({ engine: $("engine").value, config }));
  const answer = await r.json();
  if (!r.ok) {
    showError(answer.error);
    $("state").textContent = `refused (HTTP ${r.status})`;
    return;
  }
  run = { id: answer.id, start: null, times: [], done: false, arrivals: [] };
  lastSummary = null;
  $("download-summary").disabled = true;
  $("run").disabled = true;
  $("stop").disabled = false;
  $("state").textContent = `run ${answer.id}: starting`;
  const source = new EventSource(answer.events);
  run.source = source;
  source.addEventListener("start", (e) => {
    run.start = JSON.parse(e.data);
    drawFrame(null);
    drawPlot();
  });
  source.addEventListener("status", (e) => {
    const s = JSON.parse(e.data);
    const what = s.phase === "settling"
      ? `settling, t = ${fmt(s.t, 1)} sqrt(d/g)`
      : `the pack of an earlier run (settled in ${fmt(s.t, 1)} sqrt(d/g))`;
    $("state").textContent = `run ${run.id} (${run.start.engine}): ${what}`;
  });
  source.addEventListener("frame", (e) => onFrame(JSON.parse(e.data)));
  source.addEventListener("summary", (e) => {
    lastSummary = JSON.parse(e.data);
    $("q").textContent = `${fmt(lastSummary.flow_rate, 3)} ± ${fmt(lastSummary.flow_rate_err, 3)}`;
    $("p").textContent = fmt(lastSummary.p_belt_velocity, 3);
    $("download-summary").disabled = false;
    endRun(`finished (${lastSummary.stop}): Q = ${fmt(lastSummary.flow_rate, 3)} ± ${fmt(lastSummary.flow_rate_err, 3)} disks / sqrt(d/g)`);
  });
  source.addEventListener("run_error", (e) => {
    const m = JSON.parse(e.data).error;
    $("global-err").textContent = m;
    endRun("stopped: " + m);
  });
  source.onerror = () => {
    if (run && !run.done) endRun("the connection to the server was lost");
  };
}

function endRun(state) {
  if (!run) return;
  run.done = true;
  run.source.close();
  $("state").textContent = `run ${run.id}: ${state}`;
  $("run").disabled = false;
  $("stop").disabled = true;
  run = null;
}

async function stopRun() {
  if (!run) return;
  await fetch(`/api/runs/${run.id}`, { method: "DELETE" });
}

function onFrame(f) {
  window.playground.frames += 1;
  const now = performance.now();
  run.arrivals.push(now);
  while (run.arrivals.length && now - run.arrivals[0] > 1000) run.arrivals.shift();
  for (const t of f.new_crossings) run.times.push(t);
  $("t").textContent = fmt(f.t, 2);
  $("crossings").textContent = f.crossings;
  $("pile").textContent = f.pile;
  $("q").textContent = f.q == null ? (f.window || "–") : `${fmt(f.q, 3)} ± ${fmt(f.q_err, 3)}`;
  $("p").textContent = fmt(f.p, 3);
  $("fps").textContent = `${run.arrivals.length}` + (f.dropped ? ` (${f.dropped} dropped by the server)` : "");
  $("state").textContent = `run ${run.id} (${run.start.engine}): discharging`;
  drawFrame(f);
  drawPlot();
}

// The discharge: walls from the start event, disks coloured by speed relative to the belt.
function drawFrame(f) {
  const s = run.start;
  const cv = $("discharge");
  const ctx = cv.getContext("2d");
  const w = s.hi[0] - s.lo[0], h = s.hi[1] - s.lo[1];
  const k = Math.min((cv.width - 10) / w, (cv.height - 24) / h);
  const X = (x) => 5 + (x - s.lo[0]) * k;
  const Y = (y) => 19 + (s.hi[1] - y) * k;
  ctx.fillStyle = "#fff";
  ctx.fillRect(0, 0, cv.width, cv.height);
  if (f) {
    for (let i = 0; i < f.x.length; i++) {
      ctx.beginPath();
      ctx.arc(X(f.x[i]), Y(f.y[i]), Math.max((f.r ? f.r[i] : s.disk_radius) * k, 1), 0, 2 * Math.PI);
      ctx.fillStyle = s.palette[f.level[i]];
      ctx.fill();
    }
    window.playground.framesDrawn += 1;
  }
  s.walls.forEach((wall, i) => {
    ctx.beginPath();
    wall.forEach(([x, y], j) => (j ? ctx.lineTo(X(x), Y(y)) : ctx.moveTo(X(x), Y(y))));
    if (s.solid[i]) {
      ctx.fillStyle = "#969696";
      ctx.fill();
    }
    ctx.strokeStyle = "#1e1e1e";
    ctx.lineWidth = 2;
    ctx.stroke();
  });
  ctx.strokeStyle = "#c81e1e";
  ctx.lineWidth = 3;
  for (const [a, b] of s.outlets) {
    ctx.beginPath();
    ctx.moveTo(X(a[0]), Y(a[1]));
    ctx.lineTo(X(b[0]), Y(b[1]));
    ctx.stroke();
  }
  ctx.fillStyle = "#000";
  ctx.font = "12px sans-serif";
  const t = f ? `t = ${fmt(f.t, 1)} sqrt(d/g), ${f.x.length} disks` : "settling…";
  ctx.fillText(`${s.engine}, v = ${s.belt_velocity} sqrt(d g), ${t}`, 5, 13);
  // Scale bar: 5 d.
  ctx.fillRect(X(s.lo[0] + 0.5), Y(s.lo[1] + 0.6), 5 * k, 3);
  ctx.fillText("5 d", X(s.lo[0] + 0.5) + 5 * k + 4, Y(s.lo[1] + 0.6) + 4);
}

// Cumulative crossings against time, axes in disks and sqrt(d/g).
function drawPlot() {
  const cv = $("plot");
  const ctx = cv.getContext("2d");
  const L = 50, R = 10, T = 10, B = 34;
  const pw = cv.width - L - R, ph = cv.height - T - B;
  const times = run ? run.times : [];
  const tmax = Math.max(1, times.length ? times[times.length - 1] * 1.1 : 1);
  const nmax = Math.max(10, times.length * 1.1);
  ctx.fillStyle = "#fff";
  ctx.fillRect(0, 0, cv.width, cv.height);
  ctx.strokeStyle = "#000";
  ctx.lineWidth = 1;
  ctx.strokeRect(L, T, pw, ph);
  ctx.fillStyle = "#000";
  ctx.font = "11px sans-serif";
  for (let i = 0; i <= 4; i++) {
    const tv = (tmax * i) / 4, nv = (nmax * i) / 4;
    ctx.fillText(tv.toFixed(tmax < 10 ? 1 : 0), L + (pw * i) / 4 - 8, T + ph + 13);
    ctx.fillText(nv.toFixed(0), L - 30, T + ph - (ph * i) / 4 + 4);
  }
  ctx.fillText("t since the aperture opened [sqrt(d/g)]", L + pw / 2 - 95, cv.height - 4);
  ctx.save();
  ctx.translate(12, T + ph / 2 + 50);
  ctx.rotate(-Math.PI / 2);
  ctx.fillText("crossings [disks]", 0, 0);
  ctx.restore();
  ctx.strokeStyle = "#285ad2";
  ctx.lineWidth = 2;
  ctx.beginPath();
  ctx.moveTo(L, T + ph);
  times.forEach((t, i) => ctx.lineTo(L + (t / tmax) * pw, T + ph - ((i + 1) / nmax) * ph));
  ctx.stroke();
}

// ---- start ----

async function init() {
  for (const el of fields()) {
    el.addEventListener("input", () => onField(el));
  }
  $("json").addEventListener("input", onJson);
  $("example").addEventListener("change", (e) => loadExample(e.target.value));
  $("drawing").addEventListener("click", onDrawingClick);
  $("draw-wall").addEventListener("click", toggleWall);
  $("undo-wall").addEventListener("click", undoWall);
  $("run").addEventListener("click", startRun);
  $("stop").addEventListener("click", stopRun);
  $("download-config").addEventListener("click", () => download("config.json", config));
  $("download-summary").addEventListener("click", () => lastSummary && download("summary.json", lastSummary));
  examples = await (await fetch("/api/examples")).json();
  for (const ex of examples) {
    const o = document.createElement("option");
    o.value = ex.name;
    o.textContent = ex.name;
    $("example").appendChild(o);
  }
  loadExample(examples[0].name);
}

init();
