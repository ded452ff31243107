// OpenVDB loader: one float (or double) grid, densified over its active voxel
// bounding box into x-fastest VoxelData, with the grid's linear transform as
// spacing/direction/origin. Grids written by writeVdb (vdb_writer.h) carry
// vf_type / vf_format_min / vf_format_max metadata, which restore the
// original file type and normalisation range; other grids read as float32
// with the data range.
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <openvdb/openvdb.h>
#include <openvdb/io/Stream.h>
#include <openvdb/tools/Dense.h>

#include "core/error.h"
#include "volume/loaders/loaders.h"

namespace vf {

namespace {

bool isScalarFloat(const openvdb::GridBase& g) {
  return g.isType<openvdb::FloatGrid>() || g.isType<openvdb::DoubleGrid>();
}

// Text read from a corrupt file (grid names, OpenVDB's messages quoting
// them) can be huge or binary; keep messages one short line.
std::string clip(const std::string& text) {
  constexpr size_t kMax = 160;
  std::string out;
  for (char c : text.substr(0, kMax))
    out += (static_cast<unsigned char>(c) >= 32 && c != 127) ? c : '?';
  return text.size() > kMax ? out + "..." : out;
}

std::string describeGrids(const openvdb::GridPtrVec& grids) {
  std::string out;
  for (const auto& g : grids)
    out += (out.empty() ? "" : ", ") +
           ("\"" + clip(g->getName()) + "\" (" + clip(g->valueType()) + ")");
  return out;
}

// Picks the grid by name, or the first float/double grid in file order.
openvdb::GridBase::Ptr chooseGrid(const std::string& path, const openvdb::GridPtrVec& grids,
                                  const std::string& gridName) {
  for (const auto& g : grids) {
    if (gridName.empty() ? !isScalarFloat(*g) : g->getName() != gridName) continue;
    if (!isScalarFloat(*g))
      badInput(path, "grid \"" + clip(gridName) + "\" holds " + clip(g->valueType()) +
                         " values; only float and double grids can be loaded");
    return g;
  }
  const std::string list = grids.empty() ? "none" : describeGrids(grids);
  if (gridName.empty()) badInput(path, "no float or double grid in the file (grids: " + list + ")");
  badInput(path, "no grid named \"" + clip(gridName) + "\" (grids: " + list + ")");
}

// Reads every grid through a stream that throws on a short read. io::File
// reads through its own non-throwing stream, and on a truncated file OpenVDB
// then takes uninitialised lengths as string sizes: minutes and gigabytes
// before it fails, or a silently accepted file. The price is that all grids
// in the file are loaded, not just the chosen one.
openvdb::GridPtrVecPtr readAllGrids(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) badInput(path, "is a directory, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) badInput(path, std::string("cannot open: ") + std::strerror(errno));
  in.exceptions(std::ios::failbit | std::ios::badbit);
  openvdb::io::Stream stream(in, false);
  return stream.getGrids();
}

template <typename GridT>
void densify(const GridT& grid, const openvdb::CoordBBox& box, VoxelData& v) {
  v.values.resize(v.voxelCount());
  openvdb::tools::Dense<float, openvdb::tools::LayoutXYZ> dense(box, v.values.data());
  openvdb::tools::copyToDense(grid, dense);
}

openvdb::CoordBBox activeBox(const std::string& path, const openvdb::GridBase& grid,
                             VoxelData& v) {
  const openvdb::CoordBBox box = grid.evalActiveVoxelBoundingBox();
  if (box.empty()) badInput(path, "grid \"" + clip(grid.getName()) + "\" has no active voxels");
  const openvdb::Coord d = box.dim();
  checkDimensions(path + " (grid \"" + clip(grid.getName()) + "\")",
                  {uint64_t(d[0]), uint64_t(d[1]), uint64_t(d[2])});
  v.dims = {size_t(d[0]), size_t(d[1]), size_t(d[2])};
  return box;
}

// OpenVDB multiplies row vectors (world = ijk * M), so row i of the affine
// matrix is the world step of index axis i.
void readTransform(const std::string& path, const openvdb::GridBase& grid,
                   const openvdb::CoordBBox& box, VoxelData& v) {
  const openvdb::math::Transform& xf = grid.transform();
  if (!xf.isLinear())
    badInput(path, "grid \"" + clip(grid.getName()) + "\" has a non-linear (" + xf.mapType() +
                       ") transform; only linear index-to-world maps are supported");
  const openvdb::math::Mat4d m = xf.baseMap()->getAffineMap()->getMat4();
  for (int i = 0; i < 3; ++i) {
    const openvdb::math::Vec3d row(m[i][0], m[i][1], m[i][2]);
    v.spacing[i] = row.length();
    if (!(v.spacing[i] > 0.0))
      badInput(path, "grid \"" + clip(grid.getName()) + "\" transform has a zero-length axis " +
                         std::to_string(i));
    for (int r = 0; r < 3; ++r) v.direction[r][i] = row[r] / v.spacing[i];
  }
  if (std::abs(v.direction.det()) < 1e-6)
    badInput(path, "grid \"" + clip(grid.getName()) + "\" transform is degenerate (parallel axes)");
  v.origin = xf.indexToWorld(box.min());
}

bool parseScalarName(const std::string& name, ScalarType& out) {
  for (ScalarType t : {ScalarType::UInt8, ScalarType::Int8, ScalarType::UInt16, ScalarType::Int16,
                       ScalarType::UInt32, ScalarType::Int32, ScalarType::UInt64,
                       ScalarType::Int64, ScalarType::Float32, ScalarType::Float64})
    if (name == scalarName(t)) { out = t; return true; }
  return false;
}

// Restores what writeVdb recorded about the original file; absent metadata
// leaves float32 with the range to be taken from the data.
void readVfMetadata(const std::string& path, const openvdb::GridBase& grid, VoxelData& v) {
  v.type = ScalarType::Float32;
  if (auto type = grid.getMetadata<openvdb::StringMetadata>("vf_type")) {
    if (!parseScalarName(type->value(), v.type))
      badInput(path, "grid \"" + clip(grid.getName()) + "\" metadata vf_type \"" +
                         clip(type->value()) + "\" is not a known sample type");
  }
  auto lo = grid.getMetadata<openvdb::DoubleMetadata>("vf_format_min");
  auto hi = grid.getMetadata<openvdb::DoubleMetadata>("vf_format_max");
  if (lo && hi) v.formatRange = {lo->value(), hi->value()};
}

VoxelData readGrid(const std::string& path, const std::string& gridName) {
  openvdb::initialize();
  const openvdb::GridBase::Ptr grid = chooseGrid(path, *readAllGrids(path), gridName);
  VoxelData v;
  v.source = path;
  const openvdb::CoordBBox box = activeBox(path, *grid, v);
  readTransform(path, *grid, box, v);
  readVfMetadata(path, *grid, v);
  if (auto f = openvdb::GridBase::grid<openvdb::FloatGrid>(grid)) densify(*f, box, v);
  else densify(*openvdb::GridBase::grid<openvdb::DoubleGrid>(grid), box, v);
  return v;
}

}  // namespace

VoxelData loadVdb(const std::string& path, const std::string& gridName) {
  try {
    return readGrid(path, gridName);
  } catch (const Error&) {
    throw;
  } catch (const std::ios_base::failure&) {
    badInput(path, "cannot read VDB file: truncated or corrupt (read past the end of the file)");
  } catch (const openvdb::Exception& e) {
    badInput(path, "cannot read VDB file: " + clip(e.what()));
  } catch (const std::exception& e) {
    // OpenVDB reports some corrupt streams as plain std exceptions
    // (bad_alloc from absurd sizes, ios failures); all mean a bad file.
    badInput(path, "cannot read VDB file (corrupt or truncated?): " + clip(e.what()));
  }
}

}  // namespace vf
