#!/usr/bin/env bash
# Writes the chest CT (../shared/data/LIDC2.mha) as a DICOM CT series, one
# file per slice, for samples/lidc2-bone-dicom.toml: out/LIDC2-dicom/ by
# default. The writer is pydicom (Debian's python3-pydicom), not GDCM, so the
# sample also checks the loader against DICOM files another library wrote.
#
# Encoding: explicit VR little endian, 16 bits allocated, 8 stored (the scan
# holds 8-bit samples), rescale 1/0, so values and their normalisation range
# (0..255) are the MetaImage's and the picture is the same. File names are
# the SOP Instance UIDs' hashes, so nothing but Image Position (Patient)
# orders the slices. Same input, same bytes.
#
# usage: scripts/make-dicom-sample.sh [LIDC2.mha] [OUTDIR]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
in=${1:-$root/../shared/data/LIDC2.mha}
out=${2:-$root/out/LIDC2-dicom}
[[ -f $in ]] || { echo "$in: not found (the shared data folder holds LIDC2.mha)" >&2; exit 2; }
/usr/bin/python3 -c 'import pydicom' 2>/dev/null ||
  { echo "python3-pydicom is missing: run scripts/install-deps.sh" >&2; exit 2; }
rm -rf "$out"
mkdir -p "$out"
/usr/bin/python3 - "$in" "$out" <<'EOF'
import hashlib, struct, sys, zlib
import pydicom
from pydicom.dataset import FileDataset, FileMetaDataset
from pydicom.uid import ExplicitVRLittleEndian, CTImageStorage, PYDICOM_ROOT_UID, generate_uid

src, out = sys.argv[1], sys.argv[2]
data = open(src, 'rb').read()
header, pos = {}, 0
while True:
    end = data.index(b'\n', pos)
    key, _, value = data[pos:end].decode().partition('=')
    header[key.strip()] = value.strip()
    pos = end + 1
    if key.strip() == 'ElementDataFile':
        break
if header.get('ElementType') != 'MET_UCHAR' or header['ElementDataFile'] != 'LOCAL':
    sys.exit(src + ': expected MET_UCHAR samples stored LOCAL')
nx, ny, nz = map(int, header['DimSize'].split())
spacing = list(map(float, header['ElementSpacing'].split()))
offset = list(map(float, header['Offset'].split()))
m = list(map(float, header['TransformMatrix'].split()))  # row i: direction of index axis i
axes = [m[0:3], m[3:6], m[6:9]]
samples = data[pos:]
if header.get('CompressedData', 'False') == 'True':
    samples = zlib.decompress(samples)
if len(samples) != nx * ny * nz:
    sys.exit(src + ': sample data has the wrong size')

def ds_text(x):
    # DS values are at most 16 characters; 10 significant digits fit.
    return format(0.0 if abs(x) < 1e-9 else x, '.10g')

def uid(*parts):
    return generate_uid(PYDICOM_ROOT_UID, ['volumeflies LIDC2 DICOM sample'] + [str(p) for p in parts])

study, series, frame = uid('study'), uid('series'), uid('frame')
for k in range(nz):
    sop = uid('slice', k)
    meta = FileMetaDataset()
    meta.MediaStorageSOPClassUID = CTImageStorage
    meta.MediaStorageSOPInstanceUID = sop
    meta.TransferSyntaxUID = ExplicitVRLittleEndian
    meta.ImplementationClassUID = PYDICOM_ROOT_UID + '1'
    name = hashlib.sha1(sop.encode()).hexdigest()[:16]
    ds = FileDataset(name, {}, file_meta=meta, preamble=b'\0' * 128)
    ds.is_little_endian, ds.is_implicit_VR = True, False
    ds.SOPClassUID, ds.SOPInstanceUID = CTImageStorage, sop
    ds.StudyInstanceUID, ds.SeriesInstanceUID, ds.FrameOfReferenceUID = study, series, frame
    ds.Modality = 'CT'
    ds.PatientName = 'LIDC2^Sample'
    ds.PatientID = 'LIDC2'
    ds.SeriesDescription = 'LIDC2 chest CT (from LIDC2.mha)'
    ds.SeriesNumber = 1
    ds.InstanceNumber = k + 1
    ds.ImageType = ['DERIVED', 'SECONDARY', 'AXIAL']
    pos3 = [offset[i] + k * spacing[2] * axes[2][i] for i in range(3)]
    ds.ImagePositionPatient = [ds_text(x) for x in pos3]
    ds.ImageOrientationPatient = [ds_text(x) for x in axes[0] + axes[1]]
    ds.PixelSpacing = [ds_text(spacing[1]), ds_text(spacing[0])]
    ds.SliceThickness = ds_text(spacing[2])
    ds.Rows, ds.Columns = ny, nx
    ds.SamplesPerPixel = 1
    ds.PhotometricInterpretation = 'MONOCHROME2'
    ds.BitsAllocated, ds.BitsStored, ds.HighBit, ds.PixelRepresentation = 16, 8, 7, 0
    ds.RescaleIntercept, ds.RescaleSlope, ds.RescaleType = '0', '1', 'US'
    plane = samples[k * nx * ny:(k + 1) * nx * ny]
    ds.PixelData = struct.pack('<%dH' % (nx * ny), *plane)
    ds.save_as(out + '/' + name, write_like_original=False)
print('wrote %d slices (%d x %d) to %s' % (nz, nx, ny, out))
EOF
