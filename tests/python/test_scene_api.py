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


def test_render_needs_no_output_table_but_write_does(tmp_path):
    vol = vf.Volume.from_numpy(ball(24, radius=8))
    swarm = {'name': 'ball', 'script': [{'type': 'InitIsoBruteforce', 'iso': 127.5, 'step': 0.04}],
             'visualiser': {'type': 'StippleScaled'}}
    bare = vf.Scene({'swarm': [swarm]}, volumes={'main': vol})
    listed = vf.Scene({'output': {'files': ['ball.svg']}, 'swarm': [swarm]}, volumes={'main': vol})
    svg = bare.render()
    assert svg.count('<circle') + svg.count('<path') > 50
    # The default page: as a scene that lists files but sets nothing else.
    assert svg == listed.render() and bare._repr_svg_() == svg
    assert bare.render(format='png', dpi=20).shape[2] == 4
    # [output] without files: its page, still no files.
    narrow = vf.Scene({'output': {'width_mm': 50, 'height_mm': 80}, 'swarm': [swarm]}, volumes={'main': vol})
    assert 'width="141.732pt" height="226.772pt"' in narrow.render()
    for scene in (bare, narrow):
        with pytest.raises(ValueError, match=r'no \[output\] files') as e:
            scene.write(tmp_path)
        assert '\n' not in str(e.value)
    assert list(tmp_path.iterdir()) == []
    assert [os.path.basename(p) for p in listed.write(tmp_path)] == ['ball.svg']


def test_an_interrupted_first_run_is_not_run_again_behind_the_callers_back(tmp_path):
    vol = vf.Volume.from_numpy(ball(24, radius=8))
    scene = vf.Scene({**CURVED, 'swarm': [{**CURVED['swarm'][0], 'script': CURVED['swarm'][0]['script'][:1]}]},
                     volumes={'main': vol})

    def stop(step, fraction, summary):
        raise KeyboardInterrupt
    with pytest.raises(KeyboardInterrupt):
        scene.run(progress=stop)
    assert 'run interrupted' in repr(scene)
    for ask in (lambda: scene.swarms, lambda: scene.visible(), lambda: scene.render(),
                lambda: scene.write(tmp_path)):
        with pytest.raises(RuntimeError) as e:
            ask()
        assert str(e.value) == 'the scene has no finished run: its last run() was interrupted; call run() again'
    assert scene._repr_svg_() is None  # a notebook shows the repr, saying so
    with pytest.raises(ValueError, match='progress'):
        scene.run(progress=3)  # refused before it starts: the last run is still the interrupted one
    with pytest.raises(RuntimeError, match='no finished run'):
        scene.swarms
    scene.run()
    assert len(scene.swarms['ball']['positions']) > 100 and scene._repr_svg_().startswith('<?xml')
    # A later interrupted run keeps the last finished run's flies.
    before = scene.swarms['ball']['positions']
    with pytest.raises(KeyboardInterrupt):
        scene.run(progress=stop)
    assert np.array_equal(scene.swarms['ball']['positions'], before)
    # A run that failed is run again, to raise its error again.
    small = vf.Scene(CURVED, volumes={'main': vol}, max_particles=5)
    for _ in range(2):
        with pytest.raises(ValueError, match='max-particles'):
            small.swarms


def test_wrong_argument_types_are_one_line_type_errors():
    vol = vf.Volume.from_numpy(ball(16))
    text = vf.iso_scene(100)
    cases = [
        (lambda: vf.Scene(text, volumes={'main': vol}, threads='4'), 'threads: expected an int, got str'),
        (lambda: vf.Scene(text, volumes={'main': vol}, seed='x'), 'seed: expected an int, got str'),
        (lambda: vf.Scene(text, volumes={'main': vol}, seed=1.5), 'seed: expected an int, got float'),
        (lambda: vf.Scene(text, volumes={'main': vol}, backend=None), 'backend: expected a str, got NoneType'),
        (lambda: vf.Scene(text, volumes={'main': vol}, max_memory=1.5), 'max_memory: expected a number of bytes'),
        (lambda: vf.Scene(text, volumes={'main': vol}, max_particles='many'), 'max_particles: expected an int'),
        (lambda: vf.Scene(text, volumes={'main': vol}).render(format=None), 'format: expected a str'),
        (lambda: vf.Scene(text, volumes={'main': vol}).render(dpi='high'), 'dpi: expected a number, got str'),
        (lambda: vf.Scene(text, volumes={'main': vol}).write(out_dir=3), 'out_dir: expected a path'),
        (lambda: vf.iso_scene(100, style=2), 'style: expected a str, got int'),
    ]
    for make, words in cases:
        with pytest.raises(TypeError) as e:
            make()
        assert words in str(e.value) and '\n' not in str(e.value) and len(str(e.value)) < 200, str(e.value)
    # An array where a Volume belongs: a hint, not a repr.
    with pytest.raises(ValueError, match=r'not numpy.ndarray \(Volume.from_numpy makes a Volume') as e:
        vf.Scene(text, volumes={'main': np.zeros((61, 73, 61))})
    assert len(str(e.value)) < 200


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
try:
    scene.swarms
    print("ran again")
except RuntimeError as e:
    print(e)
'''


def test_ctrl_c_raises_keyboard_interrupt_promptly():
    r = subprocess.run([sys.executable, '-c', CTRL_C], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    words = r.stdout.split()
    assert words[0] == 'interrupted', r.stdout
    assert float(words[1]) < 3.0, 'KeyboardInterrupt came %s s after Ctrl-C' % words[1]
    assert 'no finished run' in r.stdout.splitlines()[1], r.stdout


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
