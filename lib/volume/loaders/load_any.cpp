#include "core/error.h"
#include "core/text.h"
#include "volume/loaders/dicom.h"
#include "volume/loaders/loaders.h"

namespace vf {

VoxelData loadVoxelData(const std::string& path, const LoadOptions& options) {
  const std::string& gridName = options.grid;
  const std::string lower = vf::lower(path);
  VoxelData v;
  bool dicom = false;
  if (endsWith(lower, ".nrrd") || endsWith(lower, ".nhdr")) v = loadNrrd(path, options);
  else if (endsWith(lower, ".mha") || endsWith(lower, ".mhd")) v = loadMetaImage(path, options);
  else if (endsWith(lower, ".vti")) v = loadVti(path, options);
  else if (endsWith(lower, ".nii") || endsWith(lower, ".nii.gz")) v = loadNifti(path, options);
  else if (endsWith(lower, ".desc")) v = loadDesc(path, options);
  else if (endsWith(lower, ".vdb")) v = loadVdb(path, options);
  // A folder, DICOMDIR, .dcm or a file with the DICM magic (DICOM files
  // often have no extension at all).
  else if ((dicom = isDicomInput(path))) v = loadDicom(path, options);
  else
    badInput(path, "unknown volume format (expected .vdb, .nrrd, .nhdr, .mha, .mhd, .vti, "
                   ".nii, .nii.gz, .desc, or DICOM: a folder, DICOMDIR, .dcm or a file with the DICM magic)");
  if (!gridName.empty() && !endsWith(lower, ".vdb"))
    badInput(path, "a grid name is only meaningful for .vdb files");
  if (!options.series.empty() && !dicom) badInput(path, "a series is only meaningful for DICOM input");
  v.source = path;
  finaliseRanges(v);
  return v;
}

}  // namespace vf
