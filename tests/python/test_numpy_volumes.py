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
    # The frame follows what is given: an affine is nibabel's, so RAS; spacing and
    # origin, or nothing, LPS. A frame given wins.
    assert vf.Volume.from_numpy(np.zeros((4, 4, 4), np.uint8), affine=affine).frame == 'RAS'
    assert vf.Volume.from_numpy(np.zeros((4, 4, 4), np.uint8), affine=affine, frame='LPS').frame == 'LPS'
    assert vf.Volume.from_numpy(np.zeros((4, 4, 4), np.uint8), spacing=(1, 1, 2)).frame == 'LPS'
    assert vf.Volume.from_numpy(np.zeros((4, 4, 4), np.uint8), frame=None).frame == 'LPS'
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


BLOB_SCENE = '''
[volume]
file = "blob.nii.gz"

[output]
files = ["flies.ply"]

[[swarm]]
name = "blob"

[[swarm.script]]
type = "InitIsoBruteforce"
iso = 500
step = 0.03

[swarm.visualiser]
type = "StippleScaled"
'''


def ply_vertices(path):
    """The vertex element of a binary little-endian PLY (output/ply_writer.h) as a numpy record array."""
    data = open(path, 'rb').read()
    end = data.index(b'end_header\n') + len(b'end_header\n')
    header = data[:end].decode().splitlines()
    n = next(int(line.split()[2]) for line in header if line.startswith('element vertex'))
    types = {'float': '<f4', 'uchar': 'u1', 'ushort': '<u2', 'int': '<i4'}
    fields = [(line.split()[2], types[line.split()[1]]) for line in header if line.startswith('property')]
    return np.frombuffer(data, dtype=fields, count=n, offset=end)


def test_a_nibabel_affine_puts_the_flies_where_the_cli_does(cli, tmp_path):
    """A NIfTI read by nibabel and given as an array with its affine, no frame
    said, gives the flies the CLI gives for the file: the affine is taken as
    RAS, nibabel's convention, not as LPS (which would turn the head 180
    degrees). Compared three ways: with vf.load (the CLI's loader), with a
    scene file naming the NIfTI (the CLI's whole path, in the module), and
    with the CLI's PLY of the flies."""
    nibabel = pytest.importorskip('nibabel', reason='nibabel is not installed (Debian: python3-nibabel)')
    # An off-centre blob, an x flip and an origin away from 0: a wrong frame moves it.
    ct = np.zeros((24, 20, 16), dtype=np.int16)
    ct[ball(24, radius=5, centre=(15, 8, 6))[:, :20, :16] > 0] = 1000
    affine = np.array([[-1.5, 0, 0, 40], [0, 1.2, 0, -25], [0, 0, 2.0, 12], [0, 0, 0, 1]])
    nibabel.save(nibabel.Nifti1Image(ct, affine), str(tmp_path / 'blob.nii.gz'))
    (tmp_path / 'blob.toml').write_text(BLOB_SCENE)
    img = nibabel.load(str(tmp_path / 'blob.nii.gz'))

    stored = vf.Volume.from_numpy(np.asanyarray(img.dataobj), affine=img.affine)
    proxy = vf.Volume.from_numpy(img.dataobj, affine=img.affine)  # an ArrayProxy: read through numpy.asarray
    assert stored.frame == proxy.frame == 'RAS' and stored.dtype == proxy.dtype == 'int16'
    assert np.array_equal(stored.to_numpy(), proxy.to_numpy())

    def positions(**volumes):
        return vf.Scene(tmp_path / 'blob.toml', **volumes).swarms['blob']['positions']
    by_file = positions()
    assert len(by_file) > 200
    for vol in (stored, proxy, vf.load(str(tmp_path / 'blob.nii.gz'))):
        p = positions(volumes={'main': vol})
        assert p.shape == by_file.shape and np.abs(p - by_file).max() < 1e-4
    # The blob's centre, from RAS to LPS: x and y change sign.
    ras = (img.affine @ [15, 8, 6, 1])[:3]
    assert np.abs(by_file.mean(axis=0) - ras * [-1, -1, 1]).max() < 0.3

    cli('render', str(tmp_path / 'blob.toml'), '--out', str(tmp_path / 'cli'))
    ply = ply_vertices(tmp_path / 'cli' / 'flies.ply')  # the file's own RAS axes
    lps = np.column_stack([-ply['x'], -ply['y'], ply['z']])
    assert lps.shape == by_file.shape and np.abs(lps - by_file).max() < 1e-3


def test_array_likes_are_accepted():
    a = (np.arange(4 * 5 * 6) % 7).reshape(4, 5, 6).astype(np.float64)
    from_list = vf.Volume.from_numpy(a.tolist(), spacing=(1, 2, 3))
    from_array = vf.Volume.from_numpy(a, spacing=(1, 2, 3))
    assert from_list.shape == from_array.shape and from_list.dtype == from_array.dtype == 'float64'
    assert from_list.range == from_array.range and np.array_equal(from_list.to_numpy(), from_array.to_numpy())
    # Python ints become numpy's int64, as numpy.asarray makes them.
    ints = vf.Volume.from_numpy(a.astype(int).tolist())
    assert ints.dtype == 'int64' and np.array_equal(ints.to_numpy(), a.astype(np.float32))
    # Anything with __array__, and tuples.
    class Proxy:
        def __array__(self, dtype=None):
            return a
    assert np.array_equal(vf.Volume.from_numpy(Proxy()).to_numpy(), from_array.to_numpy())
    assert vf.Volume.from_numpy(tuple(a.tolist())).shape == (4, 5, 6)


def one_line_type_error(call, *words):
    with pytest.raises(TypeError) as e:
        call()
    message = str(e.value)
    assert '\n' not in message and len(message) < 200, message
    for w in words:
        assert w in message, (w, message)


def test_wrong_types_are_one_line_type_errors():
    big = np.zeros((61, 73, 61)).tolist()
    strings = np.full((61, 73, 61), 'air').tolist()
    expected = "expected a 3-D numpy array or an array-like (e.g. nibabel's img.dataobj), got "
    for arg, name in [({'a': 1}, 'dict'), ('scan.nii.gz', 'str'), (strings, 'list'), (None, 'NoneType'),
                      (3, 'int'), ({1, 2}, 'set')]:
        one_line_type_error(lambda: vf.Volume.from_numpy(arg), 'Volume.from_numpy: ' + expected + name)
    # A call matching no signature names the argument, not the megabyte of list.
    one_line_type_error(lambda: vf.Volume.from_numpy(big, fram='RAS'), "unexpected keyword argument 'fram'")
    one_line_type_error(lambda: vf.Volume.from_numpy(big, 1, 1, None, 'LPS', 'xyz'), 'at most 5 positional')
    one_line_type_error(lambda: vf.Volume.from_numpy(big, array=big), "multiple values for argument 'array'")
    one_line_type_error(lambda: vf.Volume.from_numpy(), "missing required argument 'array'")
    a = np.zeros((4, 4, 4), np.uint8)
    one_line_type_error(lambda: vf.Volume.from_numpy(a, frame=1), 'frame: expected a str, got int')
    one_line_type_error(lambda: vf.Volume.from_numpy(a, axes=['x', 'y', 'z']), 'axes: expected a str, got list')
    one_line_type_error(lambda: vf.Volume.from_numpy(a).to_numpy(axes=0), 'axes: expected a str, got int')
    one_line_type_error(lambda: vf.load(3), 'path: expected a path')
    one_line_type_error(lambda: vf.load('x.nii', allow_outside_data='no'),
                        'allow_outside_data: expected True or False')
    one_line_type_error(lambda: vf.load('x.nii', layer=1.5), 'layer: expected an int, got float')
    one_line_type_error(lambda: vf.dicom_series(None), 'path: expected a path')
    # Ragged lists are arrays of the wrong shape: a ValueError, one line.
    with pytest.raises(ValueError, match='not a regular array') as e:
        vf.Volume.from_numpy([[[1, 2], [3]]])
    assert '\n' not in str(e.value)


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
