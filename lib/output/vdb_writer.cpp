// OpenVDB writer; see vdb_writer.h. The grid comes from makeGrid so the
// transform convention is exactly the one Volume uses.
//
// Every voxel of the index box is made active: copyFromDense leaves voxels
// equal to the background (0) inactive, and a reader densifying over the
// active bounding box (as loadVdb does) would otherwise crop zero borders and
// change the dimensions.
//
// The transform is written in LPS whatever the source's frame (see writeVdb).
//
// OpenVDB stamps each file header with a fresh random UUID (36 characters at
// bytes 21..56), which would make the same input give different files. We
// replace it with one derived from a hash of the rest of the file, so output
// is byte-identical for the same input and still differs between contents.
#include "output/vdb_writer.h"

#include <climits>
#include <cstdio>
#include <fstream>

#include "core/error.h"
#include "core/file_io.h"
#include "core/limits.h"
#include "output/output_file.h"
#include "core/random.h"
#include "volume/volume_grid.h"

namespace vf {

namespace {

void checkWritable(const VoxelData& data, const std::string& path) {
  if (data.values.size() != data.voxelCount() || data.voxelCount() == 0)
    internalError(path + ": writeVdb given " + std::to_string(data.values.size()) +
                  " values for " + std::to_string(data.dims[0]) + " x " +
                  std::to_string(data.dims[1]) + " x " + std::to_string(data.dims[2]) + " voxels");
  for (size_t d : data.dims)
    if (d > size_t(INT_MAX))
      badInput(path, "dimension " + std::to_string(d) + " exceeds OpenVDB's index range");
}

void activateWholeBox(openvdb::FloatGrid& grid, const VoxelData& data) {
  const openvdb::CoordBBox box(openvdb::Coord(0, 0, 0),
                               openvdb::Coord(int(data.dims[0]) - 1, int(data.dims[1]) - 1,
                                              int(data.dims[2]) - 1));
  openvdb::MaskTree mask;
  mask.sparseFill(box, true, true);
  grid.tree().topologyUnion(mask);
}

void addVfMetadata(openvdb::FloatGrid& grid, const VoxelData& data) {
  grid.insertMeta("vf_type", openvdb::StringMetadata(scalarName(data.type)));
  // An unset range ({0,0}) is left out: the reader then derives it exactly as
  // finaliseRanges would have here.
  if (data.formatRange[0] != 0.0 || data.formatRange[1] != 0.0) {
    grid.insertMeta("vf_format_min", openvdb::DoubleMetadata(data.formatRange[0]));
    grid.insertMeta("vf_format_max", openvdb::DoubleMetadata(data.formatRange[1]));
  }
}

constexpr size_t kUuidAt = 21, kUuidLength = 36;

void replaceUuidWithContentHash(const std::string& temp, const std::string& path) {
  // Our own output, no larger than the grid already in memory: not an
  // input-sized allocation for the limits to refuse.
  std::vector<uint8_t> bytes = readFileBytes(temp, ResourceLimits{UINT64_MAX, 0});
  if (bytes.size() < kUuidAt + kUuidLength) return;
  const char* u = reinterpret_cast<const char*>(bytes.data() + kUuidAt);
  if (u[8] != '-' || u[13] != '-' || u[18] != '-' || u[23] != '-') return;  // not the layout we know
  uint64_t h1 = 0x6a09e667f3bcc908ULL, h2 = 0xbb67ae8584caa73bULL;
  for (size_t i = 0; i < bytes.size(); ++i) {
    if (i >= kUuidAt && i < kUuidAt + kUuidLength) continue;
    h1 = mix64(h1 ^ bytes[i]);
    h2 = mix64(h2 + bytes[i] + i);
  }
  char uuid[40];
  std::snprintf(uuid, sizeof uuid, "%08x-%04x-%04x-%04x-%012llx", unsigned(h1 >> 32), unsigned((h1 >> 16) & 0xffff),
                unsigned(h1 & 0xffff), unsigned(h2 >> 48), static_cast<unsigned long long>(h2 & 0xffffffffffffULL));
  std::fstream f(temp, std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(std::streamoff(kUuidAt));
  f.write(uuid, std::streamsize(kUuidLength));
  if (!f) badInput(path, "cannot write VDB file header");
}

}  // namespace

void writeVdb(const VoxelData& data, const std::string& path) {
  checkWritable(data, path);
  // OpenVDB files have no notion of a patient frame and loadVdb reads them
  // as LPS, so a RAS or LAS file's transform is taken to LPS here; otherwise
  // the converted volume would picture the patient turned 180 degrees.
  VoxelData frame;
  frame.dims = data.dims;
  frame.spacing = data.spacing;
  const openvdb::math::Mat3d toLps = spaceToLps(data.space);
  frame.direction = toLps * data.direction;
  frame.origin = toLps * data.origin;
  openvdb::FloatGrid::Ptr grid = makeGrid(frame, data.values);
  // Raw file units, not a 0..1 density, so do not claim to be a fog volume.
  grid->setGridClass(openvdb::GRID_UNKNOWN);
  activateWholeBox(*grid, data);
  addVfMetadata(*grid, data);
  writeOutputFile(path, [&](const std::string& temp) {
    try {
      openvdb::io::File file(temp);
      file.write(openvdb::GridCPtrVec{grid});
      file.close();
      replaceUuidWithContentHash(temp, path);
    } catch (const openvdb::Exception& e) {
      badInput(path, std::string("cannot write VDB file: ") + e.what());
    }
  });
}

}  // namespace vf
