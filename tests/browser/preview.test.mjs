// Browser test of `volumeflies preview`: headless Debian chromium drives the
// page (tools/preview/) against the real server, or against mock_server.mjs.
//   node tests/browser/preview.test.mjs --binary PATH/volumeflies --scene SCENE.toml [--screenshots DIR]
//   node tests/browser/preview.test.mjs --mock [--screenshots DIR]
//   node tests/browser/preview.test.mjs --binary PATH/volumeflies --drag [--drags N]
// Exit: 0 all checks passed, 1 a check failed, 77 skipped (no chromium, no
// puppeteer-core, or no binary). The scene must embed its volume ([volume]
// phantom = ...): only the .toml is copied into a temp folder, where Save
// and Export write.
//
// --drag (ctest Browser.PreviewDragFollowsTheHand) runs the demo scene
// (`volumeflies demo --print-scene`, 47k dots) and drags the picture 120 px
// N times (default 5): it prints, per drag and as medians, the time from a
// pointer move to the frame showing it (goal 0.1 s) and from letting go to
// the frame showing the exact SVG (goal 0.4 s; Element Timing of a marker
// painted with it, tools/preview/app.js). House rule: timing goals live in
// benchmarks, not tests, so it fails only past 5 times the goals (a loaded
// machine must not fail it); docs/benchmarks.md has the figures. It also
// checks the page turned the marks right (the same flies land where the
// server draws them) and that Save writes the camera the drags left.
import { spawn, execFile } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const argv = process.argv.slice(2);
const opt = (name) => { const i = argv.indexOf(name); return i >= 0 && i + 1 < argv.length ? argv[i + 1] : null; };
const mock = argv.includes('--mock');
const dragMode = argv.includes('--drag');
const drags = Number(opt('--drags') || 5);
const binary = opt('--binary');
const scene = opt('--scene');
const shots = opt('--screenshots');
const chromium = process.env.CHROMIUM || '/usr/bin/chromium';
const RENDER_TIMEOUT = 180000;

function skip(reason) { console.log(`SKIP: ${reason}`); process.exit(77); }
class CheckFailed extends Error {}
const fail = (msg) => { throw new CheckFailed(msg); };
let passed = 0;
const pass = (n, msg) => { passed++; console.log(`ok ${n} - ${msg}`); };
function median(a) {
  const s = [...a].sort((x, y) => x - y);
  if (!s.length) return NaN;
  return s.length % 2 ? s[(s.length - 1) / 2] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2;
}
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const turn = (a, b) => Math.abs(((a - b) % 360 + 540) % 360 - 180);
// --drag's goals (seconds), and how far past them a loaded machine may go.
const GOAL_MOVE = 0.1, GOAL_EXACT = 0.4, SLACK = 5;

if (!mock && (!binary || (!scene && !dragMode))) {
  console.error('usage: preview.test.mjs --binary PATH/volumeflies (--scene SCENE.toml [--screenshots DIR] | --drag [--drags N]) | --mock');
  process.exit(2);
}
if (!mock && !fs.existsSync(binary)) skip(`no volumeflies binary at ${binary} (build it first)`);
if (!fs.existsSync(chromium)) skip(`no chromium at ${chromium} (set CHROMIUM)`);
let puppeteer;
try { puppeteer = (await import('puppeteer-core')).default; } catch (e) {
  skip(`puppeteer-core cannot be imported (cd tests/browser && npm ci): ${e.message.split('\n')[0]}`);
}

// Start the server and wait for its "preview: URL" line.
function startServer(cmd, args, cwd) {
  const child = spawn(cmd, args, { cwd, stdio: ['ignore', 'pipe', 'pipe'] });
  let err = '';
  child.stderr.on('data', (d) => { err = (err + d).slice(-4000); });
  const url = new Promise((resolve, reject) => {
    let out = '';
    const timer = setTimeout(() => reject(new CheckFailed(`no "preview: URL" line on stdout within 120 s\nstderr: ${err}`)), 120000);
    child.stdout.on('data', (d) => {
      out += d;
      const m = /preview: (http:\/\/[^\s/]+)\/\?token=(\S+)/.exec(out);
      if (m) { clearTimeout(timer); resolve({ base: m[1], token: m[2] }); }
    });
    child.on('error', (e) => { clearTimeout(timer); reject(new CheckFailed(`cannot start ${cmd}: ${e.message}`)); });
    child.on('exit', (code, sig) => { clearTimeout(timer); reject(new CheckFailed(`server exited (${code ?? sig}) before printing its URL\nstderr: ${err}`)); });
  });
  return { child, url, stderr: () => err };
}
async function stopServer(child) {
  if (!child || child.exitCode !== null || child.signalCode !== null) return;
  const gone = new Promise((r) => child.once('exit', r));
  child.kill('SIGTERM');
  const t = setTimeout(() => child.kill('SIGKILL'), 5000);
  await gone;
  clearTimeout(t);
}
const run = (cmd, args, cwd) => new Promise((resolve) => {
  execFile(cmd, args, { cwd, maxBuffer: 1 << 24 }, (e, stdout, stderr) => resolve({ code: e ? (e.code ?? 1) : 0, stdout, stderr }));
});

const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'vf-preview-'));
let server = null, browser = null, ok = false;
try {
  // ---- the server, on a copy of the scene ----
  const sceneName = scene ? path.basename(scene) : 'head.toml';
  const sceneCopy = path.join(tmp, sceneName);
  if (scene) fs.copyFileSync(scene, sceneCopy);
  if (dragMode) {
    const d = await run(path.resolve(binary), ['demo', '--print-scene'], tmp);
    if (d.code !== 0) fail(`volumeflies demo --print-scene: exit ${d.code}\n${d.stderr.slice(-2000)}`);
    fs.writeFileSync(sceneCopy, d.stdout);
  }
  server = mock
    ? startServer(process.execPath, [path.join(here, 'mock_server.mjs'), '--port', '0', '--dir', tmp, '--scene', sceneName], tmp)
    : startServer(path.resolve(binary), ['preview', sceneCopy, '--port', '0', '--quiet'], tmp);
  const { base, token } = await server.url;
  const q = `?token=${encodeURIComponent(token)}`;
  const getState = async () => {
    const r = await fetch(`${base}/api/state${q}`);
    if (r.status !== 200) fail(`GET /api/state: HTTP ${r.status}`);
    return r.json();
  };

  browser = await puppeteer.launch({
    executablePath: chromium, headless: true,
    args: ['--no-sandbox', '--disable-gpu', '--disable-dev-shm-usage'],
    defaultViewport: { width: 1280, height: 800 },
  });
  const page = await browser.newPage();
  const pageErrors = [];
  page.on('pageerror', (e) => pageErrors.push(e.message));
  await page.goto(`${base}/${q}`, { waitUntil: 'domcontentloaded' });

  // Wait until #view has shown more than `n` renders and the page is idle,
  // or the status line shows an error.
  const waitRender = async (n, what) => {
    try {
      await page.waitForFunction((k) => document.body.dataset.busy === '0' &&
        (Number(document.getElementById('view').dataset.renders) > k || document.getElementById('status').className === 'error'),
      { timeout: RENDER_TIMEOUT, polling: 100 }, n);
    } catch (e) { fail(`${what}: no re-render within ${RENDER_TIMEOUT / 1000} s (#status: ${await statusText()})`); }
    const r = await renders();
    if (r <= n) fail(`${what}: the page shows an error instead of a new picture: ${await statusText()}`);
  };
  const renders = () => page.$eval('#view', (v) => Number(v.dataset.renders));
  const statusText = () => page.$eval('#status', (s) => s.textContent).catch(() => '?');
  const viewText = () => page.$eval('#view', (v) => v.innerHTML);
  const shot = async (name) => {
    if (!shots) return;
    fs.mkdirSync(shots, { recursive: true });
    await page.screenshot({ path: path.join(shots, name) });
  };

  if (dragMode) {
    await waitRender(0, 'first picture');
    await dragChecks({ page, base, q, getState, tmp, sceneCopy });
    if (pageErrors.length) fail(`script errors in the page: ${pageErrors.join(' | ')}`);
    ok = true;
    console.log(`preview drag test: ${passed} checks passed`);
  } else {
  // 1. the picture is there and not blank
  await waitRender(0, 'first picture');
  const paths = await page.$$eval('#view svg path', (p) => p.length);
  const s1 = await getState();
  if (paths < 100 && !(s1.render && s1.render.dots > 100)) fail(`#view's SVG looks blank: ${paths} path elements, render.dots = ${s1.render && s1.render.dots}`);
  if (pageErrors.length) fail(`script errors in the page: ${pageErrors.join(' | ')}`);
  pass(1, `picture shown: ${paths} path elements, ${s1.render.dots} dots, status "${await statusText()}"`);
  await shot('preview-page.png');

  // 2. the token and bad requests
  {
    const r = await fetch(`${base}/api/state`);
    if (r.status !== 403) fail(`GET /api/state without the token: expected 403, got ${r.status}`);
    const post = (body) => fetch(`${base}/api/set${q}`, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body });
    const bad = await post('{"set": {"camera.azimuth": ');
    const badJson = await bad.json().catch(() => null);
    if (bad.status !== 400 || !badJson || typeof badJson.error !== 'string') fail(`/api/set with malformed JSON: expected 400 with {"error"}, got ${bad.status} ${JSON.stringify(badJson)}`);
    const unk = await post(JSON.stringify({ set: { 'swarm.1.visualiser.no_such_key': 1 } }));
    const unkJson = await unk.json().catch(() => null);
    if (unk.status !== 400 || !unkJson || typeof unkJson.error !== 'string') fail(`/api/set with an unknown key: expected 400 with {"error"}, got ${unk.status} ${JSON.stringify(unkJson)}`);
    pass(2, `403 without the token; 400 for malformed JSON ("${badJson.error}") and an unknown key ("${unkJson.error}")`);
  }

  // 3. drag orbits
  {
    const before = await viewText(), az0 = (await getState()).camera.azimuth, n = await renders();
    const box = await (await page.$('#view')).boundingBox();
    const cx = box.x + box.width / 2, cy = box.y + box.height / 2;
    await page.mouse.move(cx, cy);
    await page.mouse.down();
    await page.mouse.move(cx + 120, cy, { steps: 12 });
    await page.mouse.up();
    await waitRender(n, 'drag');
    const after = await viewText(), az1 = (await getState()).camera.azimuth;
    if (after === before) fail('drag: the SVG did not change');
    const turn = Math.abs(((az1 - az0) % 360 + 540) % 360 - 180);
    if (Math.abs(turn - 60) > 2) fail(`drag of 120 px: camera.azimuth went ${az0} → ${az1} (${turn}°), expected ~60°`);
    pass(3, `drag of 120 px turned the camera ${az0} → ${az1} and redrew`);
  }

  // 4. a lower threshold through the UI means fewer dots
  {
    const dots0 = (await getState()).render.dots, n = await renders();
    const hit = await page.evaluate(() => {
      const fs = document.querySelector('fieldset.swarm');
      if (!fs) return { error: 'no fieldset.swarm' };
      const all = [...fs.querySelectorAll('.section.vis [data-key$=".threshold"]')];
      const input = all.find((i) => i.type === 'range') || all.find((i) => i.type === 'number');
      if (!input) return { error: `no visualiser control with data-key ending ".threshold" in swarm ${fs.dataset.swarm}` };
      const cur = Number(input.value), min = input.min === '' ? -Infinity : Number(input.min);
      const target = Math.max(min, cur * 0.5);
      if (!(target < cur)) return { error: `threshold ${cur} cannot be lowered (min ${min})` };
      input.value = String(target);
      input.dispatchEvent(new Event('change', { bubbles: true }));
      return { key: input.dataset.key, type: input.type, cur, target: Number(input.value) };
    });
    if (hit.error) fail(`threshold: ${hit.error}`);
    await waitRender(n, 'threshold change');
    const s4 = await getState();
    if (!(s4.render.dots < dots0)) fail(`${hit.key} ${hit.cur} → ${hit.target}: dots did not drop (${dots0} → ${s4.render.dots})`);
    pass(4, `${hit.key} ${hit.cur} → ${hit.target} (${hit.type} input): dots ${dots0} → ${s4.render.dots}`);
    await shot('preview-tuned.png');
  }

  // 5. Save, Export, and the tuned scene renders the same SVG
  {
    const clickFor = async (id, what) => {
      await page.$eval('#status', (s) => { delete s.dataset.paths; s.className = ''; });
      await page.click(`#${id}`);
      try {
        await page.waitForFunction(() => { const s = document.getElementById('status'); return s.dataset.paths || s.className === 'error'; },
          { timeout: RENDER_TIMEOUT, polling: 100 });
      } catch (e) { fail(`${what}: nothing in #status within ${RENDER_TIMEOUT / 1000} s`); }
      const { paths: list, text, cls } = await page.$eval('#status', (s) => ({ paths: s.dataset.paths, text: s.textContent, cls: s.className }));
      if (cls === 'error' || !list) fail(`${what}: ${text}`);
      return { list: JSON.parse(list), text };
    };
    const saved = await clickFor('save', 'Save');
    const tunedPath = saved.list[0];
    if (!saved.text.includes(tunedPath)) fail(`Save: #status "${saved.text}" does not show the path`);
    if (!tunedPath || !fs.existsSync(tunedPath)) fail(`Save: ${tunedPath} does not exist`);
    const exported = await clickFor('export', 'Export');
    const svg = exported.list.find((f) => f.endsWith('.svg'));
    if (!svg || !fs.existsSync(svg)) fail(`Export: no SVG written (${exported.text})`);
    if (mock) {
      pass(5, `Save wrote ${tunedPath}; Export wrote ${exported.list.join(', ')} (--mock: render comparison skipped)`);
    } else {
      const outA = fs.mkdtempSync(path.join(tmp, 'render-'));
      const r = await run(path.resolve(binary), ['render', tunedPath, '--quiet', '--out', outA], tmp);
      if (r.code !== 0) fail(`render ${tunedPath}: exit ${r.code}\n${r.stderr.slice(-2000)}`);
      const again = path.join(outA, path.basename(svg));
      if (!fs.existsSync(again)) fail(`render of the tuned scene wrote no ${path.basename(svg)} in ${outA} (found: ${fs.readdirSync(outA).join(', ')})`);
      const a = fs.readFileSync(svg), b = fs.readFileSync(again);
      if (!a.equals(b)) {
        let i = 0;
        while (i < a.length && i < b.length && a[i] === b[i]) i++;
        fail(`Export's ${svg} (${a.length} bytes) differs from the tuned scene's render ${again} (${b.length} bytes) from byte ${i}`);
      }
      pass(5, `Save wrote ${tunedPath}; Export's ${path.basename(svg)} is byte-identical to \`render\` of the tuned scene (${a.length} bytes)`);
    }
  }
  if (pageErrors.length) fail(`script errors in the page: ${pageErrors.join(' | ')}`);
  ok = true;
  console.log(`preview browser test: ${passed} checks passed`);
  }
} catch (e) {
  console.error(`FAIL: ${e instanceof CheckFailed ? e.message : (e && e.stack) || e}`);
  if (server && server.stderr()) console.error(`server stderr (tail):\n${server.stderr().slice(-1500)}`);
} finally {
  if (browser) await browser.close().catch(() => {});
  if (server) await stopServer(server.child).catch(() => {});
  if (ok) fs.rmSync(tmp, { recursive: true, force: true });
  else console.error(`(temp folder kept: ${tmp})`);
}
process.exit(ok ? 0 : 1);

// ---- --drag: a drag that follows the hand (issue §1) ----

async function dragChecks({ page, q, getState }) {
  const s0 = await getState();
  try {
    await page.waitForFunction(() => window.__vfPreview && window.__vfPreview.hasMarks(), { timeout: 60000, polling: 100 });
  } catch (e) { fail('the page never loaded the marks (GET /api/marks.bin)'); }
  const keep = (name) => page.evaluate(async (name) => {
    const r = await fetch(`/api/marks.bin${location.search}`, { cache: 'no-store' });
    window[name] = window.__vfPreview.decodeMarks(await r.arrayBuffer());
    return window[name].M;
  }, name);
  const marks0 = await keep('__vfBefore');
  pass(1, `the demo: ${s0.render.dots} dots drawn, ${marks0} marks in /api/marks.bin`);

  const box = await (await page.$('#view')).boundingBox();
  const cx = box.x + box.width / 2, cy = box.y + box.height / 2;
  const rows = [];
  let want = s0.camera.azimuth;
  for (let k = 0; k < drags; k++) {
    const dir = k % 2 ? -1 : 1;
    const seen = await page.evaluate(() => ({ frames: window.__vfPreview.timing.frames.length, exact: window.__vfPreview.timing.exact.length }));
    // 120 px in 12 moves a frame apart, as a hand moves.
    await page.mouse.move(cx, cy);
    await page.mouse.down();
    for (let i = 1; i <= 12; i++) {
      await page.mouse.move(cx + dir * 10 * i, cy);
      await sleep(16);
    }
    await page.mouse.up();
    want = ((want - dir * 60) % 360 + 360) % 360;
    try {
      await page.waitForFunction((n) => window.__vfPreview.timing.exact.length > n, { timeout: RENDER_TIMEOUT, polling: 50 }, seen.exact);
    } catch (e) { fail(`drag ${k + 1}: no exact SVG painted within ${RENDER_TIMEOUT / 1000} s (#status: ${await page.$eval('#status', (s) => s.textContent)})`); }
    const t = await page.evaluate((n) => {
      const T = window.__vfPreview.timing;
      return { frames: T.frames.slice(n), exact: T.exact[T.exact.length - 1] };
    }, seen.frames);
    if (!t.frames.length) fail(`drag ${k + 1}: no canvas frame while dragging: the page did not draw the turned marks`);
    const last = t.frames[t.frames.length - 1];
    if (turn(last.camera.azimuth, want) > 1e-6) fail(`drag ${k + 1}: the last canvas frame shows azimuth ${last.camera.azimuth}, the pointer asked for ${want}`);
    if (!t.exact.camera || turn(t.exact.camera.azimuth, want) > 1e-6) fail(`drag ${k + 1}: the exact SVG is of azimuth ${t.exact.camera && t.exact.camera.azimuth}, not ${want}`);
    const lat = t.frames.flatMap((f) => f.latencies);
    const server = (await getState()).render.seconds;
    const row = { first: lat[0] / 1000, last: lat[lat.length - 1] / 1000, worst: Math.max(...lat) / 1000,
      exact: (t.exact.shownAt - t.exact.upAt) / 1000, frames: t.frames.length, draw: median(t.frames.map((f) => f.drawMs)) / 1000, server };
    rows.push(row);
    console.log(`  drag ${k + 1}: ${row.frames} frames (drawing ${row.draw.toFixed(3)} s); move → picture: first ${row.first.toFixed(3)} s, last ${row.last.toFixed(3)} s, worst ${row.worst.toFixed(3)} s; let go → exact SVG ${row.exact.toFixed(3)} s (server redraw ${server.toFixed(3)} s)`);
    if (k === 0) await keep('__vfAfter');
    await sleep(300);
  }
  const m = (key) => median(rows.map((r) => r[key]));
  console.log(`MEDIANS over ${rows.length} drags of 120 px on the demo: move → updated picture ${m('last').toFixed(3)} s (first move ${m('first').toFixed(3)} s, worst ${m('worst').toFixed(3)} s; goal ${GOAL_MOVE} s); ` +
    `let go → exact SVG on screen ${m('exact').toFixed(3)} s (goal ${GOAL_EXACT} s); server redraw ${m('server').toFixed(3)} s; canvas frame ${m('draw').toFixed(3)} s`);
  if (m('worst') > SLACK * GOAL_MOVE) fail(`move → picture: median worst ${m('worst').toFixed(3)} s, over ${SLACK}× the ${GOAL_MOVE} s goal`);
  if (m('exact') > SLACK * GOAL_EXACT) fail(`let go → exact SVG: median ${m('exact').toFixed(3)} s, over ${SLACK}× the ${GOAL_EXACT} s goal`);
  pass(2, `${rows.length} drags followed on the canvas and ended on the exact SVG (bounds ${SLACK}× the goals)`);

  // The same flies are dotted in both views of a turn, so the marks the page
  // turned from the first view land on the server's marks of the second,
  // and far from them unturned: a wrong angle, axis or pivot misses them.
  const o = await page.evaluate(() => {
    const A = window.__vfBefore, B = window.__vfAfter, P = window.__vfPreview;
    const dotsOf = (m, x, y) => { const out = []; for (let i = 0; i < m.M; i++) if ((m.kindCount[i] & 3) === 0) out.push([x(m.first[i]), y(m.first[i])]); return out; };
    const turned = P.projectMarks(A, B.camera);
    const share = (pts) => {
      const grid = new Map(), key = (x, y) => `${Math.floor(x)},${Math.floor(y)}`;
      for (const [x, y] of pts) { const k = key(x, y); if (!grid.has(k)) grid.set(k, []); grid.get(k).push([x, y]); }
      let hit = 0;
      const target = dotsOf(B, (p) => B.xy[2 * p], (p) => B.xy[2 * p + 1]);
      for (const [x, y] of target) {
        let best = Infinity;
        for (let dx = -1; dx <= 1; dx++) for (let dy = -1; dy <= 1; dy++)
          for (const [u, v] of grid.get(key(x + dx, y + dy)) || []) best = Math.min(best, Math.hypot(u - x, v - y));
        if (best < 0.01) hit++;
      }
      return hit / Math.max(1, target.length);
    };
    return { turned: share(dotsOf(A, (p) => turned.x[p], (p) => turned.y[p])), still: share(dotsOf(A, (p) => A.xy[2 * p], (p) => A.xy[2 * p + 1])),
      from: A.camera.azimuth, to: B.camera.azimuth };
  });
  if (!(o.turned > 0.05 && o.turned > 10 * o.still)) fail(`turned marks: ${(100 * o.turned).toFixed(1)} % of the server's dots at azimuth ${o.to} have a turned dot of azimuth ${o.from} within 0.01 pt (unturned: ${(100 * o.still).toFixed(1)} %)`);
  pass(3, `turned from azimuth ${o.from} to ${o.to}, the page's marks land within 0.01 pt of ${(100 * o.turned).toFixed(1)} % of the server's dots (unturned: ${(100 * o.still).toFixed(1)} %)`);

  // Save writes the camera the drags left.
  const s1 = await getState();
  if (turn(s1.camera.azimuth, want) > 1e-6) fail(`after the drags the state's azimuth is ${s1.camera.azimuth}, not ${want}`);
  await page.$eval('#status', (s) => { delete s.dataset.paths; s.className = ''; });
  await page.click('#save');
  try {
    await page.waitForFunction(() => { const s = document.getElementById('status'); return s.dataset.paths || s.className === 'error'; }, { timeout: RENDER_TIMEOUT, polling: 100 });
  } catch (e) { fail('Save: nothing in #status'); }
  const saved = await page.$eval('#status', (s) => ({ paths: s.dataset.paths, text: s.textContent }));
  if (!saved.paths) fail(`Save: ${saved.text}`);
  const tuned = JSON.parse(saved.paths)[0];
  const text = fs.readFileSync(tuned, 'utf8');
  const cam = (text.split(/^\[camera\]$/m)[1] || '').split(/^\[/m)[0];
  const num = (k) => { const r = new RegExp(`^${k}\\s*=\\s*([-+0-9.eE]+)`, 'm').exec(cam); return r ? Number(r[1]) : NaN; };
  if (turn(num('azimuth'), s1.camera.azimuth) > 1e-9 || Math.abs(num('elevation') - s1.camera.elevation) > 1e-9)
    fail(`Save wrote [camera] azimuth ${num('azimuth')}, elevation ${num('elevation')}; the page shows ${s1.camera.azimuth}, ${s1.camera.elevation}`);
  pass(4, `Save wrote ${path.basename(tuned)} with [camera] azimuth ${num('azimuth')}, elevation ${num('elevation')}: where the drags left it`);
}
