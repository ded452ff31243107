// Writes small valid .vdb files for the fuzz_vdb seed corpus through the
// project's own writer: usage fuzz_vdb_seeds OUTDIR.
#include <cstdio>
#include <string>

#include "output/vdb_writer.h"
#include "volume/voxel_data.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUTDIR\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  vf::VoxelData v;
  v.dims = {4, 4, 4};
  v.values.resize(64);
  for (size_t i = 0; i < v.values.size(); ++i) v.values[i] = static_cast<float>(i % 7) * 10.0f;
  v.type = vf::ScalarType::UInt8;
  v.formatRange = {0.0, 255.0};
  vf::writeVdb(v, dir + "/uint8-4cube.vdb");
  v.type = vf::ScalarType::Float32;
  v.formatRange = {0.0, 0.0};
  v.spacing = {0.5, 1.0, 2.0};
  v.origin = {-3.0, 1.0, 7.5};
  vf::writeVdb(v, dir + "/float-spaced.vdb");
  v.dims = {10, 9, 3};
  v.values.assign(270, 0.0f);
  for (size_t i = 0; i < v.values.size(); ++i) v.values[i] = static_cast<float>(i % 11);
  vf::writeVdb(v, dir + "/float-two-leaves.vdb");
  return 0;
}
