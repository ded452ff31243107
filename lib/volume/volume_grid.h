// Full OpenVDB access to a Volume's grid, for the few translation units that
// need it (OpenVDB headers are slow to compile; keep them contained).
#pragma once
#include <openvdb/openvdb.h>

#include "volume/volume.h"

namespace vf {

inline openvdb::FloatGrid::ConstPtr volumeGrid(const Volume& v) {
  return std::static_pointer_cast<const openvdb::FloatGrid>(v.gridHandle());
}

// Builds an OpenVDB grid of normalised values with the volume's transform.
openvdb::FloatGrid::Ptr makeGrid(const VoxelData& data, const std::vector<float>& normalised);

}  // namespace vf
