#!/usr/bin/env python3
"""Opens `volumeflies preview` on every sample scene and tunes it as a user
would (nothing is saved or exported, so nothing is written into samples/):
the state and picture load, a visualiser setting and an orbit redraw without
re-running the scripts, a bad value is refused with 400 and the picture
kept. Prints one line per sample. Usage: preview-samples.py BINARY [SAMPLE ...]"""
import json, os, re, subprocess, sys, time, urllib.request, urllib.error

root = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..')
binary = os.path.abspath(sys.argv[1])
samples = sorted(f for f in os.listdir(os.path.join(root, 'samples')) if f.endswith('.toml'))
if len(sys.argv) > 2:  # only the samples named
    samples = [f for f in samples if f in sys.argv[2:] or f[:-5] in sys.argv[2:]]
failed = 0


def call(base, token, path, body=None):
    req = urllib.request.Request(f'{base}{path}?token={token}', data=None if body is None else json.dumps(body).encode(),
                                 method='GET' if body is None else 'POST')
    try:
        with urllib.request.urlopen(req, timeout=600) as r:
            return r.status, r.read().decode()
    except urllib.error.HTTPError as e:
        return e.code, e.read().decode()


for name in samples:
    scene = os.path.join(root, 'samples', name)
    t0 = time.time()
    proc = subprocess.Popen([binary, 'preview', scene, '--quiet', '--port', '0'], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline()
        m = re.match(r'preview: (http://[^/]+)/\?token=(\w+)', line)
        if not m:
            err = proc.stderr.read().strip().splitlines()
            last = err[-1] if err else 'no output'
            # The samples made by scripts/make-label-samples.sh and the DICOM export.
            if 'not found' in last or 'does not exist' in last:
                print(f'{name}: skipped: {last}')
                continue
            print(f'{name}: does not open: {last}')
            failed += 1
            continue
        base, token = m.group(1), m.group(2)
        opened = time.time() - t0
        code, text = call(base, token, '/api/state')
        state = json.loads(text)
        svg0 = call(base, token, '/api/view.svg')[1]
        swarm = state['swarms'][0]
        knob = next((p for p in swarm['visualiser']['params'] if p['type'] == 'float' and isinstance(p['value'], (int, float))), None)
        change = {'camera.azimuth': (state['camera']['azimuth'] + 30) % 360}
        if knob:
            v = knob['value']
            change[knob['key']] = v * 0.8 if v else 0.1
        t1 = time.time()
        code, text = call(base, token, '/api/set', {'set': change})
        tuned = json.loads(text)
        svg1 = call(base, token, '/api/view.svg')[1]
        bad, _ = call(base, token, '/api/set', {'set': {'camera.elevation': 200}})
        svg2 = call(base, token, '/api/view.svg')[1]
        ok = (code == 200 and not tuned['render']['rerun'] and svg1 != svg0 and bad == 400 and svg2 == svg1)
        failed += not ok
        print(f'{name}: {"ok" if ok else "FAILED"}: opened in {opened:.1f} s, {state["render"]["dots"]} dots; '
              f'{", ".join(change)} redrawn in {time.time() - t1:.2f} s ({tuned["render"]["dots"]} dots, '
              f're-ran {tuned["render"]["rerun"] or "nothing"}); bad elevation -> {bad}')
    finally:
        proc.terminate()
        proc.wait(timeout=30)
sys.exit(1 if failed else 0)
