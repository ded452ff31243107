# The cohort workflow's settings (Snakefile beside this file). Give the
# folders and the binary on the command line:
#   snakemake --cores 2 --snakefile samples/workflow/Snakefile \
#     --configfile samples/workflow/config.yaml \
#     --config scans=SCANS out=FIGURES volumeflies=build/volumeflies
# The scene every scan is drawn with; its [volume] file is replaced by the
# scan, and camera and [output] files by the view.
template: scene.toml
# One figure per scan and view: name, azimuth and elevation in degrees.
views:
  - {name: front, azimuth: 0, elevation: 10}
  - {name: side, azimuth: 90, elevation: 10}
# Memory per render (MB): the rule's resources, and its --max-memory.
mem_mb: 4000
threads: 2
