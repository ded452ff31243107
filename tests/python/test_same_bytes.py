"""Same inputs, same seed: the module gives the CLI's bytes (issue 24, 1)."""
import os
import pathlib

import numpy as np
import pytest

import volumeflies as vf
from conftest import SOURCE, png_pixels, scan


def files_of(folder):
    return {p.name: p.read_bytes() for p in pathlib.Path(folder).iterdir() if p.is_file()}


def test_demo_scene_gives_the_cli_bytes(cli, tmp_path):
    cli('demo', '--out', str(tmp_path / 'cli'), '--seed', '3')
    scene = vf.Scene(vf.demo_scene(), seed=3)
    written = scene.write(tmp_path / 'py')
    assert sorted(os.path.basename(p) for p in written) == ['head.pdf', 'head.png', 'head.svg']
    expected = files_of(tmp_path / 'cli')
    assert files_of(tmp_path / 'py') == expected
    # render() in memory: the same SVG text and PDF bytes as the files.
    assert scene.render().encode() == expected['head.svg']
    assert scene.render(format='pdf') == expected['head.pdf']
    assert scene._repr_svg_().encode() == expected['head.svg']


def test_png_pixels_are_the_cli_files(cli, tmp_path):
    cli('phantom', '--shape', 'sphere', '--size', '40', '-o', str(tmp_path / 'ball.vdb'))
    (tmp_path / 'ball.toml').write_text(vf.iso_scene(127.5))
    cli('render', str(tmp_path / 'ball.toml'), '--out', str(tmp_path / 'cli'), '--set', 'volume.file="ball.vdb"',
        '--set', 'output.files=["ball.png"]', '--set', 'output.dpi=30')
    scene = vf.Scene(vf.iso_scene(127.5), volumes={'main': vf.load(str(tmp_path / 'ball.vdb'))})
    pixels = scene.render(format='png', dpi=30)
    assert pixels.dtype == np.uint8 and pixels.shape[2] == 4
    assert np.array_equal(pixels, png_pixels(tmp_path / 'cli' / 'ball.png'))


def test_a_scan_gives_the_cli_bytes(cli, tmp_path):
    mha = scan('LIDC2.mha')
    sample = pathlib.Path(SOURCE) / 'samples' / 'lidc2-bone.toml'
    cli('render', str(sample), '--out', str(tmp_path / 'cli'))
    expected = files_of(tmp_path / 'cli')
    # The scene file as the CLI reads it, and its volume loaded in Python.
    scene = vf.Scene(sample, volumes={'main': vf.load(mha)})
    assert repr(vf.Scene(str(sample))).startswith('<volumeflies.Scene ' + str(sample))  # a str naming a file
    scene.write(tmp_path / 'py')
    assert files_of(tmp_path / 'py') == expected
    svg = [v for k, v in expected.items() if k.endswith('.svg')]
    assert svg and scene.render().encode() == svg[0]
