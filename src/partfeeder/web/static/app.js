// partfeeder web app: the single page (plain JavaScript modules, no build step).
// Part in (upload / example / draw), device forms generated from each device's
// options schema, design through the server's job API with server-sent events,
// the design as table, transfer-function plot, zoomable SVG layout and an
// animation drawn from the design JSON; validation with live progress; downloads.
import { GIFEncoder, quantize, applyPalette } from "./vendor/gifenc/gifenc.esm.js";
import * as G from "./geometry.js";
import { buildScene } from "./scenes.js";

const $ = (id) => document.getElementById(id);
const deg = (a) => (a === null || a === undefined) ? "—" : `${(a * 180 / Math.PI).toFixed(2)}°`;
const esc = (s) => String(s).replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" }[c]));
const SVGNS = "http://www.w3.org/2000/svg";

const pf = window.pf = {
  devices: [], part: null, design: null, designJob: null, job: null, vjob: null,
  scene: null, anim: null, drawing: null, validation: null,
};

// ------------------------------------------------------------------ API
// one id per tab: the server shares its workers fairly between clients
const CLIENT = sessionStorage.getItem("partfeeder-client") || (() => {
  const id = Array.from(crypto.getRandomValues(new Uint8Array(8)), (b) => b.toString(16).padStart(2, "0")).join("");
  sessionStorage.setItem("partfeeder-client", id);
  return id;
})();

async function api(method, url, body) {
  const opts = { method, headers: { "X-Partfeeder-Client": CLIENT } };
  if (body instanceof FormData) opts.body = body;
  else if (body !== undefined) { opts.body = JSON.stringify(body); opts.headers["Content-Type"] = "application/json"; }
  let r;
  try { r = await fetch(url, opts); } catch (e) { throw new Error(`cannot reach the server: ${e.message}`); }
  let data = null;
  try { data = await r.json(); } catch (e) { data = null; }
  if (!r.ok) throw new Error((data && data.error) || `HTTP ${r.status}`);
  return data;
}

// Follow a job's server-sent events; resolves with its result, rejects with its one-line error.
function follow(job, onProgress) {
  return new Promise((resolve, reject) => {
    const es = new EventSource(job.events);
    let settled = false;
    const end = (fn, v) => { if (!settled) { settled = true; es.close(); fn(v); } };
    es.addEventListener("progress", (e) => onProgress && onProgress(JSON.parse(e.data)));
    es.addEventListener("state", (e) => onProgress && onProgress(JSON.parse(e.data)));
    es.addEventListener("done", (e) => end(resolve, JSON.parse(e.data).result));
    es.addEventListener("error", (e) => {
      if (e.data) end(reject, new Error(JSON.parse(e.data).message));
      else if (es.readyState === EventSource.CLOSED) end(reject, new Error("lost the connection to the server"));
    });
    es.addEventListener("cancelled", () => end(reject, new Error("cancelled")));
  });
}

// ------------------------------------------------------------ zoomable SVG
function zoomable(svg, isBusy) {
  let drag = null;
  svg.addEventListener("wheel", (e) => {
    e.preventDefault();
    const vb = svg.viewBox.baseVal, pt = svgPoint(svg, e);
    const k = Math.exp(e.deltaY * 0.0015);
    svg.setAttribute("viewBox", [pt.x - (pt.x - vb.x) * k, pt.y - (pt.y - vb.y) * k, vb.width * k, vb.height * k].join(" "));
  }, { passive: false });
  svg.addEventListener("pointerdown", (e) => {
    if (isBusy && isBusy(e)) return;
    drag = { x: e.clientX, y: e.clientY, vb: svg.viewBox.baseVal, moved: false };
  });
  window.addEventListener("pointermove", (e) => {
    if (!drag) return;
    const vb = drag.vb, r = svg.getBoundingClientRect();
    const s = Math.max(vb.width / r.width, vb.height / r.height);
    const dx = (e.clientX - drag.x) * s, dy = (e.clientY - drag.y) * s;
    if (Math.abs(dx) + Math.abs(dy) > 0) drag.moved = true;
    svg.setAttribute("viewBox", [vb.x - dx, vb.y - dy, vb.width, vb.height].join(" "));
    drag.x = e.clientX; drag.y = e.clientY; drag.vb = svg.viewBox.baseVal;
  });
  window.addEventListener("pointerup", () => { drag = null; });
}

function svgPoint(svg, e, el) {
  const p = svg.createSVGPoint(); p.x = e.clientX; p.y = e.clientY;
  return p.matrixTransform((el || svg).getScreenCTM().inverse());
}

function fitView(svg, b, pad = 0.08) {
  const w = Math.max(b.maxx - b.minx, 1e-9), h = Math.max(b.maxy - b.miny, 1e-9);
  const m = pad * Math.max(w, h);
  // the content is drawn with y up inside <g transform="scale(1,-1)">
  svg.setAttribute("viewBox", [b.minx - m, -b.maxy - m, w + 2 * m, h + 2 * m].join(" "));
}

function el(tag, attrs, parent) {
  const e = document.createElementNS(SVGNS, tag);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  if (parent) parent.appendChild(e);
  return e;
}

// ------------------------------------------------------------------ parts
async function loadPart(promise) {
  $("part-error").textContent = "";
  $("part-hint").textContent = "reading the part…";
  try {
    const r = await promise;
    setPart(r);
  } catch (e) {
    $("part-error").textContent = e.message;
    $("part-hint").textContent = "";
  }
}

function setPart(r) {
  pf.part = r;
  pf.drawing = null;
  $("draw-tools").hidden = true;
  $("partview").classList.remove("drawing");
  const info = r.info;
  $("part-hint").textContent = info.kind === "planar" ? "Drag the red dot to move the centre of mass." : "Drag the view to rotate the mesh.";
  showPartInfo(info);
  drawPart();
  selectDeviceFor(partKinds(info));
  $("design").disabled = false;
}

function showPartInfo(info) {
  let h = `<b>${esc(info.name)}</b> <span class="muted">(${esc(info.file)}, units ${esc(info.units)})</span><br>`;
  if (info.kind === "planar") {
    h += `${info.n} vertices, hull ${info.hull.length}, ${info.convex ? "convex" : "non-convex"}, area ${info.area.toPrecision(5)} ${esc(info.units)}²; `;
    h += `centre of mass (${info.center_of_mass.map((x) => x.toPrecision(5)).join(", ")})<br>`;
    h += `<span id="stable-list">${info.stable_orientations.length} stable orientations (push function, contact directions): ${info.stable_orientations.map(deg).join(", ")}</span>`;
  } else {
    h += `${info.vertices.length} vertices, ${info.faces.length} triangles, ${info.n_hull_facets} hull facets, volume ${info.volume.toPrecision(5)} ${esc(info.units)}³; `;
    h += `centre of mass (${info.center_of_mass.map((x) => x.toPrecision(4)).join(", ")})<br>`;
    h += `<span id="stable-list">${info.stable_faces.length} stable resting facets, ${info.n_stable_orientations} stable orientations on the jaw</span>`;
    if (partKinds(info).includes("planar")) h += `<br><span class="muted">STEP solid: planar devices take its footprint (option plane) or a planar face (option face).</span>`;
  }
  $("partinfo").innerHTML = h;
}

function drawPart() {
  const svg = $("partview"), v3 = $("view3d");
  svg.innerHTML = "";
  const info = pf.part && pf.part.info;
  if (pf.drawing) return drawDrawing();
  if (!info) return;
  if (info.kind === "polyhedral") {
    svg.style.display = "none"; v3.hidden = false;
    pf.partScene = G.mesh3dView(v3, info);
    return;
  }
  svg.style.display = ""; v3.hidden = true;
  const g = el("g", { transform: "scale(1,-1)" }, svg);
  const b = G.bounds(info.vertices);
  fitView(svg, b, 0.15);
  const s = Math.max(b.maxx - b.minx, b.maxy - b.miny);
  el("polygon", { points: info.hull.map((p) => p.join(",")).join(" "), fill: "none", stroke: "#7d8899", "stroke-dasharray": `${s / 60} ${s / 80}`, "stroke-width": s / 250, id: "hull" }, g);
  el("polygon", { points: info.vertices.map((p) => p.join(",")).join(" "), fill: "#c9dbf6", stroke: "#2463c9", "stroke-width": s / 150, id: "outline" }, g);
  // stable orientations: contact directions drawn as short ticks from the centre of mass
  const c = info.center_of_mass;
  for (const a of info.stable_orientations) {
    const r = G.support(info.hull, c, a);
    el("line", { x1: c[0], y1: c[1], x2: c[0] + Math.cos(a) * r, y2: c[1] + Math.sin(a) * r, stroke: "#9aa6b8", "stroke-width": s / 400 }, g);
  }
  const com = el("circle", { cx: c[0], cy: c[1], r: s / 40, fill: "#d2322d", id: "com", style: "cursor:move" }, g);
  const t = el("text", { x: b.minx, y: -b.maxy - s * 0.03, "font-size": s / 18, fill: "#6b7383" }, svg);
  t.textContent = `${info.name} · ${info.units}`;
  let dragging = false;
  com.addEventListener("pointerdown", (e) => { dragging = true; e.stopPropagation(); com.setPointerCapture(e.pointerId); });
  com.addEventListener("pointermove", (e) => {
    if (!dragging) return;
    const p = svgPoint(svg, e, g);
    com.setAttribute("cx", p.x); com.setAttribute("cy", p.y);
  });
  com.addEventListener("pointerup", () => {
    if (!dragging) return;
    dragging = false;
    const x = parseFloat(com.getAttribute("cx")), y = parseFloat(com.getAttribute("cy"));
    moveCom([x, y]);
  });
}

function moveCom(p) {
  const info = pf.part.info;
  loadPart(api("POST", "/api/parts/polygon", { name: info.name, units: info.units, vertices: info.vertices, center_of_mass: p }));
}

// drawing a polygon by clicking
function startDrawing() {
  pf.drawing = { pts: [], grid: 5 };
  $("draw-tools").hidden = false;
  $("partview").style.display = ""; $("view3d").hidden = true;
  $("partview").classList.add("drawing");
  $("partview").setAttribute("viewBox", "-10 -90 120 100");
  $("part-hint").textContent = "Click to add vertices (counter-clockwise or clockwise), then Close polygon.";
  drawDrawing();
}

function drawDrawing() {
  const svg = $("partview");
  svg.innerHTML = "";
  const g = el("g", { transform: "scale(1,-1)", id: "drawg" }, svg);
  const grid = parseFloat($("grid").value) || 5;
  for (let x = -10; x <= 110; x += grid * Math.max(1, Math.round(5 / grid)))
    el("line", { x1: x, y1: -10, x2: x, y2: 90, stroke: "#eef0f4", "stroke-width": 0.3 }, g);
  for (let y = -10; y <= 90; y += grid * Math.max(1, Math.round(5 / grid)))
    el("line", { x1: -10, y1: y, x2: 110, y2: y, stroke: "#eef0f4", "stroke-width": 0.3 }, g);
  el("rect", { x: -1000, y: -1000, width: 3000, height: 3000, fill: "transparent", id: "drawarea" }, g);
  const pts = pf.drawing.pts;
  if (pts.length) el("polyline", { points: pts.map((p) => p.join(",")).join(" "), fill: "rgba(36,99,201,.12)", stroke: "#2463c9", "stroke-width": 0.6 }, g);
  pts.forEach((p, i) => el("circle", { cx: p[0], cy: p[1], r: 1.2, fill: i === 0 ? "#d2322d" : "#2463c9", class: "vertex" }, g));
  svg.dataset.vertices = pts.length;
}

function drawClick(e) {
  if (!pf.drawing || e.button !== 0) return;
  const g = $("drawg");
  let p = svgPoint($("partview"), e, g);
  let x = p.x, y = p.y;
  if ($("snap").checked) {
    const grid = parseFloat($("grid").value) || 5;
    x = Math.round(x / grid) * grid; y = Math.round(y / grid) * grid;
  }
  const pts = pf.drawing.pts, last = pts[pts.length - 1];
  if (last && last[0] === x && last[1] === y) return;
  pts.push([+x.toFixed(6), +y.toFixed(6)]);
  drawDrawing();
}

// ----------------------------------------------------------------- devices
function resolve(schema, prop) {
  if (prop.$ref) prop = schema.$defs[prop.$ref.split("/").pop()];
  let type = prop.type, en = prop.enum, nullable = false;
  if (prop.anyOf) {
    for (let a of prop.anyOf) {
      if (a.$ref) a = schema.$defs[a.$ref.split("/").pop()];
      if (a.type === "null") nullable = true; else if (!type) { type = a.type; en = a.enum || en; }
    }
  }
  if (prop.allOf && prop.allOf[0] && prop.allOf[0].$ref) {
    const a = schema.$defs[prop.allOf[0].$ref.split("/").pop()];
    type = a.type; en = a.enum;
  }
  return { type, en, nullable };
}

// The form of a device is its options model's JSON schema: every default,
// unit (x-unit), lower bound (minimum) and choice (enum) comes from the model
// (GET /api/devices), so the page sends exactly what the command line would.
function buildForm(dev) {
  const form = $("options");
  form.innerHTML = "";
  const sch = dev.options, props = sch.properties || {};
  const entries = Object.entries(props);
  // the options of reading the file last (the STEP ones only matter for STEP files)
  entries.sort((a, b) => (!!a[1]["x-load"]) - (!!b[1]["x-load"]));
  let loadHeader = false;
  for (const [key, prop] of entries) {
    const { type, en, nullable } = resolve(sch, prop);
    if (prop["x-load"] && !loadHeader) {
      loadHeader = true;
      const h = document.createElement("div"); h.className = "formhead"; h.textContent = "reading the part file";
      form.appendChild(h);
    }
    const lab = document.createElement("label");
    lab.htmlFor = `opt-${key}`;
    lab.textContent = (prop.title || key).replace(/_/g, " ") + (prop["x-unit"] ? ` (${prop["x-unit"]})` : "");
    const dflt = prop.default !== undefined ? prop.default : prop["x-default"];
    let input;
    if (en) {
      input = document.createElement("select");
      if (nullable || dflt === null || dflt === undefined) {
        const o = document.createElement("option"); o.value = ""; o.textContent = "(default)"; input.appendChild(o);
      }
      for (const v of en) { const o = document.createElement("option"); o.value = v; o.textContent = v; input.appendChild(o); }
      input.value = (dflt === null || dflt === undefined) ? "" : dflt;
    } else if (type === "boolean") {
      input = document.createElement("input"); input.type = "checkbox"; input.checked = !!dflt;
    } else if (key === "analyse") {
      input = document.createElement("textarea"); input.rows = 3; input.placeholder = "trap JSON";
    } else {
      input = document.createElement("input");
      input.type = (type === "number" || type === "integer") ? "number" : "text";
      if (type === "integer") input.step = "1"; else if (type === "number") input.step = "any";
      if (prop.minimum !== undefined && input.type === "number") input.min = prop.minimum;
      if (dflt !== undefined && dflt !== null) input.value = dflt;
      else input.placeholder = "(default)";
    }
    input.id = `opt-${key}`; input.name = key; input.dataset.type = type || "string";
    input.dataset.default = JSON.stringify(dflt === undefined ? null : dflt);
    form.appendChild(lab); form.appendChild(input);
    if (prop.description) {
      const h = document.createElement("div"); h.className = "help"; h.textContent = prop.description;
      form.appendChild(document.createElement("span")); form.appendChild(h);
    }
  }
  $("device-summary").textContent = dev.summary || "";
}

function formOptions() {
  const out = {};
  for (const input of $("options").querySelectorAll("input, select, textarea")) {
    const t = input.dataset.type;
    if (input.type === "checkbox") out[input.name] = input.checked;
    else if (input.value === "") out[input.name] = null;
    else if (t === "integer" && input.tagName !== "SELECT") out[input.name] = Number.isInteger(+input.value) ? parseInt(input.value, 10) : input.value;
    else if (t === "number" && input.tagName !== "SELECT") out[input.name] = isFinite(+input.value) ? parseFloat(input.value) : input.value;
    else out[input.name] = input.value;
  }
  return out;
}
pf.formOptions = formOptions;

function partKinds(info) { return info.kinds || [info.kind]; }

function selectDeviceFor(kinds) {
  const sel = $("device");
  let current = pf.devices.find((d) => d.name === sel.value);
  for (const o of sel.options) o.disabled = !kinds.includes(pf.devices.find((d) => d.name === o.value).part_kind);
  if (!current || !kinds.includes(current.part_kind)) {
    current = pf.devices.find((d) => d.part_kind === kinds[0]);
    sel.value = current.name;
    buildForm(current);
  }
}

// ------------------------------------------------------------------ design
async function runDesign() {
  if (!pf.part) return;
  $("error").textContent = ""; $("status").textContent = "";
  $("design").disabled = true; $("cancel").disabled = false;
  $("progress").hidden = false; $("progress").removeAttribute("value");
  try {
    const job = await api("POST", "/api/jobs", { type: "design", part: pf.part.id, device: $("device").value, options: formOptions() });
    pf.job = job;
    const limit = job.time_limit ? ` (time limit ${Math.round(job.time_limit)} s)` : "";
    const t0 = performance.now(), bar = $("progress");
    const res = await follow(job, (ev) => {
      const secs = `${((performance.now() - t0) / 1000).toFixed(0)} s`;
      if (ev.state) { $("status").textContent = `${ev.state}${ev.state === "running" ? limit : ""}`; return; }
      if (ev.total) { bar.max = ev.total; bar.value = Math.min(ev.done, ev.total); } else bar.removeAttribute("value");
      $("status").textContent = `${ev.task}: ${ev.done}${ev.total ? "/" + ev.total : ""} · ${secs}${limit}`;
    });
    pf.designJob = job.id;
    showDesign(res);
    $("status").textContent = "done";
  } catch (e) {
    $("error").textContent = e.message;
    $("status").textContent = "";
  } finally {
    pf.job = null;
    $("design").disabled = false; $("cancel").disabled = true; $("progress").hidden = true;
  }
}

function showDesign(res) {
  const d = JSON.parse(res.json);
  pf.design = { ...res, data: d };
  $("result").hidden = false;
  $("filelist").innerHTML = "";
  $("dl-json").href = res.download;
  $("dl-json").setAttribute("download", `${res.device}-design.json`);
  $("result-title").textContent = titleOf(res.device, d);
  $("result-model").textContent = `verified: ${d.verified} · model: ${d.model}`;
  $("steps").innerHTML = stepTable(res.device, d);
  drawTransfer(res.transfer, d);
  // a STEP solid designed as a footprint or face: the server sends that polygon
  pf.scene = buildScene(res.device, d, res.part || pf.part.info, res.transfer);
  drawLayout();
  startAnimation();
  $("validate").disabled = false;
  $("vresult").innerHTML = ""; $("verror").textContent = "";
}

function titleOf(dev, d) {
  const n = { push: d.pushes, squeeze: d.squeezes, fences: d.n_fences, pull: d.pulls, jaw3d: d.pushes, plates: d.n_plates }[dev];
  const what = { push: "push plan", squeeze: `${d.kind || "squeeze"} plan`, fences: "fence design", pull: "pull plan", trap: `${d.kind} trap`, jaw3d: "jaw plan", plates: "plate design" }[dev];
  const count = { push: "pushes", squeeze: "actions", fences: "fences", pull: "pulls", jaw3d: "applications", plates: `plates, ${d.n_fences} fences` }[dev];
  let t = `${what}${n !== undefined && count ? `: ${n} ${count}` : ""}`;
  if (d.oriented_up_to_symmetry) t += ` (oriented up to ${deg(d.period)} symmetry)`;
  if (dev === "trap") t += d.fed_orientation !== null && d.fed_orientation !== undefined ? ` — feeds only ${deg(d.fed_orientation)}` : " — no feeding property";
  return t;
}

const num = (x, p = 4) => (x === null || x === undefined) ? "—" : Math.abs(x) >= 10 ** p ? x.toFixed(0) : x.toPrecision(p);

function table(head, rows, left = []) {
  let h = "<div class='scroll'><table><thead><tr>" + head.map((c, i) => `<th class="${left.includes(i) ? "l" : ""}">${esc(c)}</th>`).join("") + "</tr></thead><tbody>";
  for (const r of rows) h += "<tr>" + r.map((c, i) => `<td class="${left.includes(i) ? "l" : ""}">${c}</td>`).join("") + "</tr>";
  return h + "</tbody></table></div>";
}

function stepTable(dev, d) {
  const iv = (x) => x ? `(${deg(x[0])}, ${deg(x[1])})` : "—";
  if (dev === "push" || dev === "squeeze") {
    return table(["step", "reorientation", "admissible interval", "margin", "possible orientations after"],
      d.steps.map((s) => [s.step, s.reorientation === null ? "— (unknown start)" : deg(s.reorientation), iv(s.interval), deg(s.margin), s.possible_orientations.map(deg).join(", ")]), [4]);
  }
  if (dev === "fences") {
    return table(["fence", "side", "angle", "reorientation", "margin", "position", "length", "possible after"],
      d.fences.map((f, i) => [i + 1, f.side, deg(f.angle), deg(f.reorientation), deg(f.margin), num(f.position, 5), num(f.length), f.possible_orientations.map(deg).join(", ")]), [1, 7])
      + (d.belt_width ? `<p class="muted">belt width ${num(d.belt_width)}, length ${num(d.belt_length, 5)} ${esc(d.part.units)}</p>` : "");
  }
  if (dev === "pull") {
    return table(["step", "pull direction", "admissible interval", "margin", "possible vertices after"],
      d.steps.map((s) => [s.step, s.reorientation === null ? "— (unknown start)" : deg(s.reorientation), iv(s.interval), deg(s.margin), s.possible_vertices.map((v) => `(${v.map((x) => x.toPrecision(4)).join(", ")})`).join(" ")]), [4]);
  }
  if (dev === "trap") {
    return `<p>parameters ${esc(JSON.stringify(d.parameters))} (${esc(d.part.units)}), track width ${d.track_width.toPrecision(4)}</p>` +
      table(["orientation", "c from railing", "result", "falls at x", "analysis"],
        d.orientations.map((o) => [deg(o.orientation), o.distance_from_railing.toPrecision(4), o.fed ? '<span class="fed">fed</span>' : '<span class="rejected">rejected</span>', o.falls_at === null ? "—" : o.falls_at.toPrecision(4), esc(o.method)]), [2, 4]);
  }
  if (dev === "jaw3d") {
    return table(["step", "kind", "action (w, x, y, z)", "reorientation", "margin", "poses after"],
      d.steps.map((s) => [s.step, s.kind, s.action.map((x) => x.toFixed(3)).join(" "), deg(s.reorientation), deg(s.margin), s.possible.length]), [1]);
  }
  if (dev === "plates") {
    return table(["plate", "slope", "heading", "fences (side angle)", "length"],
      d.plates.map((p, i) => [i + 1, deg(p.slope), deg(p.heading), p.fences.map((f) => `${f.side[0].toUpperCase()} ${deg(f.angle)}`).join(", "), p.length.toPrecision(4)]), [3]);
  }
  return `<pre>${esc(JSON.stringify(d, null, 1).slice(0, 2000))}</pre>`;
}

// ------------------------------------------------------- transfer function
// The transfer functions of a planar design: the push, squeeze or push-grasp
// function (contact direction -> orientation after, both in [0, 2*pi)), or the
// pull functions of the stable vertices (pull direction relative to the
// current one -> stable vertex the finger ends at, spec 4.1.2); a list picks one.
function drawTransfer(transfer, d) {
  const which = $("transfer-which");
  const list = transfer || [];
  which.innerHTML = "";
  which.hidden = list.length < 2;
  list.forEach((tf, i) => { const o = document.createElement("option"); o.value = i; o.textContent = tf.name; which.appendChild(o); });
  which.onchange = () => drawTransferOne(list[+which.value]);
  drawTransferOne(list[0]);
}

function drawTransferOne(tf) {
  const svg = $("transfer");
  svg.innerHTML = "";
  $("transfer-title").textContent = tf ? `Transfer function: ${tf.name}` : "Transfer function";
  if (!tf) {
    const t = el("text", { x: 20, y: 40, fill: "#6b7383" }, svg);
    t.textContent = "polyhedral part: stable facets are listed in the table";
    svg.dataset.steps = "0";
    return;
  }
  const pull = tf.kind === "pull", m = pull ? tf.states.length : 0;
  const C = tf.circumference, W = 640, H = 260, L = 50, B = 30, T = 12, R = 12;
  const X = (x) => L + (x / C) * (W - L - R);
  const Y = pull ? (k) => H - B - ((k + 0.5) / m) * (H - B - T) : (y) => H - B - (y / C) * (H - B - T);
  el("rect", { x: L, y: T, width: W - L - R, height: H - B - T, fill: "#fff", stroke: "#c4cad4" }, svg);
  for (let k = 0; k <= 4; k++) {
    const v = C * k / 4;
    el("line", { x1: X(v), y1: T, x2: X(v), y2: H - B, stroke: "#eef0f4" }, svg);
    el("text", { x: X(v), y: H - B + 16, "font-size": 11, "text-anchor": "middle", fill: "#555" }, svg).textContent = `${Math.round(v * 180 / Math.PI)}°`;
    if (!pull) {
      el("line", { x1: L, y1: Y(v), x2: W - R, y2: Y(v), stroke: "#eef0f4" }, svg);
      el("text", { x: L - 6, y: Y(v) + 4, "font-size": 11, "text-anchor": "end", fill: "#555" }, svg).textContent = `${Math.round(v * 180 / Math.PI)}°`;
    }
  }
  if (pull) {
    for (let k = 0; k < m; k++) {
      el("line", { x1: L, y1: Y(k), x2: W - R, y2: Y(k), stroke: k === tf.state ? "#f3d9a6" : "#eef0f4" }, svg);
      el("text", { x: L - 6, y: Y(k) + 4, "font-size": 11, "text-anchor": "end", fill: "#555" }, svg).textContent = `v${k}`;
    }
  } else {
    el("line", { x1: X(0), y1: Y(0), x2: X(C), y2: Y(C), stroke: "#d9dde4", "stroke-dasharray": "4 3" }, svg);
  }
  const n = tf.lower.length, mod = (a) => ((a % C) + C) % C;
  for (let j = 0; j < n; j++) {
    const lo = tf.lower[j], hi = tf.upper[j];
    const v = pull ? tf.value[j] : mod(tf.value[j]);
    // draw [lo, hi) wrapped onto [0, C)
    const pieces = [];
    const a = mod(lo), w = hi - lo;
    if (a + w <= C + 1e-12) pieces.push([a, a + w]); else { pieces.push([a, C]); pieces.push([0, a + w - C]); }
    for (const [x0, x1] of pieces) el("line", { x1: X(x0), y1: Y(v), x2: X(x1), y2: Y(v), stroke: "#2463c9", "stroke-width": 2.5, class: "step" }, svg);
    if (hi < C - 1e-12 || !pull) el("line", { x1: X(mod(hi)), y1: T, x2: X(mod(hi)), y2: H - B, stroke: "#f0b4b1", "stroke-dasharray": "2 3" }, svg);
  }
  el("text", { x: W / 2, y: H - 2, "font-size": 11, "text-anchor": "middle", fill: "#333" }, svg).textContent =
    pull ? `pull direction, relative to the current one (from stable vertex v${tf.state})` : "contact direction before (part frame)";
  const t = el("text", { x: 12, y: H / 2, "font-size": 11, "text-anchor": "middle", fill: "#333", transform: `rotate(-90 12 ${H / 2})` }, svg);
  t.textContent = pull ? "stable vertex after" : "orientation after";
  svg.dataset.steps = n;
  svg.dataset.kind = pull ? "pull" : "push";
}

// ------------------------------------------------------------------ layout
function drawLayout() {
  const svg = $("layout");
  svg.innerHTML = "";
  if (!pf.scene) return;
  const g = el("g", { transform: "scale(1,-1)" }, svg);
  const b = pf.scene.layout(g, el);
  if (b) fitView(svg, b);
  svg.dataset.ready = "1";
}

// --------------------------------------------------------------- animation
// The animation draws at most FPS frames a second while it plays, and
// nothing while it is paused (a paused scene is redrawn only when dragged).
const FPS = 30;

function startAnimation() {
  const canvas = $("anim");
  if (pf.anim) cancelAnimationFrame(pf.anim.raf);
  const sc = pf.scene;
  if (!sc) return;
  const total = sc.timeline.reduce((s, seg) => s + seg.dur, 0);
  pf.anim = { t0: performance.now(), paused: false, pauseAt: 0, total, raf: 0, last: -1e9, tick: null, canvas, sc };
  canvas.dataset.frames = "0";
  $("play").disabled = false; $("restart").disabled = false; $("play").textContent = "Pause";
  const tick = (now) => {
    const a = pf.anim;
    if (!a || a.tick !== tick || a.paused) return;
    a.raf = requestAnimationFrame(tick);
    if (now - a.last < 1000 / FPS - 1) return;
    a.last = now;
    let t = (now - a.t0) / 1000;
    if (t > total + 1.0) { a.t0 = now; t = 0; } // loop after a short rest
    renderAt(canvas, sc, Math.min(t, total));
    canvas.dataset.frames = String(+canvas.dataset.frames + 1);
  };
  pf.anim.tick = tick;
  pf.anim.raf = requestAnimationFrame(tick);
}

function redrawPaused() {
  const a = pf.anim;
  if (a && a.paused) renderAt(a.canvas, a.sc, Math.min(a.pauseAt, a.total));
}

function renderAt(canvas, sc, t) {
  let acc = 0;
  for (const seg of sc.timeline) {
    if (t <= acc + seg.dur || seg === sc.timeline[sc.timeline.length - 1]) {
      const u = seg.dur > 0 ? Math.max(0, Math.min(1, (t - acc) / seg.dur)) : 1;
      const ctx = canvas.getContext("2d");
      ctx.setTransform(1, 0, 0, 1, 0, 0);
      ctx.clearRect(0, 0, canvas.width, canvas.height);
      ctx.fillStyle = "#fbfcfd"; ctx.fillRect(0, 0, canvas.width, canvas.height);
      seg.draw(ctx, u, canvas);
      $("anim-caption").textContent = seg.caption || "";
      ctx.setTransform(1, 0, 0, 1, 0, 0);
      ctx.fillStyle = "#1d2330"; ctx.font = "13px system-ui, sans-serif";
      ctx.fillText(seg.caption || "", 10, 18);
      return;
    }
    acc += seg.dur;
  }
}

function togglePlay() {
  const a = pf.anim;
  if (!a) return;
  if (a.paused) {
    a.t0 = performance.now() - a.pauseAt * 1000; a.paused = false; $("play").textContent = "Pause";
    a.raf = requestAnimationFrame(a.tick);
  } else {
    a.pauseAt = (performance.now() - a.t0) / 1000; a.paused = true; $("play").textContent = "Play";
    cancelAnimationFrame(a.raf);
  }
}

// ---------------------------------------------------------------- downloads
function save(blob, name) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob); a.download = name;
  document.body.appendChild(a); a.click(); a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 10000);
}

function layoutSvgText() {
  const svg = $("layout").cloneNode(true);
  svg.setAttribute("xmlns", SVGNS);
  svg.setAttribute("width", "800"); svg.setAttribute("height", "600");
  return new XMLSerializer().serializeToString(svg);
}

// the layout's outlines as DXF LINE entities (part units, y up): everything
// drawn inside the layout's <g transform="scale(1,-1)"> except text
function layoutDxfText() {
  const g = $("layout").querySelector("g");
  const segs = [];
  const P = (s) => s.trim().split(/[\s]+/).map((q) => q.split(",").map(Number));
  const chain = (pts, closed) => {
    for (let i = 0; i + 1 < pts.length; i++) segs.push([pts[i], pts[i + 1]]);
    if (closed && pts.length > 2) segs.push([pts[pts.length - 1], pts[0]]);
  };
  for (const e of g.querySelectorAll("polygon, polyline, line, rect, path")) {
    if (e.getAttribute("transform")) continue;
    const a = (k) => parseFloat(e.getAttribute(k));
    if (e.tagName === "polygon") chain(P(e.getAttribute("points")), true);
    else if (e.tagName === "polyline") chain(P(e.getAttribute("points")), false);
    else if (e.tagName === "line") segs.push([[a("x1"), a("y1")], [a("x2"), a("y2")]]);
    else if (e.tagName === "rect") {
      const x = a("x"), y = a("y"), w = a("width"), h = a("height");
      chain([[x, y], [x + w, y], [x + w, y + h], [x, y + h]], true);
    } else {
      // M x,y L x,y Q cx,cy x,y (the only commands the layouts draw)
      const tok = e.getAttribute("d").match(/[MLQ]|-?[\d.]+(?:e[-+]?\d+)?/gi);
      let cur = null, i = 0;
      const num = () => parseFloat(tok[i++]);
      while (i < tok.length) {
        const c = tok[i++];
        if (c === "M") cur = [num(), num()];
        else if (c === "L") { const p = [num(), num()]; segs.push([cur, p]); cur = p; }
        else if (c === "Q") {
          const k = [num(), num()], p = [num(), num()];
          let prev = cur;
          for (let t = 1; t <= 8; t++) {
            const u = t / 8, q = [(1 - u) ** 2 * cur[0] + 2 * (1 - u) * u * k[0] + u * u * p[0], (1 - u) ** 2 * cur[1] + 2 * (1 - u) * u * k[1] + u * u * p[1]];
            segs.push([prev, q]); prev = q;
          }
          cur = p;
        }
      }
    }
  }
  const units = { mm: 4, cm: 5, m: 6, in: 1 }[pf.design.data.part.units] || 0;
  const out = ["0", "SECTION", "2", "HEADER", "9", "$INSUNITS", "70", String(units), "0", "ENDSEC", "0", "SECTION", "2", "ENTITIES"];
  for (const [p, q] of segs) {
    if (![...p, ...q].every(Number.isFinite)) continue;
    out.push("0", "LINE", "8", "layout", "10", p[0], "20", p[1], "30", "0", "11", q[0], "21", q[1], "31", "0");
  }
  out.push("0", "ENDSEC", "0", "EOF");
  return out.join("\n") + "\n";
}

function downloadGif() {
  const sc = pf.scene;
  if (!sc) return;
  const c = document.createElement("canvas"); c.width = 480; c.height = 300;
  const fps = 12, total = sc.timeline.reduce((s, x) => s + x.dur, 0);
  const gif = GIFEncoder();
  const n = Math.min(Math.ceil(total * fps) + 1, 600);
  // one palette for every frame (the scene's colours do not change): taken
  // from the first, middle and last frames side by side
  const ctx = c.getContext("2d");
  const sample = [0, total / 2, total].map((t) => { renderAt(c, sc, t); return ctx.getImageData(0, 0, c.width, c.height).data; });
  const all = new Uint8ClampedArray(sample.reduce((m, a) => m + a.length, 0));
  sample.reduce((o, a) => { all.set(a, o); return o + a.length; }, 0);
  const palette = quantize(all, 128);
  for (let k = 0; k < n; k++) {
    renderAt(c, sc, k / fps);
    const { data } = ctx.getImageData(0, 0, c.width, c.height);
    gif.writeFrame(applyPalette(data, palette), c.width, c.height, k === 0 ? { palette, delay: Math.round(1000 / fps) } : { delay: Math.round(1000 / fps) });
  }
  gif.finish();
  save(new Blob([gif.bytes()], { type: "image/gif" }), `${pf.design.device}-animation.gif`);
  $("anim").dataset.gifFrames = String(n);
}

function downloadPng() {
  const img = new Image();
  const text = layoutSvgText();
  img.onload = () => {
    const c = document.createElement("canvas"); c.width = 1600; c.height = 1200;
    const ctx = c.getContext("2d"); ctx.fillStyle = "#fff"; ctx.fillRect(0, 0, c.width, c.height);
    ctx.drawImage(img, 0, 0, c.width, c.height);
    c.toBlob((b) => save(b, `${pf.design.device}-layout.png`), "image/png");
  };
  img.src = "data:image/svg+xml;charset=utf-8," + encodeURIComponent(text);
}

async function renderFiles() {
  if (!pf.designJob) return;
  $("files").disabled = true; $("error").textContent = "";
  const list = $("filelist"); list.innerHTML = "<li class='muted'>rendering figures on the server…</li>";
  try {
    const job = await api("POST", "/api/jobs", { type: "files", design: pf.designJob });
    const res = await follow(job);
    list.innerHTML = res.files.map((f) => `<li><a href="${f.url}" download="${esc(f.name)}">${esc(f.name)}</a> <span class="muted">${(f.size / 1024).toFixed(1)} kB</span></li>`).join("");
  } catch (e) {
    list.innerHTML = ""; $("error").textContent = e.message;
  } finally { $("files").disabled = false; }
}

// --------------------------------------------------------------- validation
async function runValidation() {
  if (!pf.designJob) return;
  $("verror").textContent = ""; $("vresult").innerHTML = "";
  $("validate").disabled = true; $("vcancel").disabled = false;
  const bar = $("vprogress"); bar.hidden = false; bar.value = 0;
  try {
    const job = await api("POST", "/api/jobs", { type: "validate", design: pf.designJob, trials: parseInt($("trials").value, 10), physics: $("physics").checked, tolerance: $("tolerance").value });
    pf.vjob = job;
    const res = await follow(job, (ev) => {
      if (ev.total) { bar.max = ev.total; bar.value = ev.done; $("vstatus").textContent = `${ev.task}: ${ev.done}/${ev.total}`; }
      else if (ev.state) $("vstatus").textContent = ev.state;
    });
    pf.validation = res;
    bar.value = bar.max;
    showValidation(res);
    $("vstatus").textContent = "done";
  } catch (e) {
    $("verror").textContent = e.message; $("vstatus").textContent = "";
  } finally {
    pf.vjob = null; $("validate").disabled = false; $("vcancel").disabled = true;
  }
}

function showValidation(res) {
  const r = res.report;
  let h = "";
  const rate = (what, p, iv, conf) => `<p>${what}: <span class="rate">${(p * 100).toFixed(1)}%</span> <span class="muted">(${Math.round((conf || 0.95) * 100)}% Wilson interval ${(iv[0] * 100).toFixed(1)}–${(iv[1] * 100).toFixed(1)}%)</span></p>`;
  if (r.tolerance) h += rate("success probability under tolerances", r.tolerance.success_probability, r.tolerance.interval, r.tolerance.confidence);
  if (r.physics) h += rate(`physics (${esc(r.physics.engine)})`, r.physics.success_rate, r.physics.interval, 0.95);
  h += "<ul>" + res.summary.map((l) => `<li>${esc(l)}</li>`).join("") + "</ul>";
  $("vresult").innerHTML = h;
}

// -------------------------------------------------------------------- init
async function init() {
  zoomable($("partview"), (e) => !!pf.drawing || e.target.id === "com");
  zoomable($("layout"));
  $("partview").addEventListener("click", drawClick);
  $("file").addEventListener("change", () => {
    const f = $("file").files[0];
    if (!f) return;
    const fd = new FormData(); fd.append("file", f, f.name);
    loadPart(api("POST", "/api/parts", fd));
    $("file").value = "";
  });
  $("example").addEventListener("change", () => {
    const n = $("example").value;
    if (n) loadPart(api("POST", `/api/examples/${encodeURIComponent(n)}`));
  });
  $("draw").addEventListener("click", startDrawing);
  $("undo").addEventListener("click", () => { if (pf.drawing) { pf.drawing.pts.pop(); drawDrawing(); } });
  $("clear").addEventListener("click", () => { if (pf.drawing) { pf.drawing.pts = []; drawDrawing(); } });
  $("grid").addEventListener("change", () => pf.drawing && drawDrawing());
  $("close").addEventListener("click", () => {
    if (!pf.drawing) return;
    loadPart(api("POST", "/api/parts/polygon", { name: $("pname").value || "drawn", units: $("units").value, vertices: pf.drawing.pts }));
  });
  $("device").addEventListener("change", () => buildForm(pf.devices.find((d) => d.name === $("device").value)));
  $("options").addEventListener("submit", (e) => { e.preventDefault(); runDesign(); });
  $("design").addEventListener("click", runDesign);
  $("cancel").addEventListener("click", () => pf.job && api("DELETE", `/api/jobs/${pf.job.id}`).catch(() => {}));
  $("validate").addEventListener("click", runValidation);
  $("vform").addEventListener("submit", (e) => { e.preventDefault(); runValidation(); });
  $("vcancel").addEventListener("click", () => pf.vjob && api("DELETE", `/api/jobs/${pf.vjob.id}`).catch(() => {}));
  $("play").addEventListener("click", togglePlay);
  $("restart").addEventListener("click", startAnimation);
  $("files").addEventListener("click", renderFiles);
  $("dl-gif").addEventListener("click", downloadGif);
  $("dl-svg").addEventListener("click", () => save(new Blob([layoutSvgText()], { type: "image/svg+xml" }), `${pf.design.device}-layout.svg`));
  $("dl-png").addEventListener("click", downloadPng);
  $("dl-dxf").addEventListener("click", () => save(new Blob([layoutDxfText()], { type: "application/dxf" }), `${pf.design.device}-layout.dxf`));
  G.rotatable($("anim"), () => { redrawPaused(); return pf.scene; });

  try {
    pf.devices = await api("GET", "/api/devices");
    const sel = $("device");
    for (const d of pf.devices) { const o = document.createElement("option"); o.value = d.name; o.textContent = `${d.name} (${d.part_kind})`; sel.appendChild(o); }
    buildForm(pf.devices[0]);
    for (const ex of await api("GET", "/api/examples")) {
      const o = document.createElement("option"); o.value = ex.name; o.textContent = `${ex.name} (${ex.kind})`; $("example").appendChild(o);
    }
    const h = await api("GET", "/api/health");
    $("health").textContent = `${h.workers} worker${h.workers > 1 ? "s" : ""}`;
    document.body.dataset.ready = "1";
  } catch (e) {
    $("error").textContent = e.message;
  }
}

init();
