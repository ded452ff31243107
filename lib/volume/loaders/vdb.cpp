// OpenVDB loader: one float (or double) grid, densified over its active voxel
// bounding box into x-fastest VoxelData, with the grid's linear transform as
// spacing/direction/origin. Grids written by writeVdb (vdb_writer.h) carry
// vf_type / vf_format_min / vf_format_max metadata, which restore the
// original file type and normalisation range; other grids read as float32
// with the data range.
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <vector>

#include <openvdb/openvdb.h>
#include <openvdb/io/Stream.h>
#include <openvdb/tools/Dense.h>

#include "core/error.h"
#include "core/child_reader.h"
#include "core/file_io.h"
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

// ---- checks before OpenVDB sees the bytes --------------------------------
//
// OpenVDB's reader trusts the file: a flipped byte can make it allocate
// gigabytes or write past a buffer (issue 10: a heap overflow in
// io::bloscFromStream). What can be checked from outside is checked here,
// following io::Archive's layout: the header, the file metadata, the grid
// descriptors with their offsets, and each grid's metadata. What cannot (the
// tree and its compressed buffers) is read in a child process; see
// readIsolated and docs/robustness.md.

class Bytes {
 public:
  Bytes(const std::string& path, const std::vector<uint8_t>& b) : path_(path), b_(b) {}
  size_t pos() const { return pos_; }
  size_t size() const { return b_.size(); }
  void seek(uint64_t p, const char* what) {
    if (p > b_.size()) fail(std::string(what) + " points past the end of the file");
    pos_ = static_cast<size_t>(p);
  }
  template <typename T>
  T get(const char* what) {
    need(sizeof(T), what);
    T v;
    std::memcpy(&v, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::string string(const char* what) {
    const uint32_t n = get<uint32_t>(what);
    need(n, what);
    std::string s(reinterpret_cast<const char*>(b_.data()) + pos_, n);
    pos_ += n;
    return s;
  }
  void skip(uint64_t n, const char* what) {
    need(n, what);
    pos_ += static_cast<size_t>(n);
  }
  [[noreturn]] void fail(const std::string& problem) const {
    badInput(path_, "cannot read VDB file: " + problem + " (at byte " + std::to_string(pos_) + ")");
  }

 private:
  void need(uint64_t n, const char* what) const {
    if (n > b_.size() - pos_)
      fail(std::string("the file ends inside ") + what + " (needs " + std::to_string(n) +
           " bytes, " + std::to_string(b_.size() - pos_) + " left)");
  }
  const std::string& path_;
  const std::vector<uint8_t>& b_;
  size_t pos_ = 0;
};

// A MetaMap: count, then name, type name and sized value per entry.
void checkMetadata(Bytes& in, const char* what) {
  const int32_t count = in.get<int32_t>(what);
  if (count < 0 || static_cast<uint64_t>(count) > in.size() / 12)
    in.fail(std::string(what) + " count " + std::to_string(count) + " is impossible for the file size");
  for (int32_t i = 0; i < count; ++i) {
    in.string("a metadata name");
    in.string("a metadata type name");
    in.skip(in.get<uint32_t>("a metadata value size"), "a metadata value");
  }
}

void checkVdbLayout(const std::string& path, const std::vector<uint8_t>& bytes) {
  Bytes in(path, bytes);
  if (in.get<int64_t>("the magic number") != openvdb::OPENVDB_MAGIC)
    in.fail("wrong magic number (expected OpenVDB's 0x56444220)");
  const uint32_t version = in.get<uint32_t>("the file version");
  // 218 (the UUID as text) is the oldest layout this check knows; the files
  // VolumeFlies and current OpenVDB write are 224.
  if (version < openvdb::OPENVDB_FILE_VERSION_BOOST_UUID || version > openvdb::OPENVDB_FILE_VERSION)
    in.fail("file format version " + std::to_string(version) + " is not one this reader knows (" +
            std::to_string(openvdb::OPENVDB_FILE_VERSION_BOOST_UUID) + ".." +
            std::to_string(openvdb::OPENVDB_FILE_VERSION) + ")");
  const uint32_t major = in.get<uint32_t>("the library version");
  in.get<uint32_t>("the library version");
  if (major == 0 || major > 1000) in.fail("library version " + std::to_string(major) + " is not plausible");
  const uint8_t offsets = in.get<uint8_t>("the grid-offsets flag");
  if (offsets > 1) in.fail("the grid-offsets flag is " + std::to_string(offsets));
  if (version >= openvdb::OPENVDB_FILE_VERSION_SELECTIVE_COMPRESSION &&
      version < openvdb::OPENVDB_FILE_VERSION_NODE_MASK_COMPRESSION)
    in.get<uint8_t>("the compression flag");
  for (int i = 0; i < 36; ++i) {
    const char c = static_cast<char>(in.get<uint8_t>("the file UUID"));
    const bool dash = i == 8 || i == 13 || i == 18 || i == 23;
    if (dash ? c != '-' : !std::isxdigit(static_cast<unsigned char>(c)))
      in.fail("the file UUID is not 36 characters of hex digits and dashes");
  }
  checkMetadata(in, "the file metadata");
  const int32_t grids = in.get<int32_t>("the grid count");
  if (grids < 0 || static_cast<uint64_t>(grids) > in.size() / 16)
    in.fail("grid count " + std::to_string(grids) + " is impossible for the file size");
  for (int32_t g = 0; g < grids; ++g) {
    in.string("a grid's name");
    in.string("a grid's type name");
    in.string("a grid's instance parent");
    const int64_t gridPos = in.get<int64_t>("a grid's offsets");
    const int64_t blockPos = in.get<int64_t>("a grid's offsets");
    const int64_t endPos = in.get<int64_t>("a grid's offsets");
    // A file written to a stream records no offsets: its grids follow one
    // another and only the first descriptor can be checked.
    if (!offsets) break;
    const int64_t here = static_cast<int64_t>(in.pos());
    if (endPos > 0 && static_cast<uint64_t>(endPos) > in.size())
      in.fail("the file is truncated: grid " + std::to_string(g) + " ends at byte " +
              std::to_string(endPos) + " but the file has " + std::to_string(in.size()));
    if (gridPos != here || blockPos < gridPos || endPos < blockPos ||
        static_cast<uint64_t>(endPos) > in.size())
      in.fail("grid " + std::to_string(g) + "'s offsets (" + std::to_string(gridPos) + ", " +
              std::to_string(blockPos) + ", " + std::to_string(endPos) +
              ") do not lie in order within the file");
    if (version >= openvdb::OPENVDB_FILE_VERSION_NODE_MASK_COMPRESSION)
      in.get<uint32_t>("a grid's compression flags");
    checkMetadata(in, "a grid's metadata");
    if (static_cast<int64_t>(in.pos()) > blockPos)
      in.fail("grid " + std::to_string(g) + "'s metadata runs into its data");
    in.seek(static_cast<uint64_t>(endPos), "a grid's end offset");
  }
}

// ---- reading ----------------------------------------------------------------

// Reads every grid through a stream that throws on a short read. io::File
// reads through its own non-throwing stream, and on a truncated file OpenVDB
// then takes uninitialised lengths as string sizes: minutes and gigabytes
// before it fails, or a silently accepted file.
openvdb::GridPtrVecPtr readAllGrids(std::istream& in) {
  in.exceptions(std::ios::failbit | std::ios::badbit);
  openvdb::io::Stream stream(in, false);
  return stream.getGrids();
}

// Reads bytes in memory as an istream without copying them.
struct MemoryBuf : std::streambuf {
  MemoryBuf(const void* p, size_t n) {
    char* b = static_cast<char*>(const_cast<void*>(p));
    setg(b, b, b + n);
  }
};

// Converts what OpenVDB throws into the one-line BadInput every loader gives.
template <typename F>
auto asBadInput(const std::string& path, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const Error&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw;  // in the reader's child, where the memory cap reports it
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

// OpenVDB's reader runs in a child process (core/child_reader.h), which sends
// back the chosen grid re-serialised by OpenVDB itself; the parent then reads
// that well-formed stream. The child may allocate 64 times the file's size
// (at least 512 MiB): real files (zip or blosc leaf buffers, cheap tiles)
// expand a few times, while a corrupt leaf count or buffer size asks for
// gigabytes, which the cap turns into a prompt failure. Reading is serial,
// so the child never needs TBB's workers.
std::string readIsolated(const std::string& path, const std::vector<uint8_t>& bytes,
                         const LoadOptions& options) {
  const std::string& gridName = options.grid;
  const uint64_t budget = childReadBudget(bytes.size(), 64, uint64_t(512) << 20, options.limits);
  return readInChild(path, "cannot read VDB file: OpenVDB's reader", budget, [&] {
    return asBadInput(path, [&] {
      MemoryBuf buf(bytes.data(), bytes.size());
      std::istream in(&buf);
      const openvdb::GridBase::Ptr grid = chooseGrid(path, *readAllGrids(in), gridName);
      std::ostringstream os(std::ios::binary);
      openvdb::io::Stream(os).write(openvdb::GridCPtrVec{grid});
      return os.str();
    });
  }, ChildDeadline::forInput(bytes.size()));
}

template <typename GridT>
void densify(const GridT& grid, const openvdb::CoordBBox& box, const ResourceLimits& limits,
             VoxelData& v) {
  allocateSamples(v.values, v.voxelCount(), v.source, limits);
  openvdb::tools::Dense<float, openvdb::tools::LayoutXYZ> dense(box, v.values.data());
  openvdb::tools::copyToDense(grid, dense);
}

openvdb::CoordBBox activeBox(const std::string& path, const openvdb::GridBase& grid,
                             VoxelData& v) {
  const openvdb::CoordBBox box = grid.evalActiveVoxelBoundingBox();
  if (box.empty()) badInput(path, "grid \"" + clip(grid.getName()) + "\" has no active voxels");
  // In 64 bits: Coord::dim() overflows int32 for a box spanning the index space.
  std::array<uint64_t, 3> d{};
  for (int i = 0; i < 3; ++i) d[i] = uint64_t(int64_t(box.max()[i]) - int64_t(box.min()[i]) + 1);
  checkDimensions(path + " (grid \"" + clip(grid.getName()) + "\")", d);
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

VoxelData readGrid(const std::string& path, const LoadOptions& options) {
  openvdb::initialize();
  const std::vector<uint8_t> bytes = readFileBytes(path, options.limits);
  checkVdbLayout(path, bytes);
  const std::string reply = readIsolated(path, bytes, options);
  MemoryBuf buf(reply.data(), reply.size());
  std::istream clean(&buf);
  const openvdb::GridBase::Ptr grid = readAllGrids(clean)->at(0);
  VoxelData v;
  v.source = path;
  const openvdb::CoordBBox box = activeBox(path, *grid, v);
  readTransform(path, *grid, box, v);
  readVfMetadata(path, *grid, v);
  if (auto f = openvdb::GridBase::grid<openvdb::FloatGrid>(grid)) densify(*f, box, options.limits, v);
  else densify(*openvdb::GridBase::grid<openvdb::DoubleGrid>(grid), box, options.limits, v);
  return v;
}

}  // namespace

VoxelData loadVdb(const std::string& path, const LoadOptions& options) {
  return asBadInput(path, [&] { return readGrid(path, options); });
}

}  // namespace vf
