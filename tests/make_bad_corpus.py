#!/usr/bin/env python3
"""Writes the malformed-input corpus (tests/test_bad_corpus.cpp runs it at
test time into the build tree): usage make_bad_corpus.py OUTDIR [VOLUMEFLIES].

Every case is one input the CLI must refuse with exit code 2, a one-line
message naming the file, and no output file. OUTDIR/cases.tsv lists them as
"command<TAB>file<TAB>file the message names<TAB>what it is"; command is "info" (a volume) or "render"
(a scene). Cases are built from the valid files of fuzz/make_seeds.py, so
they differ from an accepted file only by the fault they carry. With the
volumeflies binary given, .vdb cases are made by converting a valid file.
"""
import gzip
import os
import shutil
import struct
import subprocess
import sys
import zlib

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "fuzz"))
import make_seeds as g  # noqa: E402

VALUES = g.VALUES
FLOATS = struct.pack("<64f", *[float(i) for i in range(64)])


# Cases whose message names another file than the case itself: a scene
# whose volume is at fault names the volume.
NAMES = {
    "scene-missing-volume.toml": "no-such.nrrd",
    "scene-bad-volume.toml": "nrrd-sizes-lie.nrrd",
    "nhdr-data-short.nhdr": "short.raw",
    "mhd-huge-dims.mhd": "data.raw",
    "desc-corrupt-zlib.desc": "bad.zlib",
}


def flip(data, at, mask=0xFF):
    b = bytearray(data)
    b[at] ^= mask
    return bytes(b)


def cases(out):
    """Yields (command, name, bytes or None, what); None: made elsewhere."""
    raw = g.nrrd()
    header_end = raw.index(b"\n\n") + 2
    # NRRD, truncated at each header line boundary and inside the data.
    lines = [i + 1 for i, c in enumerate(raw[:header_end]) if c == ord("\n")]
    for n, cut in enumerate(lines[:-1]):
        yield "info", "nrrd-cut-line%d.nrrd" % (n + 1), raw[:cut], "NRRD cut after header line %d" % (n + 1)
    yield "info", "nrrd-cut-data.nrrd", raw[:header_end + 30], "NRRD raw data cut short"
    yield "info", "nrrd-empty.nrrd", b"", "empty file"
    yield "info", "nrrd-sizes-lie.nrrd", raw.replace(b"sizes: 4 4 4", b"sizes: 400 400 400"), "sizes larger than the data"
    yield "info", "nrrd-zero-size.nrrd", raw.replace(b"sizes: 4 4 4", b"sizes: 0 4 4"), "a zero size"
    yield "info", "nrrd-absurd-size.nrrd", raw.replace(b"sizes: 4 4 4", b"sizes: 100000 100000 100000"), "10^15 voxels"
    yield "info", "nrrd-overflow-size.nrrd", raw.replace(b"sizes: 4 4 4", b"sizes: 4294967296 4294967296 4294967296"), "a product that overflows 64 bits"
    # (NRRD's own negative spacings are valid: they flip the axis.)
    yield "info", "nrrd-zero-spacing.nrrd", raw.replace(
        b"space directions: (1,0,0) (0,1,0) (0,0,2)\nspace origin: (0,0,0)\n", b"spacings: 1 0 2\n").replace(
        b"space: left-posterior-superior\n", b""), "zero spacing"
    yield "info", "nrrd-zero-direction.nrrd", raw.replace(b"(0,0,2)", b"(0,0,0)"), "a zero-length axis direction"
    yield "info", "nrrd-unknown-type.nrrd", raw.replace(b"type: uchar", b"type: quaternion"), "unknown type"
    yield "info", "nrrd-unknown-encoding.nrrd", raw.replace(b"encoding: raw", b"encoding: lz4"), "unknown encoding"
    yield "info", "nrrd-bzip2.nrrd", raw.replace(b"encoding: raw", b"encoding: bzip2"), "unsupported compressor"
    gz = g.nrrd("gzip")
    gz_start = gz.index(b"\n\n") + 2
    yield "info", "nrrd-corrupt-gzip.nrrd", flip(gz, gz_start + 12), "corrupt gzip stream"
    yield "info", "nrrd-cut-gzip.nrrd", gz[:gz_start + 20], "gzip stream cut short"
    yield "info", "nrrd-wrong-magic.nrrd", raw.replace(b"NRRD0004", b"NRRX0004"), "wrong magic"
    yield "info", "nrrd-nan.nrrd", g.nrrd("ascii", "float", endian=False).replace(b" 20 ", b" nan "), "NaN sample"
    yield "info", "nrrd-inf.nrrd", g.nrrd("raw", "float", FLOATS[:40] + struct.pack("<f", float("inf")) + FLOATS[44:]), "infinite sample"
    yield "info", "nrrd-duplicate-key.nrrd", raw.replace(b"encoding: raw", b"type: uchar\nencoding: raw"), "field given twice"
    yield "info", "nrrd-hex-huge.nrrd", b"NRRD0004\ntype: double\ndimension: 3\nsizes: 1290 1290 1290\nendian: little\nencoding: hex\n\n00ff\n", "hex data promising 17 GB (issue 10)"
    # Detached headers and their data files.
    yield "info", "nhdr-outside-relative.nhdr", g.nhdr("../../../../../../../../etc/passwd"), "data file escaping with .."
    yield "info", "nhdr-outside-absolute.nhdr", g.nhdr("/etc/shadow"), "absolute data file"
    yield "info", "nhdr-missing-data.nhdr", g.nhdr("no-such.raw"), "missing data file"
    yield "info", "nhdr-data-directory.nhdr", g.nhdr("subdir"), "data file is a directory"
    yield "info", "nhdr-data-fifo.nhdr", g.nhdr("fifo.raw"), "data file is a FIFO"
    yield "info", "nhdr-list-short.nhdr", g.nhdr("LIST 2")[:-1] + b"\nslice0.raw\nslice1.raw\n", "LIST names too few files"
    yield "info", "nhdr-data-short.nhdr", g.nhdr("short.raw"), "data file too short"
    # MetaImage.
    mha = g.metaimage()
    yield "info", "mha-huge-dims.mha", mha.replace(b"DimSize = 4 4 4", b"DimSize = 1290 1290 1290"), "DimSize promising 8.6 GB (issue 10)"
    yield "info", "mhd-huge-dims.mhd", g.metaimage("data.raw").replace(b"DimSize = 4 4 4", b"DimSize = 1290 1290 1290"), "DimSize promising 8.6 GB, detached"
    yield "info", "mhd-outside-absolute.mhd", g.metaimage("/etc/passwd"), "ElementDataFile = /etc/passwd"
    yield "info", "mhd-outside-relative.mhd", g.metaimage("../../../../../../etc/passwd"), "ElementDataFile escaping with .."
    yield "info", "mha-cut-data.mha", mha[:-10], "LOCAL data cut short"
    yield "info", "mha-unknown-type.mha", mha.replace(b"MET_UCHAR", b"MET_QUATERNION"), "unknown element type"
    z = g.metaimage(compressed=True)
    yield "info", "mha-corrupt-zlib.mha", flip(z, len(z) - 20), "corrupt zlib stream"
    yield "info", "mha-2d.mha", mha.replace(b"NDims = 3", b"NDims = 2"), "2-D image"
    yield "info", "mha-negative-spacing.mha", mha.replace(b"ElementSpacing = 1 1 2", b"ElementSpacing = 1 -1 2"), "negative spacing"
    yield "info", "mha-no-datafile.mha", mha[:mha.index(b"ElementDataFile")], "header without ElementDataFile"
    yield "info", "mha-compressed-size-lies.mha", z.replace(b"CompressedDataSize = ", b"CompressedDataSize = 9"), "CompressedDataSize larger than the file"
    yield "info", "mha-headersize-past-end.mha", mha.replace(b"ElementType", b"HeaderSize = 100000\nElementType"), "HeaderSize past the end"
    yield "info", "mha-nan.mha", g.metaimage(type_="MET_FLOAT", binary=False, data=VALUES).replace(b" 20 ", b" nan "), "NaN sample"
    yield "info", "mha-binary-garbage.mha", bytes(range(256)) * 4, "binary garbage"
    # VTK XML ImageData.
    vti = g.vti()
    yield "info", "vti-huge-extent.vti", vti.replace(b'WholeExtent="0 3 0 3 0 3"', b'WholeExtent="0 1289 0 1289 0 1289"'), "WholeExtent promising 8.6 GB (issue 10)"
    yield "info", "vti-cut-xml.vti", vti[:200], "XML cut short"
    yield "info", "vti-unknown-compressor.vti", g.vti(compressed=True).replace(b"vtkZLibDataCompressor", b"vtkLZ4DataCompressor"), "unknown compressor"
    zv = g.vti(compressed=True)
    yield "info", "vti-corrupt-zlib.vti", flip(zv, len(zv) - 40), "corrupt zlib block"
    yield "info", "vti-wrong-root.vti", vti.replace(b"VTKFile", b"VTKFail"), "wrong root element"
    yield "info", "vti-negative-spacing.vti", vti.replace(b'Spacing="1 1 1"', b'Spacing="1 -1 1"'), "negative spacing"
    yield "info", "vti-nan.vti", g.vti("ascii", type_="Float32").replace(b" 20 ", b" nan "), "NaN sample"
    yield "info", "vti-size-lies.vti", vti.replace(struct.pack("<I", 64), struct.pack("<I", 6400), 1), "array header size that lies"
    yield "info", "vti-cut-appended.vti", vti[:vti.index(b"_") + 20], "appended data cut short"
    # NIfTI-1.
    nii = g.nifti()
    yield "info", "nifti-cut-header.nii", nii[:100], "header cut short"
    yield "info", "nifti-wrong-magic.nii", nii[:344] + b"xx1\0" + nii[348:], "wrong magic"
    yield "info", "nifti-zero-dim.nii", g.nifti(dims=(4, 0, 4)), "a zero dimension"
    yield "info", "nifti-absurd-dims.nii", g.nifti(dims=(32767, 32767, 32767)), "3.5 * 10^13 voxels"
    yield "info", "nifti-unknown-datatype.nii", nii[:70] + struct.pack("<h", 1536) + nii[72:], "float128 datatype"
    yield "info", "nifti-cut-data.nii", nii[:-5], "data cut short"
    ngz = g.nifti(gz=True)
    yield "info", "nifti-corrupt-gzip.nii.gz", flip(ngz, len(ngz) // 2), "corrupt gzip"
    yield "info", "nifti-inf.nii", g.nifti(16, FLOATS[:8] + struct.pack("<f", float("-inf")) + FLOATS[12:]), "infinite sample"
    # .desc + raw.
    yield "info", "desc-short-raw.desc", g.desc("short.raw"), "raw file too short"
    yield "info", "desc-unknown-key.desc", g.desc(extra="colour: red\n"), "unknown key"
    yield "info", "desc-outside.desc", g.desc("../../../../../../etc/passwd"), "raw file outside the folder"
    yield "info", "desc-corrupt-zlib.desc", g.desc("bad.zlib", compression="zlib"), "corrupt zlib"
    yield "info", "desc-zero-dims.desc", g.desc().replace(b"dims: 4 4 4", b"dims: 4 0 4"), "a zero dimension"
    yield "info", "desc-duplicate-key.desc", g.desc(extra="type: uint8\n"), "key given twice"
    yield "info", "desc-unknown-type.desc", g.desc(type_="complex64"), "unknown type"
    yield "info", "desc-negative-spacing.desc", g.desc().replace(b"spacing: 1 1 2", b"spacing: 1 1 -2"), "negative spacing"
    # OpenVDB.
    yield "info", "vdb-wrong-magic.vdb", b"this is not an OpenVDB file\n" * 4, "wrong magic"
    yield "info", "vdb-cut.vdb", None, "valid .vdb cut in half"
    yield "info", "vdb-cut-header.vdb", None, "valid .vdb cut inside its header"
    # Scenes.
    scene = (b'seed = 1\n[volume]\nfile = "good.nrrd"\n[output]\nfiles = ["out.svg"]\n'
             b'[[swarm]]\nname = "s"\n[[swarm.script]]\ntype = "InitIsoBruteforce"\niso = 100\n'
             b'step = 0.1\n[swarm.visualiser]\ntype = "Dots"\n')
    yield "render", "scene-wrong-type.toml", scene.replace(b"step = 0.1", b'step = "small"'), "a string where a number belongs"
    yield "render", "scene-unknown-visualiser.toml", scene.replace(b'type = "Dots"', b'type = "Crayon"'), "unknown visualiser"
    yield "render", "scene-unknown-behaviour.toml", scene.replace(b"InitIsoBruteforce", b"InitIsoTelepathy"), "unknown behaviour"
    yield "render", "scene-syntax.toml", scene.replace(b"[volume]", b"[volume"), "TOML syntax error"
    yield "render", "scene-unquoted-percent.toml", scene.replace(b"iso = 100", b"iso = 46.67%"), "unquoted percent"
    yield "render", "scene-duplicate-key.toml", scene.replace(b"seed = 1\n", b"seed = 1\nseed = 2\n"), "key given twice"
    yield "render", "scene-missing-volume.toml", scene.replace(b"good.nrrd", b"no-such.nrrd"), "volume file missing"
    yield "render", "scene-bad-volume.toml", scene.replace(b"good.nrrd", b"nrrd-sizes-lie.nrrd"), "volume file that is bad"
    yield "render", "scene-unknown-key.toml", scene.replace(b"seed = 1\n", b"seed = 1\nspeed = 2\n"), "unknown key"
    yield "render", "scene-huge-steps.toml", scene.replace(b'type = "Dots"', b'type = "Dots"').replace(
        b"step = 0.1\n", b'step = 0.1\n[[swarm.script]]\ntype = "DistributeRandom"\nsteps = 4294967295\n'), "unbounded step count (issue 10)"


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit("usage: make_bad_corpus.py OUTDIR [VOLUMEFLIES]")
    out = sys.argv[1]
    binary = sys.argv[2] if len(sys.argv) == 3 else None
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(os.path.join(out, "subdir"))
    with open(os.path.join(out, "data.raw"), "wb") as f:
        f.write(VALUES)
    with open(os.path.join(out, "short.raw"), "wb") as f:
        f.write(VALUES[:40])
    with open(os.path.join(out, "bad.zlib"), "wb") as f:
        f.write(flip(zlib.compress(VALUES), 6))
    for z in range(4):
        with open(os.path.join(out, "slice%d.raw" % z), "wb") as f:
            f.write(VALUES[16 * z:16 * z + 16])
    os.mkfifo(os.path.join(out, "fifo.raw"))
    with open(os.path.join(out, "good.nrrd"), "wb") as f:
        f.write(g.nrrd())
    rows = []
    for command, name, data, what in cases(out):
        path = os.path.join(out, name)
        if data is None:
            if not binary:
                continue
            full = os.path.join(out, "good.vdb")
            if not os.path.exists(full):
                subprocess.run([binary, "--quiet", "convert", os.path.join(out, "good.nrrd"), full],
                               check=True)
            with open(full, "rb") as f:
                vdb = f.read()
            data = vdb[:len(vdb) // 2] if name == "vdb-cut.vdb" else vdb[:60]
        with open(path, "wb") as f:
            f.write(data)
        rows.append("%s\t%s\t%s\t%s\n" % (command, name, NAMES.get(name, name), what))
    with open(os.path.join(out, "cases.tsv"), "w") as f:
        f.writelines(rows)
    print("%d cases in %s" % (len(rows), out))


if __name__ == "__main__":
    main()
