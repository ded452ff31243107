#!/usr/bin/env python3
"""The marks render the same in the viewers people use (issue 22 §2): one
small scene with dots of fixed and varying size and strokes, written as SVG,
PDF and PNG by volumeflies, then the SVG through rsvg-convert and headless
Chromium and the PDF through pdftocairo, all at the PNG's size (300 dpi). Each
viewer's mean ink must lie within 2 % of the PNG's. (At 150 dpi poppler
draws every sub-pixel dot at least a pixel wide, +10.8 % ink on this scene,
and Chromium's antialiasing of them gives +3.7 %: print floors, not marks.) A viewer that is not
installed is skipped with a message; with none, the test is skipped (exit 77).
usage: check_viewers.py VOLUMEFLIES_BINARY"""
import importlib.util
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
spec = importlib.util.spec_from_file_location("png_ink", os.path.join(HERE, "..", "scripts", "png_ink.py"))
png_ink = importlib.util.module_from_spec(spec)
spec.loader.exec_module(png_ink)

SCENE = """seed = 1
[volume]
phantom = "head"
size = 64
[camera]
azimuth = 35
elevation = 15
zoom = 1.4
[output]
files = ["v.svg", "v.pdf", "v.png"]
width_mm = 50.8
height_mm = 50.8
dpi = 300
[[swarm]]
name = "skull"
[[swarm.script]]
type = "InitIsoBruteforce"
iso = "78%"
step = 0.012
[swarm.visualiser]
type = "StippleScaled"
max_size = "1 spacing"
[[swarm]]
name = "skin"
colour = "#8a5a44"
filter = false
[[swarm.script]]
type = "InitIsoBruteforce"
iso = "16%"
step = 0.012
[swarm.visualiser]
type = "Stipple"
size = "0.2 mm"
[[swarm]]
name = "outline"
copy_of = "skin"
depth_test = false
[swarm.visualiser]
type = "SilhouetteFollow"
width = "0.4 pt"
"""


def main():
    binary = sys.argv[1]
    work = tempfile.mkdtemp(prefix="vf-viewers-")
    try:
        scene = os.path.join(work, "v.toml")
        with open(scene, "w") as f:
            f.write(SCENE)
        subprocess.run([binary, "render", scene, "--quiet"], check=True, stdout=subprocess.DEVNULL)
        ours = png_ink.measure(os.path.join(work, "v.png"))
        w, h = ours["width"], ours["height"]
        dpi = 300
        views = {}
        if shutil.which("rsvg-convert"):
            out = os.path.join(work, "rsvg.png")
            subprocess.run(["rsvg-convert", "-d", str(dpi), "-p", str(dpi), "-o", out, os.path.join(work, "v.svg")],
                           check=True)
            views["rsvg-convert (SVG)"] = out
        else:
            print("skipped rsvg-convert: not installed (Debian librsvg2-bin)")
        if shutil.which("pdftocairo"):
            base = os.path.join(work, "poppler")
            subprocess.run(["pdftocairo", "-png", "-r", str(dpi), "-singlefile", os.path.join(work, "v.pdf"), base],
                           check=True)
            views["pdftocairo (PDF)"] = base + ".png"
        else:
            print("skipped pdftocairo: not installed (Debian poppler-utils)")
        chromium = shutil.which("chromium") or shutil.which("chromium-browser")
        if chromium:
            page = os.path.join(work, "v.html")
            with open(page, "w") as f:
                f.write(f'<html><body style="margin:0"><img src="v.svg" width="{w}" height="{h}"></body></html>')
            out = os.path.join(work, "chromium.png")
            subprocess.run([chromium, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                            "--force-device-scale-factor=1", f"--window-size={w},{h}", f"--screenshot={out}",
                            "file://" + page], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                           timeout=120)
            views["chromium (SVG)"] = out
        else:
            print("skipped chromium: not installed (Debian chromium)")
        if not views:
            print("no viewer installed: skipped")
            return 77
        failed = False
        print(f"volumeflies PNG: {w}x{h}, mean ink {ours['mean_ink']:.5f}")
        for name, path in views.items():
            got = png_ink.measure(path)
            if (got["width"], got["height"]) != (w, h):
                print(f"{name}: {got['width']}x{got['height']} pixels, not {w}x{h}")
                failed = True
                continue
            ratio = got["mean_ink"] / ours["mean_ink"]
            ok = abs(ratio - 1) <= 0.02
            failed |= not ok
            print(f"{name}: mean ink {got['mean_ink']:.5f} ({100 * (ratio - 1):+.2f} %) {'ok' if ok else 'FAILS (2 %)'}")
        return 1 if failed else 0
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
