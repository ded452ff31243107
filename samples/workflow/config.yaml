# The cohort workflow's settings (Snakefile beside this file). Give the
# folders and the binary on the command line:
#   snakemake --cores 2 --snakefile samples/workflow/Snakefile \
#     --configfile samples/workflow/config.yaml \
#     --config scans=SCANS out=FIGURES volumeflies=build/volumeflies
# The scene every scan is drawn with; its [volume] file is replaced by the
# scan, and camera and [output] files by the view. Its iso-value is named
# from each scan's histogram (iso = "otsu"), so CT and MRI in uint8, int16
# or float need no per-scan setting.
template: scene.toml
# One figure per scan and view: name, azimuth and elevation in degrees.
views:
  - {name: front, azimuth: 0, elevation: 10}
  - {name: side, azimuth: 90, elevation: 10}
# Memory per render (MB): the rule's resources, and its --max-memory.
mem_mb: 4000
threads: 2
# true: end the run non-zero when any scan failed (after the sheet and the
# report are written). false: the failures are in report.txt and the sheet.
strict: false
# Scene keys for every scan, as `volumeflies render --set KEY=VALUE`:
set: {}
# Scene keys for one scan (by its name: the file name without extension,
# or NAME-seriesK), after `set`. For example the bone of one CT:
#   per_scan:
#     chest-ct: {swarm.1.script.1.iso: 300}
per_scan: {}
