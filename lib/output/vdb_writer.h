// Writes a VoxelData as an OpenVDB file that loadVdb reads back unchanged:
// raw values (not normalised) in one float grid named "density", the
// index-to-world transform, and the original sample type and format range
// as grid metadata (vf_type, vf_format_min, vf_format_max).
#pragma once
#include <string>

#include "volume/voxel_data.h"

namespace vf {

// Atomic: on any failure no file (complete or partial) is left at `path`.
// Throws BadInput naming the path when it cannot be written.
void writeVdb(const VoxelData& data, const std::string& path);

}  // namespace vf
