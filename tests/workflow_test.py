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
for scan in ('ball', 'ring'):
    for view in ('front', 'side'):
        for ext in ('svg', 'png'):
            p = os.path.join(out, scan, f'{view}.{ext}')
            check(os.path.getsize(p) > 1000, f'{scan}/{view}.{ext} drawn')
report = open(os.path.join(out, 'report.txt')).read()
check(report.startswith('4 of 6 figures drawn; 1 scan(s) failed'), 'the report counts the figures: ' + report.splitlines()[0])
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
