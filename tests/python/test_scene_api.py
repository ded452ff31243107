"""Scene: fields as numpy arrays in patient units, views, errors worded as
the CLI words them, limits, progress, Ctrl-C and the GIL."""
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import volumeflies as vf
from conftest import ball

CURVED = {
    'seed': 2,
    'output': {'files': ['ball.svg'], 'width_mm': 60, 'height_mm': 60},
    'swarm': [{
        'name': 'ball', 'filter': True,
        'script': [{'type': 'InitIsoBruteforce', 'iso': 127.5, 'step': 0.02},
                   {'type': 'DistributeFloaters', 'steps': 5},
                   {'type': 'Curvature'}],
        'visualiser': {'type': 'StippleScaled'},
    }],
}


@pytest.fixture(scope='module')
def curved():
    # 0.5 mm voxels: radius 12 voxels is 6 mm, so kappa is about 1/6 per mm.
    vol = vf.Volume.from_numpy(ball(40, radius=12), spacing=(0.5, 0.5, 0.5), origin=(-10, 0, 5))
    scene = vf.Scene(CURVED, volumes={'main': vol})
    scene.run()
    return scene


def test_fields_are_in_patient_millimetres(curved):
    f = curved.swarms['ball']
    n = len(f['positions'])
    assert n > 200
    assert set(f) >= {'positions', 'normals', 'random', 'visible', 'k1', 'k2', 'kappa1', 'kappa2', 'rho'}
    centre = np.array([-10, 0, 5]) + 0.5 * 19.5
    r = np.linalg.norm(f['positions'] - centre, axis=1)
    assert abs(np.median(r) - 6.0) < 0.15
    assert np.allclose(np.linalg.norm(f['normals'], axis=1), 1.0)
    # Normals point down the gradient: out of the bright ball.
    assert np.mean(np.sum(f['normals'] * (f['positions'] - centre), axis=1) > 0) > 0.99
    for k in ('kappa1', 'kappa2'):
        assert abs(np.median(np.abs(f[k])) - 1 / 6.0) < 0.03, k
    assert f['k1'].shape == (n, 3) and f['visible'].dtype == bool
    # About half a ball faces any eye.
    assert 0.3 < f['visible'].mean() < 0.7


def test_views_see_different_flies(curved):
    front = curved.visible()['ball']
    back = curved.visible(view={'azimuth': 180})['ball']
    assert front.shape == back.shape
    assert np.array_equal(front, curved.swarms['ball']['visible'])
    assert (front & back).mean() < 0.2 * front.mean()
    assert curved.render(view={'azimuth': 180}) != curved.render()


def test_errors_are_value_errors_with_the_cli_message(cli, tmp_path):
    bad = tmp_path / 'bad.toml'
    bad.write_text(vf.demo_scene().replace('zoom = 1.45', 'zoom = 1.45\nzoon = 2'))
    r = cli('render', str(bad), check=False)
    assert r.returncode == 2
    with pytest.raises(ValueError) as e:
        vf.Scene(bad)
    assert r.stderr.strip() == 'volumeflies: error: ' + str(e.value)
    assert "zoon" in str(e.value)


def test_bad_scenes_and_volumes_are_value_errors():
    vol = vf.Volume.from_numpy(ball(16))
    cases = [
        (lambda: vf.Scene(CURVED), r'missing \[volume\] table'),  # no volume given
        (lambda: vf.Scene(vf.iso_scene(100), volumes={'ct': vol}), 'no volume named "ct"'),
        (lambda: vf.Scene(CURVED, volumes={'main': 3}), 'expected a volumeflies.Volume or a path'),
        (lambda: vf.Scene({**CURVED, 'seed': {1, 2}}, volumes={'main': vol}), 'not set'),
        (lambda: vf.Scene({**CURVED, 'seed': 'x'}, volumes={'main': vol}), '<scene dict>'),
        (lambda: vf.Scene(3), 'expected TOML text, a dict or a path'),
        (lambda: vf.Scene('[volume\n'), '<scene text>:1'),
        (lambda: vf.Scene(CURVED, volumes={'main': vol}, backend='quantum'), 'quantum'),
        (lambda: vf.Scene(CURVED, volumes={'main': vol}).render(format='gif'), 'format "gif"'),
        (lambda: vf.Scene(CURVED, volumes={'main': vol}).render(view={'azimuth': 'north'}), 'azimuth'),
        (lambda: vf.iso_scene(100, style='watercolour'), 'watercolour'),
        (lambda: vf.load('/nonexistent/scan.nii.gz'), '/nonexistent/scan.nii.gz'),
    ]
    for make, words in cases:
        with pytest.raises(ValueError, match=words):
            make()
    # numpy numbers and arrays stand for the numbers and lists they hold.
    numpy_keys = {**CURVED, 'seed': np.int64(2), 'camera': {'zoom': np.float32(1.25), 'azimuth': np.array(10.0)}}
    assert vf.Scene(numpy_keys, volumes={'main': vol}).render() != ''
    # A scene without volumes takes them under any name.
    assert len(vf.Scene(CURVED, volumes={'ct': vol}).swarms['ball']['positions']) > 0


def test_limits_are_keyword_arguments():
    vol = vf.Volume.from_numpy(ball(40, radius=12))
    with pytest.raises(ValueError, match='max-particles|max_particles'):
        vf.Scene(CURVED, volumes={'main': vol}, max_particles=50).run()
    with pytest.raises(ValueError, match='max-memory|max_memory'):
        vf.Scene(CURVED, volumes={'main': vol}, max_memory='64K').run()
    with pytest.raises(ValueError, match='max_memory'):
        vf.Scene(CURVED, volumes={'main': vol}, max_memory='lots')


def test_progress_reports_and_a_failing_callback_stops_the_run():
    vol = vf.Volume.from_numpy(ball(40, radius=12))
    seen = []
    scene = vf.Scene(CURVED, volumes={'main': vol})
    scene.run(progress=lambda step, fraction, summary: seen.append((step, fraction, summary)))
    steps = {s for s, _, _ in seen}
    assert any('InitIsoBruteforce' in s for s in steps) and any('Curvature' in s for s in steps)
    assert any(summary is not None for _, _, summary in seen)

    def fail(step, fraction, summary):
        raise RuntimeError('stop here')
    with pytest.raises(RuntimeError, match='stop here'):
        scene.run(progress=fail)
    scene.run()  # still usable
    # A callback that uses its own scene would wait for itself: refused.
    with pytest.raises(ValueError, match='progress callback cannot use the scene'):
        scene.run(progress=lambda step, fraction, summary: scene.render())


def test_the_gil_is_released_while_the_library_works():
    vol = vf.Volume.from_numpy(ball(48, radius=15))
    scene = vf.Scene({**CURVED, 'swarm': [{**CURVED['swarm'][0], 'script': [
        {'type': 'InitIsoBruteforce', 'iso': 127.5, 'step': 0.01}, {'type': 'DistributeFloaters', 'steps': 20}]}]},
        volumes={'main': vol})
    ticks, stop = [0], threading.Event()

    def count():
        while not stop.is_set():
            ticks[0] += 1
            time.sleep(0.001)
    t = threading.Thread(target=count)
    t.start()
    start = time.time()
    scene.run()
    took = time.time() - start
    stop.set()
    t.join()
    # The other thread kept running: at least a tick per 10 ms of the run.
    assert ticks[0] > took * 100 * 0.5 * 0.2, (ticks[0], took)


CTRL_C = r'''
import os, signal, sys, threading, time
import volumeflies as vf
scene = vf.Scene(vf.demo_scene().replace("steps = 25", "steps = 100000"))
threading.Timer(2.0, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
start = time.time()
try:
    scene.run()
    print("finished")
except KeyboardInterrupt:
    print("interrupted %.2f" % (time.time() - start - 2.0))
'''


def test_ctrl_c_raises_keyboard_interrupt_promptly():
    r = subprocess.run([sys.executable, '-c', CTRL_C], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    words = r.stdout.split()
    assert words[0] == 'interrupted', r.stdout
    assert float(words[1]) < 3.0, 'KeyboardInterrupt came %s s after Ctrl-C' % words[1]


def test_installs_into_a_prefix(tmp_path):
    build = os.environ.get('VF_BUILD_DIR')
    if not build:
        pytest.skip('VF_BUILD_DIR is not set (ctest sets it)')
    subprocess.run(['cmake', '--install', build, '--prefix', str(tmp_path)], check=True, capture_output=True)
    site = tmp_path / 'lib' / f'python{sys.version_info.major}.{sys.version_info.minor}' / 'dist-packages'
    env = {**os.environ, 'PYTHONPATH': str(site)}
    r = subprocess.run([sys.executable, '-c', 'import volumeflies; print(volumeflies.__file__)'], env=env,
                       cwd=tmp_path, capture_output=True, text=True, check=True)
    assert r.stdout.startswith(str(site))
    assert (tmp_path / 'bin' / 'volumeflies').exists()


def test_a_label_map_from_numpy_selects_anatomy():
    labels = ball(40, radius=14, inside=1)
    labels[ball(40, radius=7) > 0] = 2
    scene = vf.Scene({
        'volume': [{'name': 'labels', 'kind': 'labels'}, {'name': 'inner', 'from': 'labels', 'labels': [2]}],
        'output': {'files': ['x.svg'], 'width_mm': 50, 'height_mm': 50},
        'swarm': [{'name': 'inner', 'volume': 'inner', 'filter': True,
                   'script': [{'type': 'InitIsoBruteforce', 'iso': 0.5, 'step': 0.02}],
                   'visualiser': {'type': 'StippleScaled'}}]},
        volumes={'labels': vf.Volume.from_numpy(labels)})
    r = np.linalg.norm(scene.swarms['inner']['positions'] - 19.5, axis=1)
    assert len(r) > 500 and abs(np.median(r) - 7.0) < 0.5
    with pytest.raises(ValueError, match='derived'):
        vf.Scene({'volume': [{'name': 'labels', 'kind': 'labels'}, {'name': 'inner', 'from': 'labels', 'labels': [2]}],
                  'swarm': []}, volumes={'inner': vf.Volume.from_numpy(labels)})
