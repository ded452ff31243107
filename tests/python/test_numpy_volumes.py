"""Volume.from_numpy: dtypes, memory orders, axes, frames; refusals as
ValueError with the CLI's one-line wording."""
import numpy as np
import pytest

import volumeflies as vf
from conftest import ball

# What a notebook user types: an array to an SVG (docs/python.md, "Three lines").
THREE_LINES = '''
vol = vf.Volume.from_numpy(ct, spacing=(0.7, 0.7, 1.25))
scene = vf.Scene(vf.iso_scene(300), volumes={"main": vol})
svg = scene.render()
'''


def test_the_three_lines_of_the_docs():
    docs = open(__import__('conftest').SOURCE + '/docs/python.md').read()
    assert THREE_LINES.strip() in docs, 'docs/python.md no longer shows the three lines this test runs'
    # A CT-like int16 array[x, y, z]: air, soft tissue, and a bone ball inside.
    ct = np.full((48, 48, 48), -1000, dtype=np.int16)
    ct[ball(48, radius=17) > 0] = 40
    ct[ball(48, radius=11) > 0] = 1200
    env = {'vf': vf, 'ct': ct}
    exec(THREE_LINES, env)
    svg = env['svg']
    assert svg.startswith('<?xml') and '<svg' in svg
    assert svg.count('<circle') + svg.count('<path') > 100


def test_memory_order_and_axes_give_the_same_volume():
    a = (np.arange(5 * 6 * 7) % 251).reshape(5, 6, 7).astype(np.uint16)  # a[x, y, z]
    c = vf.Volume.from_numpy(a)
    f = vf.Volume.from_numpy(np.asfortranarray(a))
    z = vf.Volume.from_numpy(np.ascontiguousarray(a.transpose(2, 1, 0)), axes='zyx')
    strided = vf.Volume.from_numpy(np.repeat(a, 2, axis=1)[:, ::2, :])
    big_endian = vf.Volume.from_numpy(a.astype('>u2'))
    assert c.shape == (5, 6, 7) and z.shape == (5, 6, 7)
    for v in (f, z, strided, big_endian):
        assert np.array_equal(v.to_numpy(), c.to_numpy())
    assert np.array_equal(c.to_numpy(), a.astype(np.float32))
    assert np.array_equal(c.to_numpy(axes='zyx'), a.transpose(2, 1, 0).astype(np.float32))
    assert c.dtype == 'uint16' and c.range == (0.0, 65535.0)


@pytest.mark.parametrize('dtype,name,lo,hi', [
    (np.uint8, 'uint8', 0, 255), (np.int8, 'int8', -128, 127), (np.int16, 'int16', -32768, 32767),
    (np.uint32, 'uint32', 0, 4294967295), (np.int64, 'int64', None, None), (np.float32, 'float32', 0, 7),
    (np.float64, 'float64', 0, 7)])
def test_every_dtype_the_loaders_take(dtype, name, lo, hi):
    v = vf.Volume.from_numpy((np.arange(8).reshape(2, 2, 2)).astype(dtype))
    assert v.dtype == name
    if lo is not None:
        assert v.range == (lo, hi)


@pytest.mark.parametrize('array,words', [
    (np.zeros((4, 4, 4), dtype=bool), 'dtype bool'),
    (np.zeros((4, 4, 4), dtype=np.float16), 'dtype float16'),
    (np.zeros((4, 4, 4), dtype=np.complex64), 'dtype complex64'),
    (np.zeros((4, 4)), r'expected a 3-D array, got shape \(4, 4\)'),
    (np.zeros((4, 4, 4, 1)), 'squeeze'),
    (np.zeros((4, 0, 4)), 'dimension 1 is zero'),
    (np.full((4, 4, 4), np.nan), 'contains NaN'),
])
def test_bad_arrays_are_value_errors(array, words):
    with pytest.raises(ValueError, match=words) as e:
        vf.Volume.from_numpy(array)
    assert '\n' not in str(e.value)


def test_bad_geometry_is_a_value_error():
    a = np.zeros((4, 4, 4), dtype=np.uint8)
    for kwargs, words in [({'spacing': (1, 0, 1)}, 'spacing must be positive'),
                          ({'spacing': (1, 1)}, 'three numbers'),
                          ({'direction': np.ones((3, 3))}, 'singular'),
                          ({'frame': 'RAI'}, 'frame "RAI"'),
                          ({'axes': 'xxy'}, 'axes'),
                          ({'affine': np.eye(4), 'spacing': (1, 1, 1)}, 'either affine')]:
        with pytest.raises(ValueError, match=words):
            vf.Volume.from_numpy(a, **kwargs)


def test_affine_and_frames_place_the_anatomy():
    # nibabel's convention: RAS, img.affine maps (i, j, k) to mm.
    affine = np.array([[0.5, 0, 0, -10], [0, 0.5, 0, 4], [0, 0, 2.0, 30], [0, 0, 0, 1]])
    v = vf.Volume.from_numpy(np.zeros((4, 4, 4), np.uint8), affine=affine, frame='RAS')
    assert v.spacing == (0.5, 0.5, 2.0) and v.origin == (-10.0, 4.0, 30.0) and v.frame == 'RAS'
    assert np.allclose(v.direction, np.eye(3))
    # A ball off centre towards +x: left in LPS (+x), right in RAS (-x in LPS).
    a = ball(32, radius=6, centre=(22, 15.5, 15.5))
    for frame, sign in [('LPS', 1), ('RAS', -1)]:
        scene = vf.Scene(vf.iso_scene(127.5), volumes={'main': vf.Volume.from_numpy(a, frame=frame)})
        x = scene.swarms['surface']['positions'][:, 0]
        assert np.sign(x.mean()) == sign and abs(abs(x.mean()) - 22) < 0.5


def test_nibabel_arrays_draw_as_the_nifti_file(tmp_path):
    nibabel = pytest.importorskip('nibabel', reason='nibabel is not installed (Debian: python3-nibabel)')
    ct = np.full((40, 36, 30), -1000, dtype=np.int16)
    ct[ball(40, radius=13)[:, :36, :30] > 0] = 900
    affine = np.array([[-0.8, 0, 0, 20], [0, 0.8, 0, -14], [0, 0, 1.5, 7], [0, 0, 0, 1]])
    path = str(tmp_path / 'ct.nii.gz')
    nibabel.save(nibabel.Nifti1Image(ct, affine), path)
    img = nibabel.load(path)
    # The stored type (np.asarray of dataobj) normalises as the file does.
    from_array = vf.Volume.from_numpy(np.asarray(img.dataobj), affine=img.affine, frame='RAS')
    from_file = vf.load(path)
    assert from_array.shape == from_file.shape and from_array.dtype == from_file.dtype == 'int16'
    assert np.allclose(from_array.spacing, from_file.spacing) and np.allclose(from_array.origin, from_file.origin)
    text = vf.iso_scene(0).replace('step = 0.005', 'step = 0.01')
    a = vf.Scene(text, volumes={'main': from_array}).render()
    b = vf.Scene(text, volumes={'main': from_file}).render()
    assert a == b and a.count('<circle') + a.count('<path') > 50


def docs_example(heading):
    """The first python code block under `heading` in docs/python.md."""
    docs = open(__import__('conftest').SOURCE + '/docs/python.md').read()
    rest = docs[docs.index(heading):]
    start = rest.index('```python\n') + len('```python\n')
    return rest[start:rest.index('```', start)]


def test_the_pydicom_example_reads_what_load_reads(tmp_path):
    pytest.importorskip('pydicom', reason='pydicom is not installed (Debian: python3-pydicom)')
    import subprocess
    from conftest import SOURCE, scan
    folder = tmp_path / 'series'
    subprocess.run([SOURCE + '/scripts/make-dicom-sample.sh', scan('LIDC2.mha'), str(folder)], check=True,
                   capture_output=True)
    env = {}
    exec(docs_example('### pydicom').replace('"series/"', repr(str(folder))), env)
    vol, loaded = env['vol'], vf.load(str(folder))
    assert vol.shape == loaded.shape and vol.frame == loaded.frame == 'LPS'
    assert np.allclose(vol.spacing, loaded.spacing, atol=1e-4) and np.allclose(vol.origin, loaded.origin, atol=1e-4)
    assert np.allclose(vol.direction, loaded.direction)
    assert np.array_equal(vol.to_numpy(), loaded.to_numpy())
    # Two series in one folder: listed, refused unless one is chosen.
    import pydicom
    by_position = sorted(folder.iterdir(), key=lambda p: float(pydicom.dcmread(p).ImagePositionPatient[2]))
    for i, p in enumerate(by_position):
        if i % 2:  # every other slice: two series of even spacing
            d = pydicom.dcmread(p)
            d.SeriesInstanceUID = d.SeriesInstanceUID[:60] + '.2'
            d.SeriesDescription = 'odd slices'
            d.save_as(p)
    series = vf.dicom_series(str(folder))
    assert [s['index'] for s in series] == [1, 2] and all(s['volume'] for s in series)
    odd = next(s for s in series if s['description'] == 'odd slices')
    even = next(s for s in series if s is not odd)
    assert (odd['files'], even['files'], even['shape']) == (66, 67, (256, 256, 67))
    with pytest.raises(ValueError, match='holds 2 image series'):
        vf.load(str(folder))
    assert vf.load(str(folder), series=odd['index']).shape == (256, 256, 66)
    assert vf.load(str(folder), series=even['uid']).shape == (256, 256, 67)
