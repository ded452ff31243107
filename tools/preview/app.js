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
  const r = await fetch(`/api/view.svg${tokenQuery}&v=${renders + 1}`, { cache: 'no-store' });
  const text = await r.text();
  if (!r.ok) throw new Error(`view.svg: HTTP ${r.status} ${text.slice(0, 120)}`);
  const doc = new DOMParser().parseFromString(text, 'image/svg+xml');
  const root = doc.documentElement;
  if (root.nodeName !== 'svg' || doc.getElementsByTagName('parsererror').length) throw new Error('view.svg: not an SVG document');
  const svg = document.importNode(root, true);
  const vb = (svg.getAttribute('viewBox') || '').split(/[\s,]+/).map(Number);
  svg.dataset.aspect = vb.length === 4 && vb[2] > 0 && vb[3] > 0 ? vb[2] / vb[3] : 1;
  svg.removeAttribute('width');
  svg.removeAttribute('height');
  $('view').replaceChildren(svg);
  fitView();
  $('view').dataset.renders = String(++renders);
}
// Size the drawing's page to the largest box of its aspect that fits.
function fitView() {
  const view = $('view'), svg = view.querySelector('svg');
  if (!svg) return;
  const a = Number(svg.dataset.aspect) || 1, W = view.clientWidth - 24, H = view.clientHeight - 24;
  const w = Math.max(10, Math.min(W, H * a));
  svg.style.width = `${w}px`;
  svg.style.height = `${w / a}px`;
}
function resetFeedback() {
  const svg = $('view').querySelector('svg');
  if (svg) svg.style.transform = '';
}
function showCamera() {
  const c = camera();
  $('readout').textContent = `azimuth ${fmt(round(c.azimuth, 1))}° · elevation ${fmt(round(c.elevation, 1))}° · zoom ${fmt(round(c.zoom, 3))}`;
}

// Drag orbits (0.5°/px, one /api/set on mouseup); the wheel zooms (×1.1 a notch).
let drag = null;
function setupOrbit() {
  const view = $('view');
  view.addEventListener('mousedown', (e) => {
    if (e.button !== 0) return;
    e.preventDefault();
    drag = { x: e.clientX, y: e.clientY, dx: 0, dy: 0 };
    view.classList.add('dragging');
  });
  window.addEventListener('mousemove', (e) => {
    if (!drag) return;
    drag.dx = e.clientX - drag.x;
    drag.dy = e.clientY - drag.y;
    const svg = view.querySelector('svg');
    if (svg) svg.style.transform = `perspective(1500px) rotateY(${clamp(drag.dx * 0.15, -30, 30)}deg) rotateX(${clamp(-drag.dy * 0.15, -30, 30)}deg)`;
  });
  window.addEventListener('mouseup', () => {
    if (!drag) return;
    const { dx, dy } = drag;
    drag = null;
    view.classList.remove('dragging');
    if (Math.abs(dx) + Math.abs(dy) < 3) { resetFeedback(); return; }
    const c = camera();
    // Grab-and-turn: dragging right turns the front of the object to the right.
    queueSet({ 'camera.azimuth': wrapDeg(c.azimuth - dx * 0.5),
               'camera.elevation': round(clamp(c.elevation + dy * 0.5, -89, 89), 3) });
    showCamera();
  });
  let factor = 1, timer = null;
  view.addEventListener('wheel', (e) => {
    e.preventDefault();
    const notches = e.deltaMode === 1 ? e.deltaY / 3 : e.deltaMode === 2 ? e.deltaY : e.deltaY / 100;
    factor *= 1.1 ** -clamp(notches, -5, 5);
    const svg = view.querySelector('svg');
    if (svg) svg.style.transform = `scale(${factor})`;
    clearTimeout(timer);
    timer = setTimeout(() => {
      const z = round(camera().zoom * factor, 4);
      factor = 1;
      queueSet({ 'camera.zoom': z });
      showCamera();
    }, 250);
  }, { passive: false });
  window.addEventListener('resize', fitView);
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
