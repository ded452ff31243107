#!/usr/bin/env python3
"""Writes the fuzz seed corpus: small valid files of every format the
loaders read, one folder per fuzz target (usage: make_seeds.py OUTDIR).

Detached headers (.nhdr, .mhd, .desc) name the data files that
fuzz/fuzz_support.h writes beside each input: data.raw (4x4x4 uint8),
data16.raw (4x4x4 int16), data.raw.gz, data.zlib and slice0..3.raw /
slice000..003.raw (4x4 uint8 each). tests/make_bad_corpus.py builds its
malformed cases from the same generators, so both stay in step with what
the loaders accept.
"""
import base64
import gzip
import os
import shutil
import struct
import sys
import zlib

VALUES = bytes(i * 4 for i in range(64))  # what data.raw holds


def nrrd(encoding="raw", type_="uchar", data=VALUES, extra="", endian=True):
    head = "NRRD0004\ntype: %s\ndimension: 3\nsizes: 4 4 4\n" % type_
    head += "space: left-posterior-superior\nspace directions: (1,0,0) (0,1,0) (0,0,2)\n"
    head += "space origin: (0,0,0)\n"
    if endian:
        head += "endian: little\n"
    head += "encoding: %s\n%s\n" % (encoding, extra)
    if encoding == "raw":
        body = data
    elif encoding == "gzip":
        body = gzip.compress(data, mtime=0)
    elif encoding == "ascii":
        body = " ".join(str(b) for b in data).encode() + b"\n"
    elif encoding == "hex":
        body = data.hex().encode() + b"\n"
    else:
        body = data
    return head.encode() + body


def nhdr(datafile="data.raw", encoding="raw", type_="uchar", extra=""):
    head = "NRRD0005\ntype: %s\ndimension: 3\nsizes: 4 4 4\nspacings: 1 1 1.5\n" % type_
    head += "endian: little\nencoding: %s\n%s" % (encoding, extra)
    return (head + "data file: %s\n" % datafile).encode()


def metaimage(datafile="LOCAL", type_="MET_UCHAR", data=VALUES, compressed=False, binary=True,
              extra=""):
    head = ("ObjectType = Image\nNDims = 3\nBinaryData = %s\nBinaryDataByteOrderMSB = False\n"
            % ("True" if binary else "False"))
    if compressed:
        body = zlib.compress(data)
        head += "CompressedData = True\nCompressedDataSize = %d\n" % len(body)
    else:
        body = data if binary else (" ".join(str(b) for b in data) + "\n").encode()
    head += "TransformMatrix = 1 0 0 0 1 0 0 0 1\nOffset = 0 0 0\nElementSpacing = 1 1 2\n"
    head += "DimSize = 4 4 4\nElementType = %s\n%sElementDataFile = %s\n" % (type_, extra, datafile)
    return head.encode() + (body if datafile == "LOCAL" else b"")


def vti(fmt="appended", compressed=False, encoding="raw", data=VALUES, pieces=1, type_="UInt8"):
    """VTK XML ImageData 4x4x4 (pieces=2 splits it along z)."""
    def block(payload):
        if compressed:
            z = zlib.compress(payload)
            return struct.pack("<IIII", 1, len(payload), len(payload), len(z)) + z
        return struct.pack("<I", len(payload)) + payload

    comp = ' compressor="vtkZLibDataCompressor"' if compressed else ""
    xml = ('<?xml version="1.0"?>\n<VTKFile type="ImageData" version="1.0" '
           'byte_order="LittleEndian" header_type="UInt32"%s>\n' % comp)
    xml += '<ImageData WholeExtent="0 3 0 3 0 3" Origin="0 0 0" Spacing="1 1 1">\n'
    appended = b""
    slab = len(data) // pieces
    for p in range(pieces):
        z0, z1 = (0, 3) if pieces == 1 else (p * 4 // pieces, (p + 1) * 4 // pieces - 1)
        part = data[p * slab:(p + 1) * slab]
        xml += '<Piece Extent="0 3 0 3 %d %d"><PointData Scalars="v">\n' % (z0, z1)
        attrs = 'type="%s" Name="v" NumberOfComponents="1"' % type_
        if fmt == "ascii":
            xml += '<DataArray %s format="ascii">%s</DataArray>\n' % (
                attrs, " ".join(str(b) for b in part))
        elif fmt == "binary":
            xml += '<DataArray %s format="binary">%s</DataArray>\n' % (
                attrs, base64.b64encode(block(part)).decode())
        else:
            b = block(part)
            if encoding == "base64":
                b = base64.b64encode(b)
            xml += '<DataArray %s format="appended" offset="%d"/>\n' % (attrs, len(appended))
            appended += b
        xml += "</PointData></Piece>\n"
    xml += "</ImageData>\n"
    out = xml.encode()
    if fmt == "appended":
        out += ('<AppendedData encoding="%s">\n_' % encoding).encode() + appended
        out += b"\n</AppendedData>\n"
    return out + b"</VTKFile>\n"


def nifti(datatype=2, data=VALUES, sform=True, gz=False, dims=(4, 4, 4), pixdim=(1.0, 1.0, 1.0)):
    bitpix = {2: 8, 4: 16, 16: 32, 64: 64, 256: 8, 512: 16}[datatype]
    h = bytearray(348)
    struct.pack_into("<i", h, 0, 348)
    struct.pack_into("<8h", h, 40, 3, dims[0], dims[1], dims[2], 1, 1, 1, 1)
    struct.pack_into("<hh", h, 70, datatype, bitpix)
    struct.pack_into("<8f", h, 76, 1.0, pixdim[0], pixdim[1], pixdim[2], 0, 0, 0, 0)
    struct.pack_into("<f", h, 108, 352.0)
    struct.pack_into("<ff", h, 112, 1.0, 0.0)  # scl_slope, scl_inter
    if sform:
        struct.pack_into("<hh", h, 252, 0, 1)  # qform_code, sform_code
        struct.pack_into("<12f", h, 280, pixdim[0], 0, 0, -2, 0, pixdim[1], 0, -2,
                         0, 0, pixdim[2], -2)
    h[344:348] = b"n+1\0"
    out = bytes(h) + b"\0\0\0\0" + data
    return gzip.compress(out, mtime=0) if gz else out


def desc(file="data.raw", type_="uint8", compression=None, extra=""):
    text = "file: %s\ndims: 4 4 4\ntype: %s\n" % (file, type_)
    if type_ not in ("uint8", "int8"):
        text += "endian: little\n"
    text += "spacing: 1 1 2\norigin: 0 0 0\n"
    if compression:
        text += "compression: %s\n" % compression
    return (text + extra).encode()


def seeds(source_dir):
    """{target: {name: bytes}}; scene seeds are the project's sample scenes."""
    int16 = bytes(range(128))
    floats = struct.pack("<64f", *[float(i) / 3 for i in range(64)])
    out = {
        "nrrd": {
            "raw.nrrd": nrrd(), "gzip.nrrd": nrrd("gzip"), "ascii.nrrd": nrrd("ascii"),
            "hex.nrrd": nrrd("hex"), "short.nrrd": nrrd("raw", "short", int16),
            "float-gzip.nrrd": nrrd("gzip", "float", floats),
            "4d.nrrd": nrrd().replace(b"dimension: 3\nsizes: 4 4 4", b"dimension: 4\nsizes: 1 4 4 4")
                             .replace(b"space directions: (1,0,0)", b"space directions: none (1,0,0)"),
        },
        "nhdr": {
            "raw.nhdr": nhdr(), "short.nhdr": nhdr("data16.raw", type_="short"),
            "gzip.nhdr": nhdr("data.raw.gz", "gzip"),
            "list.nhdr": nhdr("LIST 2", extra="")[:-1] + b"\nslice0.raw\nslice1.raw\nslice2.raw\nslice3.raw\n",
            "pattern.nhdr": nhdr("slice%03d.raw 0 3 1 2"),
        },
        "mha": {
            "raw.mha": metaimage(), "zlib.mha": metaimage(compressed=True),
            "ascii.mha": metaimage(binary=False),
            "short.mha": metaimage(type_="MET_SHORT", data=int16),
            "float.mha": metaimage(type_="MET_FLOAT", data=floats),
        },
        "mhd": {
            "raw.mhd": metaimage("data.raw"), "short.mhd": metaimage("data16.raw", "MET_SHORT"),
            "list.mhd": metaimage("LIST") + b"slice0.raw\nslice1.raw\nslice2.raw\nslice3.raw\n",
            "pattern.mhd": metaimage("slice%d.raw 0 3 1"),
        },
        "vti": {
            "appended-raw.vti": vti(), "appended-base64.vti": vti(encoding="base64"),
            "appended-zlib.vti": vti(compressed=True), "binary.vti": vti("binary"),
            "binary-zlib.vti": vti("binary", compressed=True), "ascii.vti": vti("ascii"),
            "two-pieces.vti": vti(pieces=2), "float.vti": vti(data=floats, type_="Float32"),
        },
        "nifti": {
            "uint8.nii": nifti(), "int16.nii": nifti(4, int16), "float.nii": nifti(16, floats),
            "gz.nii": nifti(gz=True), "qform.nii": nifti(sform=False),
        },
        "desc": {
            "raw.desc": desc(), "short.desc": desc("data16.raw", "int16"),
            "gzip.desc": desc("data.raw.gz", compression="gzip"),
            "zlib.desc": desc("data.zlib", compression="zlib"),
        },
        "scene": {},
        # The preview's requests: a first byte picking the request
        # (fuzz_preview.cpp: 0-4 POST /api/set), then the body.
        "preview": {
            "visualiser.json": b'\0{"set": {"swarm.1.visualiser.threshold": 0.5}}',
            "camera.json": b'\1{"set": {"camera.azimuth": 40, "camera.elevation": -20, "camera.zoom": 1.3}}',
            "script.json": b'\2{"set": {"swarm.1.script.2.steps": 2}}',
            "iso.json": b'\3{"set": {"swarm.1.script.1.iso": "40%"}}',
            "bad-value.json": b'\4{"set": {"camera.elevation": 120, "light.azimuth": null}}',
            "not-object.json": b'\0{"set": [1, {"a": [2]}]}',
            "truncated.json": b'\0{"set": {"swarm.1.visualiser',
            "state.json": b'\5',
            "svg.json": b'\6',
            "method.json": b'\7{}',
        },
    }
    samples = os.path.join(source_dir, "samples")
    for name in sorted(os.listdir(samples)):
        if name.endswith(".toml"):
            with open(os.path.join(samples, name), "rb") as f:
                out["scene"][name] = f.read()
    return out


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: make_seeds.py OUTDIR")
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    for target, files in seeds(root).items():
        d = os.path.join(sys.argv[1], target)
        shutil.rmtree(d, ignore_errors=True)
        os.makedirs(d)
        for name, data in files.items():
            with open(os.path.join(d, name), "wb") as f:
                f.write(data)


if __name__ == "__main__":
    main()
