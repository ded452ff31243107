// One entry point per file format. Each reads the whole format as its
// specification defines it and throws BadInput ("FILE: problem") on anything
// it cannot read faithfully; none of them include OpenVDB except loadVdb.
#pragma once
#include <string>

#include "volume/voxel_data.h"

namespace vf {

// What a caller can ask of a loader beyond the path; each field only matters
// to the formats that have the notion (a grid name for .vdb, a series for a
// DICOM folder) and is an error for the others.
struct LoadOptions {
  std::string grid;     // .vdb grid name; empty: the first float grid
  std::string series;   // DICOM SeriesInstanceUID or 1-based index; empty: the only series
  bool allowOutsideData = false;  // header-referenced data files outside the header's folder
  ResourceLimits limits;  // what reading may allocate (the session's)
  // Last, so positional initialisers of the fields above stay valid.
  // Label layer of a layered segmentation (a 4-D .seg.nrrd whose first axis
  // is a "list"); -1: none chosen, which is fine when the file has one layer.
  int layer = -1;
};

// Every loader takes the options for their limits (what reading may
// allocate); formats whose header may name other data files also use
// allowOutsideData (docs/robustness.md: confinement to the header's folder).
VoxelData loadNrrd(const std::string& path, const LoadOptions& options);       // .nrrd, .nhdr (+ detached data)
VoxelData loadMetaImage(const std::string& path, const LoadOptions& options);  // .mha, .mhd (+ data file)
VoxelData loadVti(const std::string& path, const LoadOptions& options);        // VTK XML ImageData
VoxelData loadNifti(const std::string& path, const LoadOptions& options);      // .nii, .nii.gz
VoxelData loadDesc(const std::string& path, const LoadOptions& options);       // .desc + headerless raw
// First float grid, or the grid named by options.grid when not empty.
VoxelData loadVdb(const std::string& path, const LoadOptions& options);

// Chooses the loader from the file name's extension.
VoxelData loadVoxelData(const std::string& path, const LoadOptions& options = {});

}  // namespace vf
