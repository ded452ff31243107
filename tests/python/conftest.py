"""Shared pieces of the Python module's tests: where the CLI and the data
are (set by ctest, tests/python/run_pytest.py), small synthetic volumes,
and a PNG decoder to compare pixels with the CLI's files."""
import os
import struct
import subprocess
import zlib

import numpy as np
import pytest

SOURCE = os.environ.get('VF_SOURCE_DIR', os.path.join(os.path.dirname(__file__), '..', '..'))
DATA = os.environ.get('VF_SHARED_DATA', os.path.join(SOURCE, '..', 'shared', 'data'))


@pytest.fixture
def cli():
    binary = os.environ.get('VF_BINARY')
    if not binary or not os.path.exists(binary):
        pytest.skip('VF_BINARY is not set to the volumeflies binary (ctest sets it)')

    def run(*args, check=True):
        r = subprocess.run([binary, *args], capture_output=True, text=True)
        if check and r.returncode != 0:
            raise AssertionError(f'volumeflies {" ".join(args)}: exit {r.returncode}: {r.stderr}')
        return r
    return run


def scan(name):
    path = os.path.join(DATA, name)
    if not os.path.exists(path):
        pytest.skip(f'{path} is absent (the shared CT scans, ../shared/data)')
    return path


def ball(n=40, radius=None, centre=None, dtype=np.uint8, inside=255):
    """array[x, y, z]: `inside` within `radius` voxels of `centre`, 0 outside."""
    radius = radius if radius is not None else n * 0.35
    c = np.asarray(centre if centre is not None else [(n - 1) / 2] * 3, dtype=float)
    x, y, z = np.meshgrid(*[np.arange(n)] * 3, indexing='ij')
    r = np.sqrt((x - c[0]) ** 2 + (y - c[1]) ** 2 + (z - c[2]) ** 2)
    return np.where(r < radius, inside, 0).astype(dtype)


def png_pixels(path):
    """A PNG file's pixels as height x width x 4 uint8 RGBA. Cairo writes
    8-bit RGB when every pixel is opaque, RGBA otherwise; every row filter."""
    data = open(path, 'rb').read()
    assert data[:8] == b'\x89PNG\r\n\x1a\n'
    pos, idat = 8, b''
    while pos < len(data):
        length, kind = struct.unpack('>I4s', data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b'IHDR':
            w, h, depth, colour = struct.unpack('>IIBB', body[:10])
            assert depth == 8 and colour in (2, 6), 'expected 8-bit RGB or RGBA'
            n = 4 if colour == 6 else 3
        elif kind == b'IDAT':
            idat += body
        pos += 12 + length
    raw = zlib.decompress(idat)
    out = np.zeros((h, w * n), dtype=np.uint8)
    prev = np.zeros(w * n, dtype=np.int32)
    stride = w * n + 1
    for y in range(h):
        f, row = raw[y * stride], np.frombuffer(raw[y * stride + 1:(y + 1) * stride], dtype=np.uint8).astype(np.int32)
        cur = np.zeros(w * n, dtype=np.int32)
        if f in (0, 2):
            cur = (row + (prev if f == 2 else 0)) & 255
        else:
            for i in range(w * n):
                a = cur[i - n] if i >= n else 0
                b = prev[i]
                if f == 1:
                    p = a
                elif f == 3:
                    p = (a + b) // 2
                else:
                    c = prev[i - n] if i >= n else 0
                    pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                    p = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                cur[i] = (row[i] + p) & 255
        out[y] = cur
        prev = cur
    out = out.reshape(h, w, n)
    if n == 3:
        out = np.concatenate([out, np.full((h, w, 1), 255, dtype=np.uint8)], axis=2)
    return out
