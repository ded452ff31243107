// VolumeFlies preview page: shows the server's current view and sends the
// illustrator's changes back as dotted keys (POST /api/set). Plain ES2020, no
// dependencies: the C++ server embeds this file. Every request carries the
// page's ?token=.
'use strict';

const token = new URLSearchParams(location.search).get('token') || '';
const tokenQuery = `?token=${encodeURIComponent(token)}`;
const $ = (id) => document.getElementById(id);
const SVGNS = 'http://www.w3.org/2000/svg';

let state = null;          // the last state the server sent
let initialCamera = null;  // the camera of the first state: "Reset view"
let pending = null;        // keys waiting for the next /api/set (merged)
let inflight = null;       // keys of the /api/set on the wire
let chain = Promise.resolve();
let busy = 0;
let renders = 0;
let layout = '';           // signature of the panel's controls
const marks = new Map();   // iso key -> function(value) moving the histogram marker

// ---------- small helpers ----------
function el(tag, attrs = {}, ...kids) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (v == null || v === false) continue;
    if (k === 'text') e.textContent = v;
    else if (k.startsWith('on')) e.addEventListener(k.slice(2), v);
    else e.setAttribute(k === 'cls' ? 'class' : k, v === true ? '' : String(v));
  }
  for (const c of kids) if (c != null) e.append(c);
  return e;
}
function svgEl(tag, attrs = {}, text = null) {
  const e = document.createElementNS(SVGNS, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, String(v));
  if (text != null) e.textContent = text;
  return e;
}
const clamp = (v, lo, hi) => Math.min(hi, Math.max(lo, v));
const round = (v, n = 4) => Math.round(v * 10 ** n) / 10 ** n;
const wrapDeg = (a) => round(((a % 360) + 360) % 360, 3);
function fmt(v) {
  if (typeof v !== 'number') return v == null ? '' : String(v);
  return Number.isInteger(v) ? String(v) : String(Number(v.toPrecision(6)));
}
// Text boxes of "iso" / "number or text" send a plain number as a number.
function textValue(s) {
  const t = s.trim();
  return /^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$/.test(t) ? Number(t) : t;
}

// ---------- status, progress, busy ----------
function showStatus(text, kind = 'ok') {
  const s = $('status');
  s.textContent = text;
  s.className = kind;
  delete s.dataset.paths;
}
const showError = (msg) => showStatus(msg, 'error');
function showRender() {
  const r = (state && state.render) || {};
  let t = `${Number(r.seconds || 0).toFixed(2)} s · ${r.dots ?? '?'} dots`;
  if (Array.isArray(r.rerun) && r.rerun.length) t += ` · re-ran ${r.rerun.join(', ')}`;
  showStatus(t);
}
function showPaths(verb, list) {
  showStatus(`${verb}: ${list.join(', ')}`);
  $('status').dataset.paths = JSON.stringify(list);
}
function setBusy(d) {
  busy += d;
  document.body.dataset.busy = busy > 0 ? '1' : '0';
}
function showProgress(p) {
  const row = $('progress-row'), bar = $('progress');
  if (!p || p.done) { row.className = 'idle'; return; }
  row.className = '';
  if (typeof p.fraction === 'number') bar.value = clamp(p.fraction, 0, 1);
  else bar.removeAttribute('value');
  $('progress-label').textContent = p.label || '';
}

// ---------- the API, strictly one request after another ----------
async function api(path, body) {
  const opts = body === undefined ? { cache: 'no-store' }
    : { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) };
  const r = await fetch(`/api/${path}${tokenQuery}`, opts);
  const text = await r.text();
  let data = null;
  try { data = JSON.parse(text); } catch (_) { /* not JSON */ }
  if (!r.ok) {
    const e = new Error((data && data.error) || `${path}: HTTP ${r.status} ${text.slice(0, 120)}`.trim());
    e.status = r.status;
    throw e;
  }
  return data;
}
function serial(task) {
  const run = async () => {
    setBusy(1);
    try { await task(); } catch (e) { showError(e.message); } finally { setBusy(-1); }
  };
  chain = chain.then(run, run);
  return chain;
}
function queueSet(map) {
  if (pending) { Object.assign(pending, map); return; }
  pending = { ...map };
  serial(async () => {
    inflight = pending;
    pending = null;
    if ($('status').className === 'error') showStatus('rendering…', 'wait');
    else $('status').className = 'busy';
    try {
      applyState(await api('set', { set: inflight }));
      await loadView();
      showRender();
    } catch (e) {
      showError(e.message);
      resetFeedback();
      if (state) updateControls(state, true);   // controls back to what is drawn
    } finally {
      inflight = null;
      showProgress(null);
    }
  });
}
// The camera the user is looking for: the state's, with queued changes on top.
function camera() {
  const c = { ...((state && state.camera) || { azimuth: 0, elevation: 0, zoom: 1 }) };
  for (const src of [inflight, pending]) {
    if (!src) continue;
    for (const k of ['azimuth', 'elevation', 'zoom']) if (src[`camera.${k}`] !== undefined) c[k] = src[`camera.${k}`];
  }
  return c;
}

// ---------- the picture ----------
async function loadView() {
  const n = renders + 1;
  // The picture split by place (lib/preview/tiled_svg.h): the exact SVG's
  // marks, which Chromium paints in less than half the time.
  const r = await fetch(`/api/view-tiled.svg${tokenQuery}&v=${n}`, { cache: 'no-store' });
  const text = await r.text();
  if (!r.ok) throw new Error(`view-tiled.svg: HTTP ${r.status} ${text.slice(0, 120)}`);
  const exact = { camera: state && state.camera ? { ...state.camera } : null, upAt: timing.upAt };
  // HTML's parser, a third of the time of DOMParser's XML one (10 ms
  // against 34 for the demo's); it reads SVG's self-closing tags and camel-
  // case names as SVG does.
  const start = text.indexOf('<svg');
  const tpl = document.createElement('template');
  tpl.innerHTML = start >= 0 ? text.slice(start) : '';
  const svg = tpl.content.firstElementChild;
  if (!(svg instanceof SVGSVGElement)) throw new Error('view-tiled.svg: not an SVG document');
  const vb = (svg.getAttribute('viewBox') || '').split(/[\s,]+/).map(Number);
  svg.dataset.aspect = vb.length === 4 && vb[2] > 0 && vb[3] > 0 ? vb[2] / vb[3] : 1;
  svg.removeAttribute('width');
  svg.removeAttribute('height');
  const page = $('page');
  for (const old of page.querySelectorAll('svg')) old.remove();
  page.prepend(svg);
  page.style.transform = '';
  fitView();
  renders = n;
  $('view').dataset.renders = String(n);
  // The marks for the next move, read once the SVG is in (they wait for the
  // picture, not the picture for them); during a drag they are the newest
  // base to turn.
  loadMarks(n).then((m) => {
    if (!m || n !== renders) return;
    // The first drag's first frame would run the drawing code cold (five
    // times slower): run it once now, on the hidden canvas.
    const cold = !fast.marks;
    fast.marks = m;
    if (cold && !fast.shown) drawFast(m.camera, false);
  });
  // The canvas goes unless the camera moved on since, or a newer camera is on
  // its way. Chromium keeps showing the frame with the canvas until the SVG's
  // tiles are painted, so the swap shows no blank page.
  const held = drag && drag.sent === `${drag.dx},${drag.dy}`;  // still where this was asked
  const after = (!drag || held) && !pending && fast.shown;
  if (after) hideFast();
  exact.svgAt = performance.now();
  markPaint(page, `view-${n}`, (t) => {
    exact.shownAt = t;
    if (after) timing.exact.push(exact);
  });
}
// When each SVG reached the screen, for the browser test: Chromium paints it
// tile by tile after it is in the page (0.07-0.1 s for the demo's), so the
// time it is inserted says little. A 1-pixel transparent image put in
// beside it is painted in the same frame, and Element Timing tells that
// frame's time.
const paintMark = { img: null, wait: new Map() };
function setupPaintTiming() {
  if (typeof PerformanceObserver !== 'function' || !(PerformanceObserver.supportedEntryTypes || []).includes('element')) return;
  new PerformanceObserver((list) => {
    for (const e of list.getEntries()) {
      const done = paintMark.wait.get(e.identifier);
      paintMark.wait.delete(e.identifier);
      if (done) done(e.renderTime || e.loadTime);
    }
  }).observe({ type: 'element' });
  const c = document.createElement('canvas');
  c.width = c.height = 1;
  c.toBlob((b) => {
    const img = new Image();
    img.src = URL.createObjectURL(b);
    img.decode().then(() => { paintMark.img = img; }, () => {});
  });
}
function markPaint(page, id, done) {
  if (!paintMark.img) return;
  const img = paintMark.img.cloneNode();
  img.className = 'paint-mark';
  img.alt = '';
  img.setAttribute('elementtiming', id);
  paintMark.wait.set(id, done);
  // A marker removed before its frame never reports: forget the oldest.
  if (paintMark.wait.size > 8) paintMark.wait.delete(paintMark.wait.keys().next().value);
  for (const old of page.querySelectorAll('.paint-mark')) old.remove();
  page.append(img);
}
// Size the drawing's page to the largest box of its aspect that fits.
function fitView() {
  const view = $('view'), page = $('page'), svg = page.querySelector('svg');
  const a = Number(svg ? svg.dataset.aspect : fast.marks ? fast.marks.width / fast.marks.height : 1) || 1;
  const W = view.clientWidth - 24, H = view.clientHeight - 24;
  const w = Math.max(10, Math.min(W, H * a));
  page.style.width = `${w}px`;
  page.style.height = `${w / a}px`;
}
function resetFeedback() {
  $('page').style.transform = '';
  hideFast();
}
function showCamera() {
  const c = camera();
  $('readout').textContent = `azimuth ${fmt(round(c.azimuth, 1))}° · elevation ${fmt(round(c.elevation, 1))}° · zoom ${fmt(round(c.zoom, 3))}`;
}
const nextFrame = () => new Promise((r) => requestAnimationFrame(() => setTimeout(r, 0)));

// ---------- the picture while the camera moves ----------
// Chromium takes a tenth or two of a second to paint the SVG of a few ten
// thousand dots, and the server about a tenth to redraw it, so a drag drawn
// by the server lags the hand. Instead the page keeps the picture's marks
// (GET /api/marks.bin: positions, depths, sizes, colours and the camera;
// lib/preview/marks_binary.h), turns them itself to the camera the pointer
// asks for and stamps them on a canvas over the picture, each animation
// frame, in milliseconds; the server draws the exact SVG when the motion
// stops (the pointer let go, or held still for 150 ms) and it replaces the
// canvas. The turned marks are the old view's: parts that come into sight
// stay empty until then, as in ParaView's or 3D Slicer's interactive level
// of detail.
const fast = { marks: null, shown: false, wanted: null, frame: 0, image: null, moves: [] };
// For the browser test: when each pointer move reached the screen, and
// each release its exact SVG.
const timing = { frames: [], exact: [], upAt: 0 };
window.__vfPreview = { timing, hasMarks: () => !!fast.marks, decodeMarks: (b) => decodeMarks(b),
  projectMarks: (m, c) => projectMarks(m, c) };

function decodeMarks(buf) {
  const dv = new DataView(buf);
  const magic = buf.byteLength >= 176 ? String.fromCharCode(...new Uint8Array(buf, 0, 4)) : '';
  if (magic !== 'VFMK' || dv.getUint32(4, true) !== 1) throw new Error('marks.bin: not version 1 of the format');
  const M = dv.getUint32(8, true), P = dv.getUint32(12, true);
  if (buf.byteLength !== 176 + 16 * M + 8 * P) throw new Error(`marks.bin: ${buf.byteLength} bytes for ${M} marks and ${P} points`);
  const f = (o) => dv.getFloat64(o, true);
  let o = 176;
  const take = (T, n) => { const a = new T(buf, o, n); o += 4 * n; return a; };
  const m = {
    M, P, perspective: (dv.getUint32(16, true) & 1) === 1,
    width: f(24), height: f(32), clip: { x: f(40), y: f(48), w: f(56), h: f(64) },
    scale: f(72), distance: f(80), pivot: { x: f(88), y: f(96), depth: f(104) },
    camera: { azimuth: f(112), elevation: f(120), roll: f(128), zoom: f(136) },
    background: [f(144), f(152), f(160), f(168)],
  };
  m.size = take(Float32Array, M);
  m.depth = take(Float32Array, M);
  m.rgba = take(Uint32Array, M);
  m.kindCount = take(Uint32Array, M);
  m.xy = take(Float32Array, 2 * P);
  // Each point once as a vector from the pivot in the patient frame (the
  // frame the camera angles are given in), so a frame is three dot products
  // a point. The camera model is lib/view/camera.cpp's.
  const { r, u, f: fw } = cameraBasis(m.camera);
  const cx = m.clip.x + m.clip.w / 2, cy = m.clip.y + m.clip.h / 2;
  const pk = m.perspective ? m.distance / m.pivot.depth : 1;
  m.pivotEye = [(m.pivot.x - cx) / (m.scale * pk), (cy - m.pivot.y) / (m.scale * pk), m.pivot.depth];
  const [px, py, pd] = m.pivotEye, xy = m.xy;
  const rel = m.rel = new Float32Array(3 * P);
  m.k0 = new Float32Array(M);
  m.first = new Uint32Array(M);
  for (let i = 0, p = 0; i < M; i++) {
    const n = m.kindCount[i] >>> 2, depth = m.depth[i], k = m.perspective ? m.distance / depth : 1, s = 1 / (m.scale * k);
    m.k0[i] = k;
    m.first[i] = p;
    const Z = depth - pd;
    for (let j = 0; j < n; j++, p++) {
      const X = (xy[2 * p] - cx) * s - px, Y = (cy - xy[2 * p + 1]) * s - py;
      rel[3 * p] = X * r[0] + Y * u[0] + Z * fw[0];
      rel[3 * p + 1] = X * r[1] + Y * u[1] + Z * fw[1];
      rel[3 * p + 2] = X * r[2] + Y * u[2] + Z * fw[2];
    }
  }
  return m;
}
// Camera::Camera's right, up and forward, in the patient frame.
function cameraBasis(c) {
  const az = c.azimuth * Math.PI / 180, el = c.elevation * Math.PI / 180;
  const f = [-Math.sin(az) * Math.cos(el), Math.cos(az) * Math.cos(el), -Math.sin(el)];
  let up = [0, 0, 1];
  if (Math.abs(f[2]) > 0.999) up = [0, Math.cos(az) * (el > 0 ? 1 : -1), 0];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  let r = cross(f, up);
  const n = Math.hypot(...r) || 1;
  r = r.map((v) => v / n);
  let u = cross(r, f);
  const roll = (c.roll || 0) * Math.PI / 180;
  if (roll) {
    const r2 = r.map((v, i) => v * Math.cos(roll) + u[i] * Math.sin(roll));
    u = u.map((v, i) => v * Math.cos(roll) - r[i] * Math.sin(roll));
    r = r2;
  }
  return { r, u, f };
}
// The marks' points (drawing coordinates) and each mark's scale, seen from
// camera `c`, the pivot kept where it is on the page.
function projectMarks(m, c) {
  const b = cameraBasis({ ...m.camera, ...c });
  const zoom = (c.zoom || m.camera.zoom) / m.camera.zoom, s = m.scale * zoom;
  const cx = m.clip.x + m.clip.w / 2, cy = m.clip.y + m.clip.h / 2;
  const [px, py, pd] = m.pivotEye;
  const x = new Float32Array(m.P), y = new Float32Array(m.P), k = new Float32Array(m.P);
  const { r, u, f } = b, rel = m.rel;
  for (let p = 0; p < m.P; p++) {
    const a = rel[3 * p], bb = rel[3 * p + 1], g = rel[3 * p + 2];
    const X = a * r[0] + bb * r[1] + g * r[2] + px, Y = a * u[0] + bb * u[1] + g * u[2] + py;
    const kk = m.perspective ? m.distance / (a * f[0] + bb * f[1] + g * f[2] + pd) : 1;
    x[p] = cx + X * s * kk;
    y[p] = cy - Y * s * kk;
    k[p] = kk > 0 ? kk * zoom : NaN;  // behind the eye: not drawn
  }
  return { x, y, k };
}
function drawFast(c, show = true) {
  const m = fast.marks, canvas = $('fast');
  const page = $('page');
  const W = Math.max(1, Math.round(page.clientWidth * devicePixelRatio)), H = Math.max(1, Math.round(page.clientHeight * devicePixelRatio));
  if (canvas.width !== W || canvas.height !== H) { canvas.width = W; canvas.height = H; fast.image = null; }
  const ctx = canvas.getContext('2d');
  if (!fast.image) fast.image = ctx.createImageData(W, H);
  const img = fast.image, px = img.data, px32 = new Uint32Array(px.buffer);
  const bg = m.background;
  const paper = bg[3] > 0 ? [bg[0], bg[1], bg[2]].map((v) => Math.round(v * 255)) : [255, 255, 255];
  px32.fill((255 << 24 | paper[2] << 16 | paper[1] << 8 | paper[0]) >>> 0);
  const q = projectMarks(m, c);
  const ppp = W / m.width;  // canvas pixels a point
  const x0c = Math.max(0, Math.floor(m.clip.x * ppp)), y0c = Math.max(0, Math.floor(m.clip.y * ppp));
  const x1c = Math.min(W, Math.ceil((m.clip.x + m.clip.w) * ppp)), y1c = Math.min(H, Math.ceil((m.clip.y + m.clip.h) * ppp));
  const lines = [];
  for (let i = 0; i < m.M; i++) {
    const p = m.first[i], kind = m.kindCount[i] & 3, scale = q.k[p] / m.k0[i];
    if (!(scale > 0)) continue;
    if (kind !== 0) { lines.push(i); continue; }
    const col = m.rgba[i], alpha = (col >>> 24) / 255;
    const cr = col & 255, cg = (col >>> 8) & 255, cb = (col >>> 16) & 255;
    const fx = q.x[p] * ppp, fy = q.y[p] * ppp, rad = m.size[i] * scale * ppp;
    if (rad < 0.7) {
      // Below a pixel: one pixel with the disc's area as its cover.
      const X = Math.floor(fx), Y = Math.floor(fy);
      if (X < x0c || Y < y0c || X >= x1c || Y >= y1c) continue;
      const a = Math.min(1, Math.PI * rad * rad) * alpha, o = 4 * (Y * W + X);
      px[o] += (cr - px[o]) * a; px[o + 1] += (cg - px[o + 1]) * a; px[o + 2] += (cb - px[o + 2]) * a;
      continue;
    }
    const xa = Math.max(x0c, Math.floor(fx - rad - 0.5)), xb = Math.min(x1c - 1, Math.ceil(fx + rad + 0.5));
    const ya = Math.max(y0c, Math.floor(fy - rad - 0.5)), yb = Math.min(y1c - 1, Math.ceil(fy + rad + 0.5));
    for (let Y = ya; Y <= yb; Y++) {
      const dy = Y + 0.5 - fy;
      for (let X = xa; X <= xb; X++) {
        const dx = X + 0.5 - fx;
        let cover = rad + 0.5 - Math.sqrt(dx * dx + dy * dy);
        if (cover <= 0) continue;
        if (cover > 1) cover = 1;
        const a = cover * alpha, o = 4 * (Y * W + X);
        px[o] += (cr - px[o]) * a; px[o + 1] += (cg - px[o + 1]) * a; px[o + 2] += (cb - px[o + 2]) * a;
      }
    }
  }
  ctx.putImageData(img, 0, 0);
  if (lines.length) {
    ctx.save();
    ctx.beginPath();
    ctx.rect(x0c, y0c, x1c - x0c, y1c - y0c);
    ctx.clip();
    ctx.lineCap = 'round';
    ctx.lineJoin = 'round';
    for (const i of lines) {
      const p = m.first[i], n = m.kindCount[i] >>> 2, kind = m.kindCount[i] & 3, col = m.rgba[i];
      const css = `rgba(${col & 255},${(col >>> 8) & 255},${(col >>> 16) & 255},${((col >>> 24) / 255).toFixed(3)})`;
      ctx.beginPath();
      for (let j = 0; j < n; j++) ctx[j ? 'lineTo' : 'moveTo'](q.x[p + j] * ppp, q.y[p + j] * ppp);
      if (kind === 2) { ctx.closePath(); ctx.fillStyle = css; ctx.fill(); } else {
        ctx.lineWidth = m.size[i] * (q.k[p] / m.k0[i]) * ppp;
        ctx.strokeStyle = css;
        ctx.stroke();
      }
    }
    ctx.restore();
  }
  if (show && !fast.shown) { canvas.hidden = false; fast.shown = true; }
}
// Draw camera `c` at the next animation frame (one frame however many moves).
function wantFast(c) {
  fast.wanted = c;
  fast.moves.push(performance.now());
  if (fast.frame) return;
  fast.frame = requestAnimationFrame(() => {
    fast.frame = 0;
    const cam = fast.wanted, moves = fast.moves;
    fast.moves = [];
    const t0 = performance.now();
    drawFast(cam);
    const drawMs = performance.now() - t0;
    $('view').dataset.fastCamera = JSON.stringify(cam);
    setTimeout(() => {
      const at = performance.now();
      timing.frames.push({ camera: cam, at, drawMs, latencies: moves.map((t) => at - t) });
      if (timing.frames.length > 10000) timing.frames.splice(0, 5000);
    }, 0);
  });
}
function hideFast() {
  if (fast.frame) { cancelAnimationFrame(fast.frame); fast.frame = 0; }
  fast.moves = [];
  $('fast').hidden = true;
  fast.shown = false;
}
// The marks of render n (null from a server without them, an older one or
// the mock: the page then tilts or scales the picture itself).
async function loadMarks(n) {
  try {
    const r = await fetch(`/api/marks.bin${tokenQuery}&v=${n}`, { cache: 'no-store' });
    return r.ok ? decodeMarks(await r.arrayBuffer()) : null;
  } catch (e) {
    console.warn(`marks.bin: ${e.message}`);
    return null;
  }
}
// The feedback while the camera moves: the turned marks, or without them
// the picture itself tilted or scaled.
function feedback(c, css) {
  $('page').style.transform = fast.marks ? '' : css;
  if (fast.marks) wantFast(c);
}

// Drag orbits (0.5°/px; /api/set when let go or held still for 150 ms); the
// wheel zooms (×1.1 a notch, /api/set 250 ms after the last notch).
let drag = null;
function setupOrbit() {
  const view = $('view');
  const target = () => ({ ...drag.from,
    azimuth: wrapDeg(drag.from.azimuth - drag.dx * 0.5),
    elevation: round(clamp(drag.from.elevation + drag.dy * 0.5, -89, 89), 3) });
  const send = () => {
    const c = target();
    // Grab-and-turn: dragging right turns the front of the object to the right.
    queueSet({ 'camera.azimuth': c.azimuth, 'camera.elevation': c.elevation });
    showCamera();
  };
  view.addEventListener('mousedown', (e) => {
    if (e.button !== 0) return;
    e.preventDefault();
    drag = { x: e.clientX, y: e.clientY, dx: 0, dy: 0, from: camera(), idle: null, sent: null };
    view.classList.add('dragging');
  });
  window.addEventListener('mousemove', (e) => {
    if (!drag) return;
    drag.dx = e.clientX - drag.x;
    drag.dy = e.clientY - drag.y;
    feedback(target(), `perspective(1500px) rotateY(${clamp(drag.dx * 0.15, -30, 30)}deg) rotateX(${clamp(-drag.dy * 0.15, -30, 30)}deg)`);
    clearTimeout(drag.idle);
    drag.idle = setTimeout(() => {
      if (!drag || Math.abs(drag.dx) + Math.abs(drag.dy) < 3) return;
      drag.sent = `${drag.dx},${drag.dy}`;
      send();
    }, 150);
  });
  window.addEventListener('mouseup', () => {
    if (!drag) return;
    timing.upAt = performance.now();
    clearTimeout(drag.idle);
    const moved = Math.abs(drag.dx) + Math.abs(drag.dy) >= 3, again = drag.sent !== `${drag.dx},${drag.dy}`;
    view.classList.remove('dragging');
    if (moved && again) send();
    drag = null;
    if (!moved) resetFeedback();
    else if (!again && !pending && !inflight) resetFeedback();  // held still: its SVG is already in
  });
  let factor = 1, timer = null;
  view.addEventListener('wheel', (e) => {
    e.preventDefault();
    const notches = e.deltaMode === 1 ? e.deltaY / 3 : e.deltaMode === 2 ? e.deltaY : e.deltaY / 100;
    factor *= 1.1 ** -clamp(notches, -5, 5);
    const c = camera();
    feedback({ ...c, zoom: c.zoom * factor }, `scale(${factor})`);
    clearTimeout(timer);
    timer = setTimeout(() => {
      const z = round(camera().zoom * factor, 4);
      factor = 1;
      queueSet({ 'camera.zoom': z });
      showCamera();
    }, 250);
  }, { passive: false });
  window.addEventListener('resize', () => { fitView(); if (fast.shown && fast.wanted) wantFast(fast.wanted); });
}

// ---------- light ----------
function lightVector() {
  const az = Number($('light-az').value) * Math.PI / 180, el = Number($('light-el').value) * Math.PI / 180;
  return [round(Math.cos(el) * Math.sin(az)), round(Math.sin(el)), round(Math.cos(el) * Math.cos(az))];
}
function showLightAngles() {
  $('light-az-out').textContent = `${$('light-az').value}°`;
  $('light-el-out').textContent = `${$('light-el').value}°`;
}
function setupLight() {
  for (const id of ['light-az', 'light-el']) {
    $(id).addEventListener('input', showLightAngles);
    $(id).addEventListener('change', () => queueSet({ 'light.directions': lightVector(), 'light.space': 'camera' }));
  }
  $('light-eye').addEventListener('click', () => {
    $('light-az').value = 0;
    $('light-el').value = 0;
    showLightAngles();
    queueSet({ 'light.directions': [0, 0, 1], 'light.space': 'camera' });
  });
}
function updateLight(light) {
  const d = light && light.direction;
  const note = $('light-note');
  if (!light || !Array.isArray(d)) { note.textContent = 'at the eye (scene default)'; return; }
  note.textContent = light.in_camera === false ? 'scene light is in patient axes; the sliders set camera axes' : '';
  if (light.in_camera === false || document.activeElement === $('light-az') || document.activeElement === $('light-el')) return;
  const n = Math.hypot(d[0], d[1], d[2]) || 1;
  $('light-el').value = Math.round(Math.asin(clamp(d[1] / n, -1, 1)) * 180 / Math.PI);
  $('light-az').value = Math.round(Math.atan2(d[0], d[2]) * 180 / Math.PI);
  showLightAngles();
}

// ---------- parameters ----------
function tooltip(p) {
  const lines = [];
  if (p.help) lines.push(p.help);
  lines.push(`default: ${p.default === '' || p.default == null ? '—' : p.default}`);
  if (p.min != null || p.max != null) lines.push(`range: ${p.min ?? '−∞'} … ${p.max ?? '∞'}`);
  lines.push(p.key);
  return lines.join('\n');
}
function paramRow(p, vol) {
  const title = tooltip(p);
  const send = (v) => queueSet({ [p.key]: v });
  const ctl = el('div', { cls: 'ctl' });
  const numeric = p.type === 'float' || p.type === 'int';
  if (numeric && p.min != null && p.max != null) {
    const step = p.type === 'int' ? 1 : (p.max - p.min) / 200 || 'any';
    const range = el('input', { type: 'range', min: p.min, max: p.max, step, 'data-key': p.key, title });
    const num = el('input', { type: 'number', min: p.min, max: p.max, step: p.type === 'int' ? 1 : 'any', 'data-key': p.key, title });
    range.addEventListener('input', () => { num.value = fmt(Number(range.value)); });
    range.addEventListener('change', () => send(Number(range.value)));
    num.addEventListener('change', () => {
      const v = Number(num.value);
      if (num.value.trim() === '' || !Number.isFinite(v)) { showError(`${p.name}: not a number`); return; }
      range.value = v;
      send(v);
    });
    ctl.append(range, num);
  } else if (numeric) {
    const num = el('input', { type: 'number', min: p.min, max: p.max, step: p.type === 'int' ? 1 : 'any', 'data-key': p.key, title });
    num.addEventListener('change', () => {
      const v = Number(num.value);
      if (num.value.trim() === '' || !Number.isFinite(v)) { showError(`${p.name}: not a number`); return; }
      send(v);
    });
    ctl.append(num);
  } else if (p.type === 'bool') {
    const box = el('input', { type: 'checkbox', 'data-key': p.key, title });
    box.addEventListener('change', () => send(box.checked));
    ctl.append(box);
  } else {
    const loose = p.type === 'iso' || p.type === 'number or text';
    const text = el('input', { type: 'text', 'data-key': p.key, title, spellcheck: 'false' });
    text.addEventListener('change', () => send(loose ? textValue(text.value) : text.value));
    ctl.append(text);
    if (p.type === 'iso' && vol) {
      const hist = histogram(p, vol, text, send);
      text.addEventListener('input', () => hist.mark(text.value));
      marks.set(p.key, hist.mark);
      return el('div', { cls: 'param iso' }, el('label', { text: p.name, title }), ctl, hist.node);
    }
  }
  return el('div', { cls: 'param' }, el('label', { text: p.name, title }), ctl);
}
// An iso-value as data value: raw number, "N%" of the range, "N normalised".
function isoNumber(v, vol) {
  if (typeof v === 'number') return v;
  // A name from the histogram (iso = "otsu", "otsu:2", "suggested:1").
  const named = /^\s*(otsu|suggested)\s*(?::\s*(\d+))?\s*$/i.exec(String(v ?? ''));
  if (named) {
    // "otsu" alone is the background | first tissue boundary (otsu_outer).
    if (named[1].toLowerCase() === 'otsu' && !named[2]) return vol.otsu_outer ? vol.otsu_outer.value : NaN;
    const list = named[1].toLowerCase() === 'otsu' ? vol.otsu : vol.suggestions;
    const s = (list || [])[Number(named[2] || 1) - 1];
    return s ? s.value : NaN;
  }
  const m = /^\s*([-+]?[\d.]+(?:e[-+]?\d+)?)\s*(%|normali[sz]ed)?\s*$/i.exec(String(v ?? ''));
  if (!m) return NaN;
  const x = Number(m[1]);
  if (!m[2]) return x;
  return vol.lo + (m[2] === '%' ? x / 100 : x) * (vol.hi - vol.lo);
}
// The volume's histogram (log counts), the iso marked, suggestions clickable.
function histogram(p, vol, input, send) {
  const W = 300, H = 48, counts = vol.histogram || [];
  const span = vol.hi - vol.lo || 1;
  const xOf = (v) => clamp((v - vol.lo) / span, 0, 1) * W;
  const svg = svgEl('svg', { viewBox: `0 0 ${W} ${H + 12}`, class: 'hist', role: 'img' });
  svg.append(svgEl('title', {}, `${vol.name}: ${fmt(vol.lo)} … ${fmt(vol.hi)} (log counts)`));
  const top = Math.log1p(Math.max(1, ...counts));
  const bw = W / Math.max(1, counts.length);
  counts.forEach((c, i) => {
    const h = (Math.log1p(c) / top) * H;
    svg.append(svgEl('rect', { x: i * bw, y: H - h, width: Math.max(0.5, bw - 0.5), height: h, class: 'bar' }));
  });
  svg.append(svgEl('line', { x1: 0, x2: W, y1: H + 0.5, y2: H + 0.5, class: 'axis' }));
  const choose = (v) => { input.value = fmt(v); mark(v); send(v); };
  const buttons = el('div', { cls: 'suggestions' });
  for (const s of vol.suggestions || []) {
    const x = xOf(s.value);
    const tick = svgEl('path', { d: `M${x} ${H + 1}l-4 9h8z`, class: 'tick' });
    tick.append(svgEl('title', {}, `${fmt(s.value)}: ${s.label}`));
    tick.addEventListener('click', () => choose(s.value));
    svg.append(tick);
    const short = String(s.label || '').split(/\s*\(/)[0];
    buttons.append(el('button', { type: 'button', cls: 'sugg', title: `${s.label} — set ${p.name} to ${fmt(s.value)}`,
      'data-value': s.value, text: `${short ? short + ': ' : ''}${fmt(round(s.value, 2))}`, onclick: () => choose(s.value) }));
  }
  const marker = svgEl('line', { y1: 0, y2: H, class: 'iso-mark' });
  svg.append(marker);
  function mark(v) {
    const x = isoNumber(v, vol);
    marker.style.display = Number.isFinite(x) ? '' : 'none';
    if (Number.isFinite(x)) { marker.setAttribute('x1', xOf(x)); marker.setAttribute('x2', xOf(x)); }
  }
  mark(p.value);
  const scale = el('div', { cls: 'scale' }, el('span', { text: fmt(round(vol.lo, 2)) }),
    el('span', { text: vol.name }), el('span', { text: fmt(round(vol.hi, 2)) }));
  return { node: el('div', { cls: 'histogram' }, svg, scale, buttons), mark };
}

// ---------- swarm panels ----------
function volumeOf(swarm, s) {
  const vols = s.volumes || [];
  return vols.find((v) => v.name === swarm.volume) || vols[0] || null;
}
function signature(s) {
  return JSON.stringify((s.swarms || []).map((w) => [w.name, w.volume, w.visualiser && w.visualiser.type,
    ((w.visualiser && w.visualiser.params) || []).map((p) => [p.key, p.type, p.min, p.max]),
    (w.script || []).map((st) => [st.type, (st.params || []).map((p) => [p.key, p.type, p.min, p.max])])]));
}
function headingText(w) {
  return `${Number(w.flies ?? 0).toLocaleString('en')} flies · ${Number(w.marks ?? 0).toLocaleString('en')} marks`;
}
function buildPanels(s) {
  const open = new Map();
  for (const d of document.querySelectorAll('#swarms details')) open.set(d.dataset.id, d.open);
  marks.clear();
  const box = $('swarms');
  box.replaceChildren();
  for (const w of s.swarms || []) {
    const vol = volumeOf(w, s);
    const vis = w.visualiser || { type: '?', params: [] };
    const fs = el('fieldset', { cls: 'swarm', 'data-swarm': w.name },
      el('legend', {}, el('span', { cls: 'name', text: w.name }), ' ', el('span', { cls: 'counts', text: headingText(w) })));
    const visSec = el('div', { cls: 'section vis' },
      el('h3', {}, `Drawing · ${vis.type}`, el('small', { text: 'redraws only: quick' })));
    for (const p of vis.params || []) visSec.append(paramRow(p, vol));
    if (!(vis.params || []).length) visSec.append(el('p', { cls: 'none', text: 'no parameters' }));
    const scrSec = el('div', { cls: 'section script' },
      el('h3', {}, 'Script', el('small', { text: 'changes re-run the script: slower' })));
    for (const st of w.script || []) {
      const params = st.params || [];
      const id = `${w.name}:${st.step}:${st.type}`;
      const d = el('details', { 'data-id': id, open: open.has(id) ? open.get(id) : params.some((p) => p.type === 'iso') },
        el('summary', { text: `${st.step}. ${st.type}` }));
      for (const p of params) d.append(paramRow(p, vol));
      if (!params.length) d.append(el('p', { cls: 'none', text: 'no parameters' }));
      scrSec.append(d);
    }
    fs.append(visSec, scrSec);
    box.append(fs);
  }
}
function allParams(s) {
  const out = [];
  for (const w of s.swarms || []) {
    out.push(...(((w.visualiser || {}).params) || []));
    for (const st of w.script || []) out.push(...(st.params || []));
  }
  return out;
}
function updateControls(s, force = false) {
  for (const p of allParams(s)) {
    if (pending && p.key in pending) continue;   // a newer value is on its way
    for (const input of document.querySelectorAll(`[data-key="${CSS.escape(p.key)}"]`)) {
      if (!force && input === document.activeElement && input.type !== 'range' && input.type !== 'checkbox') continue;
      if (input.type === 'checkbox') input.checked = !!p.value;
      else if (input.type === 'range') input.value = Number(p.value);
      else input.value = fmt(p.value);
    }
    if (marks.has(p.key)) marks.get(p.key)(p.value);
  }
  for (const w of s.swarms || []) {
    const fs = document.querySelector(`fieldset.swarm[data-swarm="${CSS.escape(w.name)}"] .counts`);
    if (fs) fs.textContent = headingText(w);
  }
}
function applyState(s) {
  if (!s || !Array.isArray(s.swarms)) throw new Error('the server sent a state without swarms');
  state = s;
  if (!initialCamera && s.camera) initialCamera = { ...s.camera };
  const sig = signature(s);
  if (sig !== layout) { buildPanels(s); layout = sig; }
  updateControls(s);
  updateLight(s.light);
  showCamera();
  $('scene-name').textContent = s.scene ? `— ${s.scene}` : '';
  $('save').title = `Write ${s.tuned || 'the tuned scene'} beside the original`;
  document.title = `${s.scene || 'scene'} · VolumeFlies preview`;
}

// ---------- buttons and the event stream ----------
function setupButtons() {
  let overwrite = false, timer = null;
  const disarm = () => { overwrite = false; $('save').textContent = 'Save'; };
  $('save').addEventListener('click', () => serial(async () => {
    try {
      const r = await api('save', overwrite ? { overwrite: true } : {});
      disarm();
      showPaths('Saved', [r.path]);
    } catch (e) {
      if (!overwrite && (e.status === 409 || /exist/i.test(e.message))) {
        overwrite = true;
        $('save').textContent = 'Overwrite';
        clearTimeout(timer);
        timer = setTimeout(disarm, 10000);
        showError(`${e.message} — click Overwrite to replace it`);
      } else { disarm(); showError(e.message); }
    }
  }));
  $('export').addEventListener('click', () => serial(async () => {
    showStatus('exporting…', 'wait');
    const r = await api('export', {});
    showPaths('Exported', r.files || []);
  }));
  $('reset-view').addEventListener('click', () => {
    if (!initialCamera) return;
    queueSet({ 'camera.azimuth': initialCamera.azimuth, 'camera.elevation': initialCamera.elevation,
               'camera.zoom': initialCamera.zoom });
    showCamera();
  });
}
function startEvents() {
  if (typeof EventSource !== 'function') return;
  let es;
  try { es = new EventSource(`/api/events${tokenQuery}`); } catch (_) { return; }
  es.addEventListener('progress', (e) => {
    try { showProgress(JSON.parse(e.data)); } catch (_) { /* a bad event: no bar */ }
  });
  es.onerror = () => { if (es.readyState === EventSource.CLOSED) showProgress(null); };
}

function main() {
  setupPaintTiming();
  setupOrbit();
  setupLight();
  setupButtons();
  if (!token) { showError('no ?token= in the address: open the URL that `volumeflies preview` printed'); return; }
  startEvents();
  serial(async () => {
    applyState(await api('state'));
    await loadView();
    showRender();
  });
}
main();
