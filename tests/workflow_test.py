#!/usr/bin/env python3
"""The cohort workflow (samples/workflow/Snakefile) as a lab runs it, with
--cores 2 and the default template (iso = "otsu"), on generated scans of
three storage types (a uint8 CT, an int16 MRI whose values lie far below
half the int16 range, a float32 CT in Hounsfield units), a folder of two
DICOM series when pydicom is there, and one truncated file. Checks: every
good scan drawn with the one template; the report and the contact sheet
(iso and dims per scan, messages without the error prefix, wrapped in their
cell); a rerun that retries only the failed scan and leaves every other
byte; strict=true ending non-zero; a replaced broken scan drawn; and, by
dry runs, that an edited template, a replaced scan, a deleted picture and a
per-scan setting each redo what they should and nothing else; a second run
elsewhere gives the same figures. Exit 77 (skip) without snakemake.
Usage: workflow_test.py BINARY"""
import hashlib, math, os, re, shutil, struct, subprocess, sys, tempfile

root = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..')
binary = os.path.abspath(sys.argv[1])
snakemake = shutil.which('snakemake')
if not snakemake:
    print('SKIP: snakemake is not installed (Debian: apt install snakemake)')
    sys.exit(77)
work = tempfile.mkdtemp(prefix='vf-workflow-')
scans = os.path.join(work, 'scans')
os.makedirs(scans)
template = os.path.join(work, 'scene.toml')
shutil.copy(os.path.join(root, 'samples/workflow/scene.toml'), template)


def write_nrrd(path, kind, values, n, spacing):
    fmt = {'uint8': 'B', 'int16': 'h', 'float': 'f'}[kind]
    if kind == 'uint8':
        values = [min(255, max(0, v)) for v in values]
    with open(path, 'wb') as f:
        f.write((f'NRRD0004\ntype: {kind}\ndimension: 3\nsizes: {n} {n} {n}\nspacings: {spacing[0]} {spacing[1]} {spacing[2]}\n'
                 'encoding: raw\nendian: little\n\n').encode())
        f.write(struct.pack(f'<{len(values)}{fmt}', *values))


def head(n, shells, background, noise, integer, seed):
    """A head of concentric shells (outer radius as a fraction of n, value),
    blended over a voxel at each edge, noise inside the head only."""
    state, c, out = seed, (n - 1) / 2, []
    for z in range(n):
        for y in range(n):
            for x in range(n):
                r = math.sqrt((x - c) ** 2 + (y - c) ** 2 + (z - c) ** 2) / n
                value = background
                for outer, inside in shells:
                    w = min(1.0, max(0.0, (outer - r) * n + 0.5))
                    value = value * (1 - w) + inside * w
                state = (state * 6364136223846793005 + 1442695040888963407) % 2 ** 64
                if value != background:
                    value += ((state >> 40) / 2 ** 24 - 0.5) * noise
                out.append(round(value) if integer else value)
    return out


n = 32
write_nrrd(os.path.join(scans, 'ct8.nrrd'), 'uint8', head(n, [(0.42, 100), (0.36, 220), (0.31, 110)], 0, 8, True, 1), n, (1, 1, 1))
# int16 with values up to ~800: "50%" of the int16 range is raw -0.5, no surface.
write_nrrd(os.path.join(scans, 'mri16.nrrd'), 'int16', head(n, [(0.42, 700), (0.38, 80), (0.34, 400)], 0, 40, True, 2), n, (1, 1, 1.5))
write_nrrd(os.path.join(scans, 'ct32.nrrd'), 'float', head(n, [(0.40, 40), (0.34, 900), (0.29, 30)], -1000, 30, False, 3), n, (1, 1, 1))
with open(os.path.join(scans, 'broken.nii'), 'wb') as f:
    f.write(b'\0' * 300)  # shorter than a NIfTI header


def write_two_series(folder):
    """A DICOM folder holding two CT series (a large and a small ball),
    written by pydicom with fixed UIDs so every run writes the same bytes."""
    from pydicom.dataset import FileDataset, FileMetaDataset
    from pydicom.uid import CTImageStorage, ExplicitVRLittleEndian
    os.makedirs(folder)
    uid, size, depth = '1.2.826.0.1.3680043.8.498.24', 24, 21
    c, cz = (size - 1) / 2, (depth - 1) / 2
    for k, radius in ((1, 9.0), (2, 5.0)):
        for z in range(depth):
            sop = f'{uid}.{k}.{z + 1}'
            meta = FileMetaDataset()
            meta.MediaStorageSOPClassUID, meta.MediaStorageSOPInstanceUID = CTImageStorage, sop
            meta.TransferSyntaxUID = ExplicitVRLittleEndian
            ds = FileDataset(sop, {}, file_meta=meta, preamble=b'\0' * 128)
            ds.is_little_endian, ds.is_implicit_VR = True, False
            ds.SOPClassUID, ds.SOPInstanceUID = CTImageStorage, sop
            ds.StudyInstanceUID, ds.SeriesInstanceUID, ds.FrameOfReferenceUID = f'{uid}.0', f'{uid}.{k}', f'{uid}.9'
            ds.Modality, ds.SeriesNumber, ds.InstanceNumber = 'CT', k, z + 1
            ds.SeriesDescription = f'ball {k}'
            ds.ImagePositionPatient = ['0', '0', str(2 * z)]
            ds.ImageOrientationPatient = ['1', '0', '0', '0', '1', '0']
            ds.PixelSpacing, ds.SliceThickness = ['2', '2'], '2'
            ds.Rows = ds.Columns = size
            ds.SamplesPerPixel, ds.PhotometricInterpretation = 1, 'MONOCHROME2'
            ds.BitsAllocated, ds.BitsStored, ds.HighBit, ds.PixelRepresentation = 16, 16, 15, 0
            ds.RescaleIntercept, ds.RescaleSlope = '0', '1'
            inside = [(x - c) ** 2 + (y - c) ** 2 + (z - cz) ** 2 < radius ** 2 for y in range(size) for x in range(size)]
            ds.PixelData = struct.pack(f'<{size * size}H', *(50000 if i else 0 for i in inside))
            ds.save_as(os.path.join(folder, f'{k}-{z:02d}.dcm'), write_like_original=False)


try:
    import pydicom  # noqa: F401
    write_two_series(os.path.join(scans, 'pair'))
    pair = ['pair-series1', 'pair-series2']
except ImportError:
    print('note: no pydicom (Debian: python3-pydicom): the folder of two DICOM series is left out')
    pair = []
good = ['ct32', 'ct8', 'mri16'] + pair


def run(out, *configfiles, dry=False, expect_ok=True):
    # One --configfile with every file: a second option would replace the first.
    cmd = [snakemake, '--cores', '2', '--snakefile', os.path.join(root, 'samples/workflow/Snakefile'),
           '--configfile', os.path.join(root, 'samples/workflow/config.yaml'), *configfiles, '--directory', work,
           '--config', f'scans={scans}', f'out={out}', f'volumeflies={binary}', f'template={template}']
    # --config must come last: its values run to the next option.
    cmd += [c for c in config_extra]
    if dry:
        cmd.insert(1, '-n')
    r = subprocess.run(cmd, capture_output=True, text=True)
    if expect_ok and r.returncode != 0:
        sys.exit(f'FAIL: snakemake exit {r.returncode}: {r.stderr[-3000:]}')
    return r


config_extra = []


def figures_redone(log):
    """The (scan, view) pairs of the figure jobs a (dry) run lists."""
    return sorted(set(re.findall(r'wildcards: scan=([^,\s]+), view=(\w+)', log)))


def dry_redo(out, *configfiles):
    r = run(out, *configfiles, dry=True)
    return figures_redone(r.stdout + r.stderr)


def hashes(folder):
    out = {}
    for d, _, files in os.walk(folder):
        if '.snakemake' in d:
            continue
        for f in files:
            p = os.path.join(d, f)
            out[os.path.relpath(p, folder)] = hashlib.sha256(open(p, 'rb').read()).hexdigest()
    return out


def check(cond, what, detail=''):
    if not cond:
        sys.exit('FAIL: ' + what + (': ' + detail if detail else ''))
    print('ok - ' + what)


out = os.path.join(work, 'out')
first = run(out)
for scan in good:
    for view in ('front', 'side'):
        for ext in ('svg', 'png'):
            p = os.path.join(out, scan, f'{view}.{ext}')
            check(os.path.getsize(p) > 1000, f'{scan}/{view}.{ext} drawn with the one template')
report = open(os.path.join(out, 'report.txt')).read()
drawn = 2 * len(good)
check(report.startswith(f'{drawn} of {drawn + 2} figures drawn; 1 scan failed\n'), 'the report counts the figures: ' + report.splitlines()[0])
check(f'{drawn} of {drawn + 2} figures drawn; 1 scan failed' in first.stdout + first.stderr, 'and the run prints it')
check('FAILED broken (front): ' in report and 'broken.nii' in report and 'header' in report and 'volumeflies: error' not in report,
      'the broken scan is listed with its one-line error, without the prefix')
if pair:
    a, b = (open(os.path.join(out, s, 'front.svg')).read() for s in pair)
    check(a != b, 'a folder of two DICOM series gives a scan per series')
sheet = open(os.path.join(out, 'index.html')).read()
check('ct8/front.png' in sheet and 'mri16/side.svg' in sheet and 'class="failed"' in sheet, 'the contact sheet shows them all')
check('volumeflies: error' not in sheet and 'overflow-wrap:anywhere' in sheet, 'its messages lose the prefix and wrap in their cell')
check(sheet.count('iso otsu = ') == drawn and '32×32×32 int16' in sheet and '32×32×32 uint8' in sheet and '32×32×32 float32' in sheet,
      "each scan shows its iso and dimensions")

before = hashes(out)
again = run(out)
check(figures_redone(again.stdout + again.stderr) == [('broken', 'front'), ('broken', 'side')],
      'a rerun retries the failed scan and nothing else', (again.stdout + again.stderr)[-3000:])
after = hashes(out)
check({k: v for k, v in after.items() if not k.startswith('broken')} == {k: v for k, v in before.items() if not k.startswith('broken')},
      'and leaves every other byte')

config_extra = ['strict=true']
strict = run(out, expect_ok=False)
config_extra = []
check(strict.returncode != 0 and 'strict: ' in strict.stderr and os.path.exists(os.path.join(out, 'report.txt')),
      f'strict=true ends non-zero when a scan failed (exit {strict.returncode}), the report still written')

# The broken scan replaced by a good one (a copy of the uint8 CT as NIfTI is
# more than this test needs: a NRRD of the same name's stem does it).
os.remove(os.path.join(scans, 'broken.nii'))
write_nrrd(os.path.join(scans, 'broken.nrrd'), 'uint8', head(n, [(0.30, 150)], 0, 4, True, 4), n, (1, 1, 1))
fixed = run(out)
check(figures_redone(fixed.stdout + fixed.stderr) == [('broken', 'front'), ('broken', 'side')], 'a replaced broken scan is drawn')
report = open(os.path.join(out, 'report.txt')).read()
check(report.startswith(f'{drawn + 2} of {drawn + 2} figures drawn; 0 scans failed'), 'and the report says so: ' + report.splitlines()[0])
nothing = run(out)
check('Nothing to be done' in nothing.stdout + nothing.stderr, 'then a rerun makes nothing')

# What each change would redo, by dry runs (nothing is drawn).
os.remove(os.path.join(out, 'mri16', 'side.png'))
redo = dry_redo(out)
check(redo == [('mri16', 'side')], f'a deleted picture is drawn again, alone: {redo}')
# Snakemake compares checksums: a scan touched but not changed is not redrawn.
write_nrrd(os.path.join(scans, 'ct8.nrrd'), 'uint8', head(n, [(0.40, 100), (0.36, 220), (0.31, 110)], 0, 8, True, 5), n, (1, 1, 1))
redo = dry_redo(out)
check(redo == [('ct8', 'front'), ('ct8', 'side'), ('mri16', 'side')], f'a replaced scan redraws its figures: {redo}')
per_scan = os.path.join(work, 'per-scan.yaml')
with open(per_scan, 'w') as f:
    f.write('per_scan:\n  ct32: {swarm.1.script.1.iso: -300}\n')
redo = dry_redo(out, per_scan)
check(('ct32', 'front') in redo and ('ct32', 'side') in redo and ('ct8', 'front') in redo and ('mri16', 'front') not in redo,
      f'a per-scan setting redraws that scan: {redo}')
# A per_scan name that is no scan is refused before anything runs, naming it.
with open(per_scan, 'w') as f:
    f.write('per_scan:\n  ct23: {swarm.1.script.1.iso: -300}\n')
typo = run(out, per_scan, dry=True, expect_ok=False)
check(typo.returncode != 0 and "per_scan names 'ct23', which is no scan" in typo.stdout + typo.stderr
      and 'ct32' in typo.stdout + typo.stderr, 'a per_scan name that is no scan is refused, naming the scans',
      (typo.stdout + typo.stderr)[-600:])
with open(template, 'a') as f:
    f.write('# edited\n')
redo = dry_redo(out)
check(len(redo) == 2 * len(good) + 2, f'an edited template redraws every figure ({len(redo)})')

# Reproducible: another folder, the same figures (the scan and the template
# as they were).
write_nrrd(os.path.join(scans, 'ct8.nrrd'), 'uint8', head(n, [(0.42, 100), (0.36, 220), (0.31, 110)], 0, 8, True, 1), n, (1, 1, 1))
with open(template, 'w') as f:
    f.write(open(os.path.join(root, 'samples/workflow/scene.toml')).read())
elsewhere = os.path.join(work, 'again')
run(elsewhere)
figures = {k: v for k, v in before.items() if k.endswith(('.svg', '.png')) and not k.startswith('broken')}
check(figures == {k: v for k, v in hashes(elsewhere).items() if k in figures}, 'a second run elsewhere gives the same figures')
if not os.environ.get('VF_KEEP_WORKFLOW'):
    shutil.rmtree(work)
print('workflow test: passed')
