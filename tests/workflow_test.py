#!/usr/bin/env python3
"""The cohort workflow (samples/workflow/Snakefile) on three generated scans,
one of them broken, with --cores 2: a figure per scan and view, the broken
scan in the report without stopping the others, a contact sheet, a rerun
that does nothing and leaves every byte, and a second run elsewhere that
gives the same figures. Exit 77 (skip) without snakemake.
Usage: workflow_test.py BINARY"""
import hashlib, os, shutil, subprocess, sys, tempfile

root = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..')
binary = os.path.abspath(sys.argv[1])
snakemake = shutil.which('snakemake')
if not snakemake:
    print('SKIP: snakemake is not installed (Debian: apt install snakemake)')
    sys.exit(77)
work = tempfile.mkdtemp(prefix='vf-workflow-')
scans = os.path.join(work, 'scans')
os.makedirs(scans)
for name, shape in (('ball', 'sphere'), ('ring', 'torus')):
    subprocess.run([binary, 'phantom', '--shape', shape, '--size', '40', '-o', os.path.join(scans, name + '.vdb')],
                   check=True, capture_output=True)
with open(os.path.join(scans, 'broken.nii'), 'wb') as f:
    f.write(b'\0' * 300)  # shorter than a NIfTI header


def write_two_series(folder):
    """A DICOM folder holding two CT series (a large and a small ball),
    written by pydicom with fixed UIDs so every run writes the same bytes."""
    import struct
    from pydicom.dataset import FileDataset, FileMetaDataset
    from pydicom.uid import CTImageStorage, ExplicitVRLittleEndian
    os.makedirs(folder)
    root, n, depth = '1.2.826.0.1.3680043.8.498.24', 24, 21
    c, cz = (n - 1) / 2, (depth - 1) / 2
    for k, radius in ((1, 9.0), (2, 5.0)):
        for z in range(depth):
            sop = f'{root}.{k}.{z + 1}'
            meta = FileMetaDataset()
            meta.MediaStorageSOPClassUID, meta.MediaStorageSOPInstanceUID = CTImageStorage, sop
            meta.TransferSyntaxUID = ExplicitVRLittleEndian
            ds = FileDataset(sop, {}, file_meta=meta, preamble=b'\0' * 128)
            ds.is_little_endian, ds.is_implicit_VR = True, False
            ds.SOPClassUID, ds.SOPInstanceUID = CTImageStorage, sop
            ds.StudyInstanceUID, ds.SeriesInstanceUID, ds.FrameOfReferenceUID = f'{root}.0', f'{root}.{k}', f'{root}.9'
            ds.Modality, ds.SeriesNumber, ds.InstanceNumber = 'CT', k, z + 1
            ds.SeriesDescription = f'ball {k}'
            ds.ImagePositionPatient = ['0', '0', str(2 * z)]
            ds.ImageOrientationPatient = ['1', '0', '0', '0', '1', '0']
            ds.PixelSpacing, ds.SliceThickness = ['2', '2'], '2'
            ds.Rows = ds.Columns = n
            ds.SamplesPerPixel, ds.PhotometricInterpretation = 1, 'MONOCHROME2'
            ds.BitsAllocated, ds.BitsStored, ds.HighBit, ds.PixelRepresentation = 16, 16, 15, 0
            ds.RescaleIntercept, ds.RescaleSlope = '0', '1'
            inside = [(x - c) ** 2 + (y - c) ** 2 + (z - cz) ** 2 < radius ** 2 for y in range(n) for x in range(n)]
            ds.PixelData = struct.pack(f'<{n * n}H', *(50000 if i else 0 for i in inside))
            ds.save_as(os.path.join(folder, f'{k}-{z:02d}.dcm'), write_like_original=False)


try:
    import pydicom  # noqa: F401
    write_two_series(os.path.join(scans, 'pair'))
    pair = ['pair-series1', 'pair-series2']
except ImportError:
    print('note: no pydicom (Debian: python3-pydicom): the folder of two DICOM series is left out')
    pair = []


def run(out):
    cmd = [snakemake, '--cores', '2', '--snakefile', os.path.join(root, 'samples/workflow/Snakefile'),
           '--configfile', os.path.join(root, 'samples/workflow/config.yaml'), '--directory', work,
           '--config', f'scans={scans}', f'out={out}', f'volumeflies={binary}']
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f'FAIL: snakemake exit {r.returncode}: {r.stderr[-2000:]}')
    return r.stdout + r.stderr


def hashes(folder):
    out = {}
    for d, _, files in os.walk(folder):
        for f in files:
            p = os.path.join(d, f)
            out[os.path.relpath(p, folder)] = hashlib.sha256(open(p, 'rb').read()).hexdigest()
    return out


def check(cond, what):
    if not cond:
        sys.exit('FAIL: ' + what)
    print('ok - ' + what)


out = os.path.join(work, 'out')
run(out)
for scan in ['ball', 'ring'] + pair:
    for view in ('front', 'side'):
        for ext in ('svg', 'png'):
            p = os.path.join(out, scan, f'{view}.{ext}')
            check(os.path.getsize(p) > 1000, f'{scan}/{view}.{ext} drawn')
report = open(os.path.join(out, 'report.txt')).read()
drawn = 4 + 2 * len(pair)
check(report.startswith(f'{drawn} of {drawn + 2} figures drawn; 1 scan(s) failed'),
      'the report counts the figures: ' + report.splitlines()[0])
if pair:
    # Each series of the folder is its own scan: the two balls differ.
    first, second = (open(os.path.join(out, s, 'front.svg')).read() for s in pair)
    check(first != second, 'a folder of two DICOM series gives a scan per series')
check('FAILED broken (front): ' in report and 'broken.nii' in report and 'header' in report,
      'the broken scan is listed with the one-line error')
sheet = open(os.path.join(out, 'index.html')).read()
check('ball/front.png' in sheet and 'ring/side.svg' in sheet and 'class="failed"' in sheet, 'the contact sheet shows them all')
before = hashes(out)
log = run(out)
check('Nothing to be done' in log, 'a rerun makes nothing again')
check(hashes(out) == before, 'and leaves every byte')
again = os.path.join(work, 'again')
run(again)
figures = {k: v for k, v in before.items() if k.endswith(('.svg', '.png', '.html'))}
check(figures == {k: v for k, v in hashes(again).items() if k in figures}, 'a second run elsewhere gives the same figures')
shutil.rmtree(work)
print('workflow test: passed')
