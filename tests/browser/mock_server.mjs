// A small stand-in for `volumeflies preview`: the same HTTP contract, a fake
// drawing. For developing tools/preview/ and for `preview.test.mjs --mock`.
//   node tests/browser/mock_server.mjs [--port 0] [--token T] [--dir DIR] [--scene NAME.toml]
// Prints "preview: http://127.0.0.1:PORT/?token=TOKEN" like the real server.
// The drawing: 300 "skull" and 80 "skin" dots on a sphere, projected with the
// camera (so orbiting changes the SVG), each drawn when its fixed tone is
// below its swarm's visualiser threshold (so the dot count follows it).
import http from 'node:http';
import fs from 'node:fs';
import path from 'node:path';
import crypto from 'node:crypto';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const pageDir = path.resolve(here, '../../tools/preview');
const arg = (name, def) => { const i = process.argv.indexOf(name); return i > 0 ? process.argv[i + 1] : def; };
const port = Number(arg('--port', '0'));
const token = arg('--token', crypto.randomBytes(12).toString('hex'));
const dir = path.resolve(arg('--dir', process.cwd()));
const sceneName = arg('--scene', 'head.toml');
const stem = sceneName.replace(/\.toml$/, '');

const P = (key, name, type, value, def, min, max, help) => ({ key, name, type, value, default: def, min, max, help });
const state = {
  scene: sceneName, tuned: `${stem}.tuned.toml`,
  camera: { azimuth: 35, elevation: 15, zoom: 1.45 },
  light: { direction: null, in_camera: true },
  swarms: [
    { name: 'skull', index: 1, volume: 'main', flies: 300, marks: 0,
      visualiser: { type: 'StippleScaled', params: [
        P('swarm.1.visualiser.max_size', 'max_size', 'number or text', '1 spacing', '1 spacing', null, null, 'S_max, radius of an unlit dot'),
        P('swarm.1.visualiser.power', 'power', 'float', 0.5, '0.5', null, null, 'c in f(x); higher = more contrast'),
        P('swarm.1.visualiser.threshold', 'threshold', 'float', 0.9, '1', 0, 2, 't: flies lit brighter than this get no dot'),
        P('swarm.1.visualiser.cull_back_faces', 'cull_back_faces', 'bool', true, 'true', null, null, 'drop flies facing away from the eye') ] },
      script: [
        { step: 1, type: 'InitIsoBruteforce', params: [
          P('swarm.1.script.1.iso', 'iso', 'iso', 200, '-', null, null, 'required: raw number, "N%" of the format range, or "N normalised"'),
          P('swarm.1.script.1.step', 'step', 'float', 0.005, '0.01', null, null, 'lattice step Δx as a fraction of the window') ] },
        { step: 2, type: 'DistributeFloaters', params: [
          P('swarm.1.script.2.steps', 'steps', 'int', 25, '25', -100000, 100000, 'steps to run'),
          P('swarm.1.script.2.schedule', 'schedule', 'string', 'anneal', 'anneal', null, null, 'adaptive or anneal') ] },
        { step: 3, type: 'ControlPopulation', params: [
          P('swarm.1.script.3.rounds', 'rounds', 'int', 3, '5', 0, 100, 'rounds of splitting and killing') ] } ] },
    { name: 'skin', index: 2, flies: 80, marks: 0,
      visualiser: { type: 'StippleDensity', params: [
        P('swarm.2.visualiser.size', 'size', 'number or text', '0.12 mm', '0.35 spacing', null, null, 'dot radius'),
        P('swarm.2.visualiser.threshold', 'threshold', 'float', 0.5, '1', 0, 2, 't: flies lit brighter than this get no dot') ] },
      script: [
        { step: 1, type: 'InitIsoBruteforce', params: [
          P('swarm.2.script.1.iso', 'iso', 'iso', 40, '-', null, null, 'required: raw number, "N%" of the format range, or "N normalised"') ] },
        { step: 2, type: 'DistributeFloaters', params: [] } ] } ],
  volumes: [{ name: 'main', lo: 0, hi: 255,
    histogram: Array.from({ length: 64 }, (_, i) => Math.round(90000 * Math.exp(-i / 3) + 4000 * Math.exp(-(((i - 12) / 4) ** 2)) + 900 * Math.exp(-(((i - 50) / 5) ** 2)) + (i % 5))),
    suggestions: [{ value: 38.5, label: 'Otsu 1 (separates air from skin)' }, { value: 160.2, label: 'Otsu 2 (separates soft tissue from bone)' }] }],
  render: { seconds: 0, marks: 0, dots: 0, rerun: [] },
};

// Fixed flies: a point on the unit sphere and a tone in [0, 1).
let seed = 12345;
const rnd = () => ((seed = (seed * 1103515245 + 12345) % 2147483648) / 2147483648);
const flies = { skull: [], skin: [] };
for (const [name, n, r] of [['skull', 300, 0.6], ['skin', 80, 0.9]]) {
  for (let i = 0; i < n; i++) {
    const z = 2 * rnd() - 1, t = 2 * Math.PI * rnd(), s = Math.sqrt(1 - z * z);
    flies[name].push({ p: [r * s * Math.cos(t), r * s * Math.sin(t), r * z], tone: rnd() });
  }
}
const param = (key) => {
  for (const w of state.swarms) for (const p of [...w.visualiser.params, ...w.script.flatMap((s) => s.params)]) if (p.key === key) return p;
  return null;
};
function drawn(w) {
  const t = param(`swarm.${w.index}.visualiser.threshold`).value;
  return flies[w.name].filter((f) => f.tone < t);
}
function render(rerun) {
  const t0 = Date.now();
  let dots = 0;
  for (const w of state.swarms) { w.marks = drawn(w).length; dots += w.marks; }
  state.render = { seconds: (Date.now() - t0) / 1000 + (rerun.length ? 0.4 : 0.05), marks: dots, dots, rerun };
}
render(state.swarms.map((w) => w.name));

function svgText() {
  const { azimuth, elevation, zoom } = state.camera;
  const a = azimuth * Math.PI / 180, e = elevation * Math.PI / 180, S = 120 * zoom;
  const layers = state.swarms.map((w) => {
    const d = drawn(w).map((f) => {
      const [x, y, z] = f.p;
      const u = x * Math.cos(a) - y * Math.sin(a), v = x * Math.sin(a) + y * Math.cos(a);
      const sx = 170 + S * u + azimuth / 40, sy = 170 - S * (z * Math.cos(e) - v * Math.sin(e));
      return `<path d="M${sx.toFixed(2)} ${sy.toFixed(2)}h0"/>`;
    });
    return `<g id="${w.name}" inkscape:groupmode="layer" inkscape:label="${w.name}" fill="none" stroke="${w.index === 1 ? '#1a1a1a' : '#8a5a44'}" stroke-width="2.4" stroke-linecap="round">\n${d.join('\n')}\n</g>`;
  });
  return `<?xml version="1.0" encoding="UTF-8"?>\n<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" version="1.1" width="340.16pt" height="340.16pt" viewBox="0 0 340.16 340.16">\n${layers.join('\n')}\n</svg>\n`;
}

// ---------- validation of /api/set ----------
const cameraKeys = { 'camera.azimuth': [null, null], 'camera.elevation': [-90, 90], 'camera.zoom': [0, null] };
function validate(key, v) {
  if (key in cameraKeys) {
    const [lo, hi] = cameraKeys[key];
    if (typeof v !== 'number' || !Number.isFinite(v)) return `${key}: must be a number`;
    if (key === 'camera.zoom' && !(v > 0)) return 'camera.zoom: must be positive';
    if ((lo != null && v < lo) || (hi != null && v > hi)) return `${key}: must be between ${lo} and ${hi}`;
    return null;
  }
  if (key === 'light.direction') {
    if (v === null) return null;
    if (!Array.isArray(v) || v.length !== 3 || !v.every((x) => typeof x === 'number' && Number.isFinite(x))) return 'light.direction: must be [x, y, z]';
    if (Math.hypot(...v) === 0) return 'light.direction: must not be zero';
    return null;
  }
  if (key === 'light.in_camera') return typeof v === 'boolean' ? null : 'light.in_camera: must be true or false';
  const p = param(key);
  if (!p) return `unknown key '${key}'`;
  if (p.type === 'float' || p.type === 'int') {
    if (typeof v !== 'number' || !Number.isFinite(v)) return `${key}: must be a number, got ${JSON.stringify(v)}`;
    if (p.type === 'int' && !Number.isInteger(v)) return `${key}: must be an integer, got ${v}`;
    if ((p.min != null && v < p.min) || (p.max != null && v > p.max)) return `${key}: must be in ${p.min}..${p.max}, got ${v}`;
  } else if (p.type === 'bool') {
    if (typeof v !== 'boolean') return `${key}: must be true or false`;
  } else if (p.type === 'string') {
    if (typeof v !== 'string') return `${key}: must be a string`;
  } else if (typeof v !== 'number' && typeof v !== 'string') return `${key}: must be a number or text`;
  if (p.type === 'iso' && typeof v === 'string' && !/^\s*[-+]?[\d.]+\s*(%|normalised)?\s*$/.test(v)) return `${key}: '${v}' is not an iso-value`;
  return null;
}

// ---------- the server ----------
const clients = new Set();
const sendEvent = (data) => { for (const c of clients) c.write(`event: progress\ndata: ${JSON.stringify(data)}\n\n`); };
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const json = (res, code, obj) => { res.writeHead(code, { 'Content-Type': 'application/json' }); res.end(JSON.stringify(obj)); };
const readBody = (req) => new Promise((resolve) => { let b = ''; req.on('data', (c) => { b += c; }); req.on('end', () => resolve(b)); });
let tuned = {};  // every key set so far, for Save

async function handle(req, res) {
  const url = new URL(req.url, 'http://x');
  if (url.searchParams.get('token') !== token) return json(res, 403, { error: 'forbidden: wrong or missing token' });
  const route = `${req.method} ${url.pathname}`;
  const statics = { '/': ['index.html', 'text/html'], '/app.js': ['app.js', 'text/javascript'], '/app.css': ['app.css', 'text/css'] };
  if (req.method === 'GET' && statics[url.pathname]) {
    const [file, type] = statics[url.pathname];
    let text = fs.readFileSync(path.join(pageDir, file), 'utf8');
    if (file === 'index.html') text = text.replaceAll('{{TOKEN}}', token);
    res.writeHead(200, { 'Content-Type': `${type}; charset=utf-8`, 'Cache-Control': 'no-store' });
    return res.end(text);
  }
  if (route === 'GET /api/state') return json(res, 200, state);
  // The real server splits long paths of dots by place for painting; the
  // mock's few dots need no splitting. No /api/marks.bin: the page then
  // tilts the picture while dragging, as before it had one.
  if (route === 'GET /api/view.svg' || route === 'GET /api/view-tiled.svg') {
    res.writeHead(200, { 'Content-Type': 'image/svg+xml', 'Cache-Control': 'no-store' });
    return res.end(svgText());
  }
  if (route === 'GET /api/events') {
    res.writeHead(200, { 'Content-Type': 'text/event-stream', 'Cache-Control': 'no-store', Connection: 'keep-alive' });
    res.write(': hello\n\n');
    clients.add(res);
    req.on('close', () => clients.delete(res));
    return undefined;
  }
  if (req.method !== 'POST') return json(res, 404, { error: `no such resource ${url.pathname}` });
  let body;
  try { body = JSON.parse((await readBody(req)) || '{}'); } catch (e) { return json(res, 400, { error: `malformed JSON: ${e.message}` }); }
  if (url.pathname === '/api/set') {
    if (!body || typeof body.set !== 'object' || body.set === null || Array.isArray(body.set)) return json(res, 400, { error: 'expected {"set": {KEY: VALUE, ...}}' });
    for (const [k, v] of Object.entries(body.set)) { const err = validate(k, v); if (err) return json(res, 400, { error: err }); }
    const rerun = new Set();
    for (const [k, v] of Object.entries(body.set)) {
      tuned[k] = v;
      if (k.startsWith('camera.')) state.camera[k.slice(7)] = v;
      else if (k.startsWith('light.')) state.light[k.slice(6)] = v;
      else {
        param(k).value = v;
        const m = /^swarm\.(\d+)\.script\./.exec(k);
        if (m) rerun.add(state.swarms[Number(m[1]) - 1].name);
      }
    }
    for (const name of rerun) {
      const script = state.swarms.find((w) => w.name === name).script;
      for (const [i, st] of script.entries()) {
        sendEvent({ label: `${name}: ${st.type}`, fraction: i / script.length, done: false });
        await sleep(120);
      }
    }
    if (rerun.size) sendEvent({ label: 'done', fraction: 1, done: true });
    await sleep(30);
    render([...rerun]);
    return json(res, 200, state);
  }
  if (url.pathname === '/api/save') {
    const out = path.join(dir, state.tuned);
    if (fs.existsSync(out) && body.overwrite !== true) return json(res, 409, { error: `${out} exists; save again with overwrite` });
    const lines = Object.entries(tuned).map(([k, v]) => `# ${k} = ${JSON.stringify(v)}`);
    fs.writeFileSync(out, `# mock tuned scene for ${state.scene}\n${lines.join('\n')}\n`);
    return json(res, 200, { path: out });
  }
  if (url.pathname === '/api/export') {
    const out = path.join(dir, `${stem}.svg`);
    fs.writeFileSync(out, svgText());
    return json(res, 200, { files: [out] });
  }
  return json(res, 404, { error: `no such resource ${url.pathname}` });
}

const server = http.createServer((req, res) => {
  handle(req, res).catch((e) => { try { json(res, 500, { error: String(e && e.message) }); } catch (_) { /* gone */ } });
});
server.listen(port, '127.0.0.1', () => {
  console.log(`preview: http://127.0.0.1:${server.address().port}/?token=${token}`);
});
const stop = () => { for (const c of clients) c.end(); server.close(() => process.exit(0)); setTimeout(() => process.exit(0), 500).unref(); };
process.on('SIGTERM', stop);
process.on('SIGINT', stop);
