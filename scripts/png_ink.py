#!/usr/bin/env python3
"""Ink in a PNG: the pixels inked (luminance below half), the pixels touched
by any ink (at least a tenth: the area a drawing covers, however often it
is stroked there) and the mean ink (1 - mean luminance, alpha over white
paper), for comparing renders of one figure. Reads 8-bit grey, grey+alpha, RGB and RGBA PNGs without libraries.
usage: png_ink.py FILE.png..."""
import json
import struct
import sys
import zlib


def rows(path):
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        sys.exit(f"{path}: not a PNG")
    pos, idat, head = 8, b"", None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            head = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    w, h, depth, colour, _, _, interlace = head
    channels = {0: 1, 4: 2, 2: 3, 6: 4}.get(colour)
    if depth != 8 or channels is None or interlace:
        sys.exit(f"{path}: only 8-bit, non-interlaced grey/RGB(A) PNGs")
    raw, stride, prev = zlib.decompress(idat), w * channels, bytearray(w * channels)
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - channels] if i >= channels else 0
            b, c = prev[i], prev[i - channels] if i >= channels else 0
            if f == 1: line[i] = (line[i] + a) & 255
            elif f == 2: line[i] = (line[i] + b) & 255
            elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        yield w, channels, line
        prev = line


def measure(path):
    inked, touched, ink, n, width, height = 0, 0, 0.0, 0, 0, 0
    for w, ch, line in rows(path):
        width, height = w, height + 1
        for x in range(w):
            px = line[x * ch:(x + 1) * ch]
            lum = px[0] if ch < 3 else 0.2126 * px[0] + 0.7152 * px[1] + 0.0722 * px[2]
            alpha = px[-1] / 255 if ch in (2, 4) else 1.0
            lum = 255 - alpha * (255 - lum)
            inked += lum < 128
            touched += lum < 229.5
            ink += 1 - lum / 255
            n += 1
    return {"png": path, "width": width, "height": height, "pixels": n, "inked_px": inked, "touched_px": touched,
            "mean_ink": round(ink / n, 5)}


if __name__ == "__main__":
    for path in sys.argv[1:]:
        print(json.dumps(measure(path)))
