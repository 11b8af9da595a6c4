// Scenes: for each device, a timeline of animation segments and a layout
// drawing, both computed from the design JSON (and the part's transfer
// function for planar parts).  Segments are {dur (s), caption, draw(ctx, u)}.
import * as G from "./geometry.js";

const deg = (a) => `${(a * 180 / Math.PI).toFixed(1)}°`;

// ---------------------------------------------------------- 2D canvas view
function view2d(canvas, b, margin = 0.08) {
  const w = b.maxx - b.minx || 1, h = b.maxy - b.miny || 1;
  const s = Math.min(canvas.width / w, (canvas.height - 24) / h) * (1 - 2 * margin);
  const cx = canvas.width / 2 - s * (b.minx + b.maxx) / 2, cy = 12 + (canvas.height - 24) / 2 + s * (b.miny + b.maxy) / 2;
  return { s, map: ([x, y]) => [cx + x * s, cy - y * s] };
}

function poly(ctx, v, pts, fill, stroke, lw = 1.5) {
  ctx.beginPath();
  pts.forEach((p, i) => { const q = v.map(p); if (i) ctx.lineTo(...q); else ctx.moveTo(...q); });
  ctx.closePath();
  if (fill) { ctx.fillStyle = fill; ctx.fill(); }
  if (stroke) { ctx.strokeStyle = stroke; ctx.lineWidth = lw; ctx.stroke(); }
}

function line(ctx, v, a, b, stroke, lw = 2) {
  ctx.beginPath(); ctx.moveTo(...v.map(a)); ctx.lineTo(...v.map(b)); ctx.strokeStyle = stroke; ctx.lineWidth = lw; ctx.stroke();
}

function dot(ctx, v, p, r, fill) {
  ctx.beginPath(); ctx.arc(...v.map(p), r, 0, G.TAU); ctx.fillStyle = fill; ctx.fill();
}

// the part placed with rotation rho and centre of mass at c (world coordinates)
const placed = (rel, rho, c) => rel.map((p) => G.add(G.rot(p, rho), c));

function partShape(part) {
  const c = part.center_of_mass;
  return { rel: part.vertices.map((p) => G.sub(p, c)), hull: part.hull.map((p) => G.sub(p, c)), D: G.diameter(part.vertices) };
}

let seed = 12345;
const rand = () => { seed = (seed * 16807) % 2147483647; return seed / 2147483647; };

// ============================================================ jaw, gripper
function jawScene(device, d, part, transfer) {
  const sh = partShape(part), tf = transfer[0];
  const squeeze = device === "squeeze";
  const grasp = squeeze ? (d.kind || "squeeze") : "push";
  const n = d.steps.length;
  // states: contact direction theta of the (first) jaw, in the part frame
  let theta = 0.3 + rand() * 5.5;
  const segs = [], states = [];
  for (let k = 0; k < n; k++) {
    const st = d.steps[k];
    if (k > 0) {
      const a = st.reorientation, th0 = theta;
      segs.push({ dur: 0.8, caption: `step ${k + 1}/${n}: the jaw turns by ${deg(a)} (drawn as the part turning by ${deg(-a)})`, th: (u) => th0 + a * u, jaw: 0 });
      theta = th0 + a;
    }
    const th0 = theta, th1 = G.transferImage(tf, theta);
    segs.push({ dur: 0.5, caption: `step ${k + 1}/${n}: ${grasp}, contact direction ${deg(G.mod(th0))}`, th: () => th0, jaw: 1 });
    segs.push({ dur: 1.0, caption: `step ${k + 1}/${n}: ${grasp} → ${deg(G.mod(th1))}`, th: (u) => th0 + (th1 - th0) * u, jaw: 2 });
    theta = th1;
    states.push({ theta: th1, possible: st.possible_orientations });
  }
  const R = Math.max(...sh.hull.map((p) => Math.hypot(...p)));
  const b = { minx: -1.6 * R, maxx: 1.6 * R, miny: -1.5 * R, maxy: 1.5 * R };
  const timeline = segs.map((s) => ({
    dur: s.dur, caption: s.caption,
    draw(ctx, u, canvas) {
      const v = view2d(canvas, b);
      const th = s.th(u), rho = Math.PI / 2 - th; // contact direction -> world +y
      const pts = placed(sh.rel, rho, [0, 0]), hull = placed(sh.hull, rho, [0, 0]);
      const lo = Math.min(...hull.map((p) => p[1])), hi = Math.max(...hull.map((p) => p[1]));
      const gap = s.jaw === 1 ? (1 - u) * 0.5 * R : s.jaw === 0 ? 0.5 * R : 0;
      const shift = [0, 0];
      poly(ctx, v, pts.map((p) => G.add(p, shift)), "#c9dbf6", "#2463c9");
      dot(ctx, v, shift, 4, "#d2322d");
      ctx.fillStyle = "#555";
      line(ctx, v, [-1.5 * R, lo - gap], [1.5 * R, lo - gap], "#1d2330", 5);
      if (squeeze) line(ctx, v, [-1.5 * R, hi + gap], [1.5 * R, hi + gap], "#1d2330", 5);
    },
  }));
  const lastDraw = timeline[timeline.length - 1].draw;
  timeline.push({ dur: 1.2, caption: `oriented: final orientation ${deg(d.final_orientation)} (up to ${deg(d.period)})`, draw: (ctx, u, canvas) => lastDraw(ctx, 1, canvas) });
  return {
    timeline,
    layout(g, el) {
      // one drawing per step: the part after the step (the animated start) over its possible orientations
      const gapx = 2.6 * R;
      let bb = null;
      states.forEach((st, k) => {
        const cx = k * gapx;
        for (const p of st.possible) {
          const pts = placed(sh.rel, Math.PI / 2 - p, [cx, 0]);
          el("polygon", { points: pts.map((q) => q.join(",")).join(" "), fill: "none", stroke: "#c4cad4", "stroke-width": R / 80 }, g);
        }
        const rho = Math.PI / 2 - st.theta, pts = placed(sh.rel, rho, [cx, 0]);
        const lo = Math.min(...pts.map((q) => q[1]));
        el("polygon", { points: pts.map((q) => q.join(",")).join(" "), fill: "#c9dbf6", stroke: "#2463c9", "stroke-width": R / 50 }, g);
        el("line", { x1: cx - 1.2 * R, y1: lo, x2: cx + 1.2 * R, y2: lo, stroke: "#1d2330", "stroke-width": R / 15 }, g);
        const t = el("text", { x: cx - R, y: 1.45 * R, "font-size": R / 4, transform: `scale(1,-1) translate(0, ${-2.9 * R})` }, g);
        t.textContent = `${k + 1}: ${deg(G.mod(st.theta))}`;
        bb = G.union(bb, { minx: cx - 1.3 * R, maxx: cx + 1.3 * R, miny: -1.3 * R, maxy: 1.6 * R });
      });
      return bb;
    },
  };
}

// ================================================================= fences
function fenceGeometry(d) {
  const W = d.belt_width || 0;
  return d.fences.map((f) => {
    const left = f.side === "left";
    const a = f.angle;
    const n = [-Math.sin(a), Math.cos(a)];
    const dvec = left ? [Math.cos(a), Math.sin(a)] : [-Math.cos(a), -Math.sin(a)];
    const root = [left ? 0 : W, f.position];
    const end = G.add(root, G.scale(dvec, f.length));
    const r = f.tip_radius || 0;
    const ctrl = G.add(end, G.scale(dvec, 0.6 * r));
    const tip = G.add(ctrl, [0, -0.6 * r]);
    return { ...f, left, n, d: dvec, root, end, ctrl, tip };
  });
}

function bezier(a, c, b, t) {
  return [(1 - t) * (1 - t) * a[0] + 2 * (1 - t) * t * c[0] + t * t * b[0], (1 - t) * (1 - t) * a[1] + 2 * (1 - t) * t * c[1] + t * t * b[1]];
}

function fencesScene(d, part, transfer) {
  const sh = partShape(part), tf = transfer[0], F = fenceGeometry(d);
  const W = d.belt_width || Math.max(...F.map((f) => Math.abs(f.end[0]))) || 5 * sh.D;
  const mu = d.friction_angle || 0;
  const top = Math.max(...F.map((f) => f.root[1])) + 3 * sh.D;
  const L = d.belt_length || top;
  let rho = rand() * G.TAU, x = W / 2 + (rand() - 0.5) * 0.4 * W, y = top;
  const segs = [];
  F.forEach((f, i) => {
    // fall along -y until the contact point meets fence i
    let t = (x - f.root[0]) / f.d[0];
    t = Math.max(0, Math.min(f.length, t));
    const hit = G.add(f.root, G.scale(f.d, t));
    const psi = Math.atan2(f.n[1], f.n[0]) + (f.left ? mu : -mu); // effective push direction
    const thIn = psi - rho, thOut = G.transferImage(tf, thIn);
    const rho0 = rho, rho1 = psi - thOut;
    const from = [x, y];
    const contact = (r) => { // centre of mass when the support point in direction -n touches p
      const hull = sh.hull.map((p) => G.rot(p, r));
      let best = hull[0];
      for (const p of hull) if (G.dot(p, f.n) < G.dot(best, f.n)) best = p;
      return best;
    };
    const off0 = contact(rho0);
    const start = G.sub(from, off0);
    segs.push({ dur: 0.6, caption: `entering fence ${i + 1}/${F.length} (${f.side}, ${deg(f.angle)})`, pose: (u) => [rho0, G.add(G.sub([from[0], from[1] + (hit[1] - from[1]) * u], off0), [0, 0])] });
    void start;
    segs.push({ dur: 0.8, caption: `fence ${i + 1}: contact direction ${deg(G.mod(thIn))} → ${deg(G.mod(thOut))}`, pose: (u) => { const r = rho0 + (rho1 - rho0) * u; return [r, G.sub(hit, contact(r))]; } });
    const off1 = contact(rho1);
    segs.push({ dur: 1.0, caption: `fence ${i + 1}: sliding along the fence`, pose: (u) => [rho1, G.sub(G.add(hit, G.scale(f.d, (f.length - t) * u)), off1)] });
    segs.push({ dur: 0.5, caption: `fence ${i + 1}: leaving over the tip`, pose: (u) => [rho1, G.sub(bezier(f.end, f.ctrl, f.tip, u), off1)] });
    rho = rho1; x = f.tip[0]; y = f.tip[1];
  });
  const fx = x, fy = y, rf = rho;
  segs.push({ dur: 1.2, caption: `oriented: final orientation ${deg(d.final_orientation)} (contact direction of the last fence)`, pose: (u) => [rf, G.sub([fx, fy - u * 2 * sh.D], [0, 0])] });
  const view = (c) => {
    const half = Math.max(2.5 * sh.D, Math.min(0.6 * W, 6 * sh.D)); // follow the part
    return { minx: c[0] - half, maxx: c[0] + half, miny: c[1] - half * 0.6, maxy: c[1] + half * 0.6 };
  };
  const drawBelt = (ctx, v) => {
    poly(ctx, v, [[0, 0], [W, 0], [W, Math.max(L, top)], [0, Math.max(L, top)]], "#e9ecf1", "#9aa6b8");
    for (const f of F) {
      line(ctx, v, f.root, f.end, "#1d2330", 4);
      ctx.beginPath(); ctx.moveTo(...v.map(f.end)); ctx.quadraticCurveTo(...v.map(f.ctrl), ...v.map(f.tip)); ctx.strokeStyle = "#1d2330"; ctx.lineWidth = 3; ctx.stroke();
    }
  };
  const timeline = segs.map((s) => ({
    dur: s.dur, caption: s.caption,
    draw(ctx, u, canvas) {
      const [r, c] = s.pose(u);
      const v = view2d(canvas, view(c));
      drawBelt(ctx, v);
      poly(ctx, v, placed(sh.rel, r, c), "#c9dbf6", "#2463c9");
      dot(ctx, v, c, 3, "#d2322d");
      ctx.fillStyle = "#6b7383"; ctx.fillText("belt moves ↓", 10, canvas.height - 8);
    },
  }));
  return {
    timeline,
    layout(g, el) {
      const H = Math.max(L, top);
      el("rect", { x: 0, y: 0, width: W, height: H, fill: "#e9ecf1", stroke: "#9aa6b8", "stroke-width": W / 300 }, g);
      for (const [i, f] of F.entries()) {
        el("path", { d: `M${f.root.join(",")} L${f.end.join(",")} Q${f.ctrl.join(",")} ${f.tip.join(",")}`, fill: "none", stroke: "#1d2330", "stroke-width": W / 80, class: "fence" }, g);
        const t = el("text", { x: f.root[0] + (f.left ? 1 : -1) * W * 0.03, y: -f.root[1], "font-size": W / 12, transform: "scale(1,-1)", "text-anchor": f.left ? "start" : "end" }, g);
        t.textContent = `${i + 1} ${f.side} ${deg(f.angle)}`;
      }
      return { minx: -0.1 * W, maxx: 1.1 * W, miny: 0, maxy: H };
    },
  };
}

// =================================================================== pull
function pullScene(d, part) {
  const sh = partShape(part), c = part.center_of_mass;
  const n = d.steps.length;
  const segs = [];
  let pullDir = 0, pos = [0, 0];
  const poseFor = (v, pd) => { // rotation putting the centre of mass behind the finger along -pull
    const rv = G.sub(c, v);
    return pd + Math.PI - Math.atan2(rv[1], rv[0]);
  };
  let prev = null;
  for (let k = 0; k < n; k++) {
    const st = d.steps[k];
    if (k > 0) pullDir += st.reorientation;
    const v = k === n - 1 ? d.final_vertex : st.possible_vertices[0];
    const rho1 = poseFor(v, pullDir), rho0 = prev ? prev.rho : rho1 + 1.0;
    const p0 = pos, p1 = G.add(pos, G.scale(G.dir(pullDir), sh.D * 0.8));
    const vv = v, pd = pullDir;
    segs.push({ dur: 1.4, caption: `pull ${k + 1}/${n}${k ? ` at ${deg(st.reorientation)} from the last pull` : ""}: finger at vertex (${v.map((x) => x.toPrecision(3)).join(", ")})`, pose: (u) => [rho0 + (rho1 - rho0) * Math.min(1, u * 1.5), G.add(p0, G.scale(G.sub(p1, p0), u)), vv, pd] });
    prev = { rho: rho1 }; pos = p1;
  }
  const bb = { minx: -1.5 * sh.D, maxx: (n + 1) * sh.D, miny: -(n + 1) * sh.D, maxy: (n + 1) * sh.D };
  const timeline = segs.map((s) => ({
    dur: s.dur, caption: s.caption,
    draw(ctx, u, canvas) {
      const [r, f, v, pd] = s.pose(u);
      const vw = view2d(canvas, bb);
      // part placed so that vertex v is at the finger f
      const com = G.add(f, G.rot(G.sub(c, v), r));
      poly(ctx, vw, placed(sh.rel, r, com), "#c9dbf6", "#2463c9");
      dot(ctx, vw, com, 3, "#d2322d");
      dot(ctx, vw, f, 5, "#1d2330");
      line(ctx, vw, f, G.add(f, G.scale(G.dir(pd), sh.D * 0.5)), "#1b7f3a", 2);
    },
  }));
  return {
    timeline,
    layout(g, el) {
      el("polygon", { points: part.vertices.map((p) => p.join(",")).join(" "), fill: "#c9dbf6", stroke: "#2463c9", "stroke-width": sh.D / 150 }, g);
      for (const v of d.stable_vertices) el("circle", { cx: v[0], cy: v[1], r: sh.D / 60, fill: "#6b7383" }, g);
      el("circle", { cx: d.final_vertex[0], cy: d.final_vertex[1], r: sh.D / 30, fill: "#1b7f3a", id: "final-vertex" }, g);
      el("circle", { cx: c[0], cy: c[1], r: sh.D / 50, fill: "#d2322d" }, g);
      const b = G.bounds(part.vertices);
      return b;
    },
  };
}

// ================================================================== traps
function trapRegions(d, D) {
  const W = d.track_width, P = d.parameters || {}, len = 2.5 * D;
  const rect = (x0, x1, y0, y1) => [[x0, y0], [x1, y0], [x1, y1], [x0, y1]];
  switch (d.kind) {
    case "balcony": return [rect(0, len, P.width, W)];
    case "reverse-balcony": return [rect(0, len, 0, P.width)];
    case "balcony-pair": return [rect(0, len, P.balcony.width, W), rect(len * 1.4, len * 2.4, 0, P.reverse_balcony.width)];
    case "gap": return [rect(0, P.length, 0, W)];
    case "canyon": return [rect(0, len, P.lower, P.upper)];
    case "slot": return [rect(0, P.length, P.lower, P.upper)];
    case "polygon": return [P.vertices];
    default: return (d.trap && d.trap.polygons) || [];
  }
}

function trapScene(d, part) {
  const sh = partShape(part), W = d.track_width;
  const regions = trapRegions(d, sh.D);
  const rb = regions.reduce((b, r) => G.union(b, G.bounds(r)), null) || { minx: 0, maxx: sh.D };
  const x0 = rb.minx - 1.5 * sh.D, x1 = rb.maxx + 1.5 * sh.D;
  const segs = [];
  for (const o of d.orientations) {
    const rho = Math.PI / 2 - o.orientation;
    const pts0 = placed(sh.rel, rho, [0, 0]);
    const lift = -Math.min(...pts0.map((p) => p[1]));
    const stop = o.fed ? x1 : Math.max(x0, o.falls_at);
    const caption = `orientation ${deg(o.orientation)}: ${o.fed ? "fed" : `rejected (falls at x = ${o.falls_at.toPrecision(3)})`}`;
    segs.push({ dur: 1.8, caption, fed: o.fed, pose: (u) => [rho, [x0 + (stop - x0) * u, lift], 1] });
    segs.push({ dur: 0.6, caption, fed: o.fed, pose: (u) => [rho + (o.fed ? 0 : 0.8 * u), [stop + (o.fed ? 0.3 * sh.D * u : 0), lift - (o.fed ? 0 : u * 0.5 * W)], o.fed ? 1 : 1 - u] });
  }
  const bb = { minx: x0 - 0.5 * sh.D, maxx: x1 + 0.5 * sh.D, miny: -0.7 * W, maxy: 1.2 * W };
  const timeline = segs.map((s) => ({
    dur: s.dur, caption: s.caption,
    draw(ctx, u, canvas) {
      const v = view2d(canvas, bb);
      poly(ctx, v, [[bb.minx, 0], [bb.maxx, 0], [bb.maxx, W], [bb.minx, W]], "#e9ecf1", null);
      for (const r of regions) poly(ctx, v, r, "#4a5262", null);
      line(ctx, v, [bb.minx, 0], [bb.maxx, 0], "#1d2330", 5);
      const [rho, c, alpha] = s.pose(u);
      ctx.globalAlpha = Math.max(0, alpha);
      poly(ctx, v, placed(sh.rel, rho, c), s.fed ? "#bfe5c9" : "#f3c7c4", s.fed ? "#1b7f3a" : "#b3261e");
      dot(ctx, v, c, 3, "#d2322d");
      ctx.globalAlpha = 1;
      ctx.fillStyle = "#6b7383"; ctx.fillText("railing (y = 0), parts move →", 10, canvas.height - 8);
    },
  }));
  return {
    timeline,
    layout(g, el) {
      el("rect", { x: bb.minx, y: 0, width: bb.maxx - bb.minx, height: W, fill: "#e9ecf1" }, g);
      for (const r of regions) el("polygon", { points: r.map((p) => p.join(",")).join(" "), fill: "#4a5262", class: "trap" }, g);
      el("line", { x1: bb.minx, y1: 0, x2: bb.maxx, y2: 0, stroke: "#1d2330", "stroke-width": W / 40 }, g);
      const fed = d.orientations.find((o) => o.fed);
      if (fed) {
        const rho = Math.PI / 2 - fed.orientation, pts0 = placed(sh.rel, rho, [0, 0]);
        const lift = -Math.min(...pts0.map((p) => p[1]));
        el("polygon", { points: placed(sh.rel, rho, [x0 + 0.6 * sh.D, lift]).map((p) => p.join(",")).join(" "), fill: "#bfe5c9", stroke: "#1b7f3a", "stroke-width": W / 200 }, g);
      }
      return { minx: bb.minx, maxx: bb.maxx, miny: -0.1 * W, maxy: 1.1 * W };
    },
  };
}

// ============================================================ polyhedral
function polyScene(device, d, part) {
  const c = part.center_of_mass;
  const verts = part.vertices.map((v) => [v[0] - c[0], v[1] - c[1], v[2] - c[2]]);
  const R = Math.max(...verts.map((v) => Math.hypot(...v)));
  const poses = [];
  let q = G.randomQuat(4242);
  poses.push({ q, caption: "unknown initial orientation" });
  if (device === "jaw3d") {
    d.steps.forEach((s, k) => {
      const last = k === d.steps.length - 1;
      const target = last ? d.final_orientation : (s.possible[0] && s.possible[0].orientation) || d.final_orientation;
      poses.push({ q: target, caption: `application ${k + 1}/${d.steps.length} (${s.kind}): ${s.possible.length} possible poses after` });
    });
  } else {
    let acc = q;
    const acts = d.actions || [];
    acts.forEach((a, k) => {
      acc = G.qnorm(G.qmul(a, acc));
      const last = k === acts.length - 1;
      poses.push({ q: last ? d.final_orientation : acc, caption: `fence ${k + 1}/${acts.length}${last ? ": final orientation (exact)" : " (schematic pose)"}` });
    });
  }
  const placeAt = (qq) => { // rotate, then rest on z = 0 against x = 0 (jaw frame)
    const m = G.qmat(qq), p = verts.map((v) => G.mv(m, v));
    const mx = Math.min(...p.map((v) => v[0])), mz = Math.min(...p.map((v) => v[2]));
    return p.map((v) => [v[0] - mx, v[1], v[2] - mz]);
  };
  const S = 2.2 * R;
  const planes = [];
  for (let i = 0; i <= 4; i++) {
    const t = -S + (2 * S * i) / 4;
    planes.push([[0, t, 0], [2 * S, t, 0]], [[i * S / 2, -S, 0], [i * S / 2, S, 0]]);
    planes.push([[0, t, 0], [0, t, 1.5 * S], "#e3b7b4"], [[0, -S, i * 1.5 * S / 4], [0, S, i * 1.5 * S / 4], "#e3b7b4"]);
  }
  const box = [];
  for (const x of [0, 2 * S]) for (const y of [-S, S]) for (const z of [0, 1.5 * S]) box.push([x, y, z]);
  const timeline = [];
  for (let k = 1; k < poses.length; k++) {
    const a = poses[k - 1].q, b = poses[k].q, cap = poses[k].caption;
    timeline.push({ dur: 0.9, caption: cap, draw(ctx, u, canvas) { drawPose(ctx, canvas, G.slerp(a, b, u)); } });
  }
  timeline.push({ dur: 1.2, caption: `oriented: final orientation (${device === "plates" ? "last fence's frame" : "jaw frame"}), facet ${d.final_face}`, draw(ctx, u, canvas) { drawPose(ctx, canvas, poses[poses.length - 1].q); } });
  function drawPose(ctx, canvas, qq) {
    const p = placeAt(qq);
    const tris = part.faces.map((f) => f.map((i) => p[i]));
    const view = G.fit3d(canvas, box, 0.05);
    G.draw3d(ctx, view, tris, planes);
    ctx.fillStyle = "#6b7383"; ctx.fillText(device === "plates" ? "plate (z = 0) and fence (x = 0) — drag to rotate" : "primary plane z = 0, secondary plane x = 0 — drag to rotate", 10, canvas.height - 8);
  }
  let current = null;
  return {
    timeline,
    redraw() { if (current) current(); },
    layout(g, el) {
      if (device === "plates" && d.plates) {
        let bb = null;
        for (const pl of d.plates) {
          const M = pl.frame_matrix, o = pl.origin;
          const w = (x, y) => { const p = [o[0] + M[0][0] * x + M[0][1] * y, o[1] + M[1][0] * x + M[1][1] * y]; return p; };
          const corners = [w(0, 0), w(pl.width, 0), w(pl.width, pl.length), w(0, pl.length)];
          el("polygon", { points: corners.map((p) => p.join(",")).join(" "), fill: "#e9ecf1", stroke: "#9aa6b8", "stroke-width": pl.width / 150, class: "plate" }, g);
          for (const f of pl.fences) {
            if (!f.points) continue;
            el("polyline", { points: f.points.map(([x, y]) => w(x, y).join(",")).join(" "), fill: "none", stroke: "#1d2330", "stroke-width": pl.width / 60, class: "fence" }, g);
          }
          bb = G.union(bb, G.bounds(corners));
        }
        return bb;
      }
      // jaw3d: the final pose seen from above (x, y) and from the side (x, z)
      const p = placeAt(d.final_orientation);
      const tris = part.faces.map((f) => f.map((i) => p[i]));
      for (const t of tris) el("polygon", { points: t.map((v) => `${v[0]},${v[1]}`).join(" "), fill: "#c9dbf6", stroke: "#9fb8e3", "stroke-width": R / 200 }, g);
      for (const t of tris) el("polygon", { points: t.map((v) => `${v[0] + 2.5 * R},${v[2]}`).join(" "), fill: "#c9dbf6", stroke: "#9fb8e3", "stroke-width": R / 200 }, g);
      el("line", { x1: 2.5 * R - 0.2 * R, y1: 0, x2: 5 * R, y2: 0, stroke: "#1d2330", "stroke-width": R / 30 }, g);
      el("line", { x1: 0, y1: -1.3 * R, x2: 0, y2: 1.3 * R, stroke: "#1d2330", "stroke-width": R / 30 }, g);
      return { minx: -0.3 * R, maxx: 5 * R, miny: -1.4 * R, maxy: 2.2 * R };
    },
  };
}

export function buildScene(device, d, part, transfer) {
  seed = 12345;
  if (device === "push" || device === "squeeze") return jawScene(device, d, part, transfer);
  if (device === "fences") return fencesScene(d, part, transfer);
  if (device === "pull") return pullScene(d, part);
  if (device === "trap") return trapScene(d, part);
  return polyScene(device, d, part);
}
