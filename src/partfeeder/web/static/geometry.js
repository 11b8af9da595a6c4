// Small geometry helpers for the page: 2D rotations, supports, step functions,
// quaternions and a canvas-only 3D view (orthographic, painter's algorithm).

export const TAU = 2 * Math.PI;
export const mod = (a, c = TAU) => ((a % c) + c) % c;

export function bounds(pts) {
  const b = { minx: Infinity, miny: Infinity, maxx: -Infinity, maxy: -Infinity };
  for (const [x, y] of pts) {
    b.minx = Math.min(b.minx, x); b.maxx = Math.max(b.maxx, x);
    b.miny = Math.min(b.miny, y); b.maxy = Math.max(b.maxy, y);
  }
  return b;
}

export function union(a, b) {
  if (!a) return b; if (!b) return a;
  return { minx: Math.min(a.minx, b.minx), miny: Math.min(a.miny, b.miny), maxx: Math.max(a.maxx, b.maxx), maxy: Math.max(a.maxy, b.maxy) };
}

export const rot = ([x, y], a) => [x * Math.cos(a) - y * Math.sin(a), x * Math.sin(a) + y * Math.cos(a)];
export const add = (p, q) => [p[0] + q[0], p[1] + q[1]];
export const sub = (p, q) => [p[0] - q[0], p[1] - q[1]];
export const scale = (p, s) => [p[0] * s, p[1] * s];
export const dot = (p, q) => p[0] * q[0] + p[1] * q[1];
export const dir = (a) => [Math.cos(a), Math.sin(a)];

// distance from c to the supporting line of the hull with outward normal direction a
export function support(hull, c, a) {
  const u = dir(a);
  return Math.max(...hull.map((v) => dot(sub(v, c), u)));
}

export function diameter(pts) {
  const b = bounds(pts);
  return Math.hypot(b.maxx - b.minx, b.maxy - b.miny);
}

// the lifted value of a step map {lower, upper, value, circumference} at phi
export function stepValue(tf, phi) {
  const C = tf.circumference, n = tf.lower.length;
  const lo0 = tf.lower[0];
  const k = Math.floor((phi - lo0) / C);
  const x = phi - k * C;
  for (let j = 0; j < n; j++) if (x < tf.upper[j]) return tf.value[j] + k * C;
  return tf.value[n - 1] + k * C;
}

// a push / squeeze image of a contact direction on the full circle, lifted near phi
export function transferImage(tf, phi) {
  if (tf.circumference >= TAU - 1e-9) return stepValue(tf, phi);
  const C = tf.circumference, k = Math.floor(phi / C);
  return stepValue(tf, phi - k * C) + k * C;
}

// ------------------------------------------------------------- quaternions
export function qmul(a, b) {
  const [w1, x1, y1, z1] = a, [w2, x2, y2, z2] = b;
  return [w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
    w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2];
}

export function qnorm(q) { const n = Math.hypot(...q) || 1; return q.map((x) => x / n); }

export function slerp(a, b, t) {
  let d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
  if (d < 0) { b = b.map((x) => -x); d = -d; }
  if (d > 0.9995) return qnorm(a.map((x, i) => x + t * (b[i] - x)));
  const th = Math.acos(d), s = Math.sin(th);
  return a.map((x, i) => (Math.sin((1 - t) * th) * x + Math.sin(t * th) * b[i]) / s);
}

export function qmat([w, x, y, z]) {
  return [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
    [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
    [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]];
}

export const mv = (m, v) => [0, 1, 2].map((i) => m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2]);

export function randomQuat(seed) {
  let s = seed;
  const r = () => { s = (s * 16807) % 2147483647; return s / 2147483647; };
  const u1 = r(), u2 = r(), u3 = r();
  return [Math.sqrt(1 - u1) * Math.sin(TAU * u2), Math.sqrt(1 - u1) * Math.cos(TAU * u2), Math.sqrt(u1) * Math.sin(TAU * u3), Math.sqrt(u1) * Math.cos(TAU * u3)];
}

// ---------------------------------------------------------------- 3D view
export const camera = { yaw: -0.7, pitch: 0.45 };

export function project(p) {
  const cy = Math.cos(camera.yaw), sy = Math.sin(camera.yaw), cp = Math.cos(camera.pitch), sp = Math.sin(camera.pitch);
  const x = cy * p[0] - sy * p[1], y0 = sy * p[0] + cy * p[1];
  // looking along +y0 after the yaw, tilted by the pitch: screen x, screen y (up), depth
  return [x, cp * p[2] - sp * y0, cp * y0 + sp * p[2]];
}

// draw triangles (world coordinates) and lines into ctx, fitted to box {cx, cy, s}
export function draw3d(ctx, view, tris, lines, colour = [70, 120, 200]) {
  const light = [0.3, -0.5, 0.8];
  const ln = Math.hypot(...light);
  const items = tris.map(([a, b, c]) => {
    const n = cross(sub3(b, a), sub3(c, a));
    const nl = Math.hypot(...n) || 1;
    const shade = Math.abs((n[0] * light[0] + n[1] * light[1] + n[2] * light[2]) / (nl * ln));
    const pa = project(a), pb = project(b), pc = project(c);
    return { p: [pa, pb, pc], depth: (pa[2] + pb[2] + pc[2]) / 3, shade };
  });
  items.sort((u, v) => v.depth - u.depth);
  const S = (q) => [view.cx + q[0] * view.s, view.cy - q[1] * view.s];
  for (const [a, b, style] of lines) {
    const A = S(project(a)), B = S(project(b));
    ctx.strokeStyle = style || "#c4cad4"; ctx.lineWidth = 1;
    ctx.beginPath(); ctx.moveTo(...A); ctx.lineTo(...B); ctx.stroke();
  }
  for (const it of items) {
    const k = 0.45 + 0.55 * it.shade;
    ctx.fillStyle = `rgb(${colour.map((c) => Math.round(c * k + 40 * (1 - k))).join(",")})`;
    ctx.strokeStyle = ctx.fillStyle;
    ctx.beginPath();
    const [a, b, c] = it.p.map(S);
    ctx.moveTo(...a); ctx.lineTo(...b); ctx.lineTo(...c); ctx.closePath(); ctx.fill(); ctx.stroke();
  }
}

const sub3 = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];

// fit a set of 3D points into a canvas
export function fit3d(canvas, pts, margin = 0.12) {
  const q = pts.map(project);
  const b = bounds(q.map((p) => [p[0], p[1]]));
  const s = Math.min(canvas.width / (b.maxx - b.minx || 1), canvas.height / (b.maxy - b.miny || 1)) * (1 - 2 * margin);
  return { s, cx: canvas.width / 2 - s * (b.minx + b.maxx) / 2, cy: canvas.height / 2 + s * (b.miny + b.maxy) / 2 };
}

// drag on a canvas to turn the camera; redraw() is called while dragging
export function rotatable(canvas, redraw) {
  let last = null;
  canvas.addEventListener("pointerdown", (e) => { last = [e.clientX, e.clientY]; });
  window.addEventListener("pointerup", () => { last = null; });
  window.addEventListener("pointermove", (e) => {
    if (!last) return;
    camera.yaw += (e.clientX - last[0]) * 0.01;
    camera.pitch = Math.max(-1.5, Math.min(1.5, camera.pitch + (e.clientY - last[1]) * 0.01));
    last = [e.clientX, e.clientY];
    canvas.dataset.yaw = camera.yaw.toFixed(3);
    if (typeof redraw === "function") { const r = redraw(); if (r && r.redraw) r.redraw(); }
  });
}

// the mesh of an uploaded polyhedral part, rotatable
export function mesh3dView(canvas, info) {
  const c = info.center_of_mass;
  const verts = info.vertices.map((v) => [v[0] - c[0], v[1] - c[1], v[2] - c[2]]);
  const tris = info.faces.map((f) => f.map((i) => verts[i]));
  const draw = () => {
    const ctx = canvas.getContext("2d");
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    const view = fit3d(canvas, verts);
    const r = Math.max(...verts.map((v) => Math.hypot(...v))) * 0.4;
    draw3d(ctx, view, tris, [[[0, 0, 0], [r, 0, 0], "#d2322d"], [[0, 0, 0], [0, r, 0], "#1b7f3a"], [[0, 0, 0], [0, 0, r], "#2463c9"]]);
  };
  draw();
  canvas._redraw = draw;
  if (!canvas._rotatable) { canvas._rotatable = true; rotatable(canvas, () => ({ redraw: () => canvas._redraw() })); }
  return { redraw: draw };
}
