// VTK XML ImageData (.vti) loader.
//
// The XML part is parsed with pugixml. Appended data is raw binary that need
// not be valid XML, so the file is split at <AppendedData>'s '_' marker: only
// the text before it goes to pugixml (with the open tags closed for it), and
// arrays are then read from the blob by their offsets.
//
// Supported: byte_order Little/BigEndian, header_type UInt32/UInt64,
// vtkZLibDataCompressor or no compression; DataArray format appended (raw or
// base64 encoding), binary (inline base64) and ascii; all ten numeric types;
// Origin, Spacing, Direction and non-zero extents; several Pieces assembled
// into WholeExtent. The volume is the PointData's active Scalars array, else
// its first single-component array. Not supported (clear errors): other
// compressors (LZ4, LZMA), multi-component arrays, CellData-only files.
//
// This file reads the structure (file-wide settings, ImageData, Pieces,
// geometry, the array to use); vti_decode.cpp decodes the arrays' bytes.
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <pugixml.hpp>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/file_io.h"
#include "core/text.h"
#include "volume/loaders/loaders.h"
#include "volume/loaders/vti_internal.h"

namespace vf {

namespace vti {

namespace {

int lineAt(const std::string& text, ptrdiff_t offset) {
  if (offset < 0) return 0;
  const size_t end = std::min(static_cast<size_t>(offset), text.size());
  return 1 + static_cast<int>(
                 std::count(text.begin(), text.begin() + static_cast<ptrdiff_t>(end), '\n'));
}

}  // namespace

// "<DataArray Name="x"> (line 5)": names the element a problem is in.
std::string where(const Context& c, const pugi::xml_node& n) {
  std::string s = std::string("<") + n.name();
  if (const char* name = n.attribute("Name").as_string(nullptr))
    s += std::string(" Name=\"") + name + "\"";
  s += ">";
  const int line = lineAt(c.xml, n.offset_debug());
  if (line > 0) s += " (line " + std::to_string(line) + ")";
  return s;
}

[[noreturn]] void bad(const Context& c, const pugi::xml_node& n, const std::string& problem) {
  badInput(c.path, where(c, n) + ": " + problem);
}

namespace {

std::vector<double> numberAttr(const Context& c, const pugi::xml_node& n, const char* name,
                               size_t count) {
  const std::string text = n.attribute(name).as_string();
  std::vector<double> out;
  for (const std::string& w : words(text.c_str())) {
    char* end = nullptr;
    errno = 0;
    const double d = std::strtod(w.c_str(), &end);
    if (end != w.c_str() + w.size() || errno == ERANGE || !std::isfinite(d))
      bad(c, n, std::string(name) + " has a value that is not a number: " + quoteText(w));
    out.push_back(d);
  }
  if (out.size() != count)
    bad(c, n,
        std::string(name) + " needs " + std::to_string(count) + " numbers, got " + quoteText(text));
  return out;
}

}  // namespace

int64_t integerOf(const Context& c, const pugi::xml_node& n, const char* name,
                  const std::string& w) {
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(w.c_str(), &end, 10);
  if (w.empty() || end != w.c_str() + w.size() || errno == ERANGE)
    bad(c, n, std::string(name) + " must hold integers, got " + quoteText(w));
  return v;
}

namespace {

Extent extentAttr(const Context& c, const pugi::xml_node& n, const char* name) {
  if (!n.attribute(name)) bad(c, n, std::string("has no ") + name + " attribute");
  const std::vector<std::string> w = words(n.attribute(name).as_string());
  if (w.size() != 6)
    bad(c, n,
        std::string(name) + " needs 6 integers, got " + quoteText(n.attribute(name).as_string()));
  Extent e{};
  for (int i = 0; i < 6; ++i) e[i] = integerOf(c, n, name, w[i]);
  return e;
}

uint64_t extentSize(const Extent& e, int axis) {
  // Unsigned difference: cannot overflow for any pair of 64-bit bounds.
  if (e[2 * axis + 1] < e[2 * axis]) return 0;
  return static_cast<uint64_t>(e[2 * axis + 1]) - static_cast<uint64_t>(e[2 * axis]) + 1;
}

// ---- file splitting and file-wide settings --------------------------------

// Returns the XML prefix (closed so pugixml accepts it) and records where the
// appended blob starts.
std::string splitAppended(const std::vector<uint8_t>& bytes, Context& c) {
  static const std::string tag = "<AppendedData";
  const auto it = std::search(bytes.begin(), bytes.end(), tag.begin(), tag.end());
  if (it == bytes.end()) return std::string(bytes.begin(), bytes.end());
  c.hasAppended = true;
  const auto close = std::find(it, bytes.end(), static_cast<uint8_t>('>'));
  if (close == bytes.end()) badInput(c.path, "the <AppendedData> tag is never closed");
  const bool selfClosing = *(close - 1) == '/';
  std::string xml(bytes.begin(), close + 1);
  xml += selfClosing ? "</VTKFile>" : "</AppendedData></VTKFile>";
  if (!selfClosing) {
    auto p = close + 1;
    while (p != bytes.end() && std::isspace(*p)) ++p;
    if (p != bytes.end() && *p == '_') {
      c.blob = &*p + 1;
      c.blobSize = static_cast<size_t>(bytes.end() - p) - 1;
    }
  }
  return xml;
}

void readFileSettings(Context& c, const pugi::xml_node& root) {
  const std::string type = root.attribute("type").as_string();
  if (type != "ImageData")
    bad(c, root, "type is " + quoteText(type) + "; only ImageData (.vti) files are supported");
  const std::string order = root.attribute("byte_order").as_string("LittleEndian");
  if (order == "BigEndian")
    c.endian = Endian::Big;
  else if (order != "LittleEndian")
    bad(c, root, "byte_order must be LittleEndian or BigEndian, got " + quoteText(order));
  const std::string header = root.attribute("header_type").as_string("UInt32");
  if (header == "UInt64")
    c.header64 = true;
  else if (header != "UInt32")
    bad(c, root, "header_type must be UInt32 or UInt64, got " + quoteText(header));
  const std::string compressor = root.attribute("compressor").as_string();
  if (compressor == "vtkZLibDataCompressor")
    c.zlib = true;
  else if (!compressor.empty())
    bad(c, root,
        "compressor " + quoteText(compressor) +
            " is not supported (only vtkZLibDataCompressor or none)");
}

void readAppendedSettings(Context& c, const pugi::xml_node& root) {
  const pugi::xml_node app = root.child("AppendedData");
  if (!app) return;
  const std::string enc = app.attribute("encoding").as_string("raw");
  if (enc == "base64")
    c.appendedBase64 = true;
  else if (enc != "raw")
    bad(c, app, "encoding must be raw or base64, got " + quoteText(enc));
}

ScalarType arrayType(const Context& c, const pugi::xml_node& n) {
  struct Name {
    const char* name;
    ScalarType type;
  };
  static const Name kTypes[] = {{"Int8", ScalarType::Int8},       {"UInt8", ScalarType::UInt8},
                                {"Int16", ScalarType::Int16},     {"UInt16", ScalarType::UInt16},
                                {"Int32", ScalarType::Int32},     {"UInt32", ScalarType::UInt32},
                                {"Int64", ScalarType::Int64},     {"UInt64", ScalarType::UInt64},
                                {"Float32", ScalarType::Float32}, {"Float64", ScalarType::Float64}};
  const std::string type = n.attribute("type").as_string();
  for (const Name& t : kTypes)
    if (type == t.name) return t.type;
  bad(c, n,
      "type " + quoteText(type) + " is not a supported numeric type (Int8..UInt64, Float32, Float64)");
}

// ---- array choice and pieces -----------------------------------------------

int components(const pugi::xml_node& n) { return n.attribute("NumberOfComponents").as_int(1); }

// The active Scalars array, else the first single-component one.
pugi::xml_node chooseArray(const Context& c, const pugi::xml_node& piece) {
  const pugi::xml_node pd = piece.child("PointData");
  if (!pd || !pd.child("DataArray")) {
    const bool cells = piece.child("CellData").child("DataArray");
    bad(c, piece,
        cells ? "has only CellData arrays; point data is needed (CellData is not "
                "supported)"
              : "has no PointData arrays");
  }
  const std::string active = pd.attribute("Scalars").as_string();
  if (!active.empty()) {
    const pugi::xml_node n = pd.find_child_by_attribute("DataArray", "Name", active.c_str());
    if (!n) bad(c, pd, "Scalars names " + quoteText(active) + " but no DataArray has that Name");
    if (components(n) != 1)
      bad(c, n,
          "the active Scalars array has " + std::to_string(components(n)) +
              " components; only single-component arrays are supported");
    return n;
  }
  for (pugi::xml_node n : pd.children("DataArray"))
    if (components(n) == 1) return n;
  bad(c, pd, "has only multi-component arrays; only single-component arrays are supported");
}

// The matching array of a later piece: same name as the first piece's.
pugi::xml_node arrayLike(const Context& c, const pugi::xml_node& piece,
                         const pugi::xml_node& first) {
  const char* name = first.attribute("Name").as_string(nullptr);
  if (!name) return chooseArray(c, piece);
  const pugi::xml_node n =
      piece.child("PointData").find_child_by_attribute("DataArray", "Name", name);
  if (!n) bad(c, piece, std::string("has no DataArray named '") + name + "' like the first Piece");
  return n;
}

void checkInside(const Context& c, const pugi::xml_node& piece, const Extent& e,
                 const Extent& whole) {
  for (int a = 0; a < 3; ++a)
    if (e[2 * a] < whole[2 * a] || e[2 * a + 1] > whole[2 * a + 1])
      bad(c, piece,
          "Extent reaches outside the ImageData's WholeExtent along axis " + std::to_string(a));
}

// Pieces that do not span WholeExtent are decoded apart and copied into
// place row by row; together they must cover every voxel exactly once.
void readPieces(const Context& c, const pugi::xml_node& image, const Extent& whole, VoxelData& v) {
  std::vector<pugi::xml_node> pieces;
  for (pugi::xml_node p : image.children("Piece")) pieces.push_back(p);
  if (pieces.empty()) bad(c, image, "has no <Piece>");
  const pugi::xml_node first = chooseArray(c, pieces[0]);
  v.type = arrayType(c, first);
  if (pieces.size() == 1 && extentAttr(c, pieces[0], "Extent") == whole) {
    checkArrayFits(c, first, v.type, v.voxelCount());
    allocateSamples(v.values, v.voxelCount(), c.path, c.limits);
    return decodeArray(c, first, v.type, v.voxelCount(), v.values.data());
  }
  // Every piece is checked before the volume is allocated.
  uint64_t stated = 0;
  for (const pugi::xml_node& piece : pieces) {
    const Extent e = extentAttr(c, piece, "Extent");
    const size_t nx = extentSize(e, 0), ny = extentSize(e, 1), nz = extentSize(e, 2);
    if (nx == 0 || ny == 0 || nz == 0) continue;  // VTK writes empty pieces for idle processes
    checkInside(c, piece, e, whole);  // so nx * ny * nz <= the checked whole volume
    const pugi::xml_node arr = piece == pieces[0] ? first : arrayLike(c, piece, first);
    if (arrayType(c, arr) != v.type) bad(c, arr, "type differs from the first Piece's array");
    checkArrayFits(c, arr, v.type, nx * ny * nz);
    stated += nx * ny * nz;  // pieces x 2^31 cannot overflow
  }
  if (stated < v.voxelCount())
    bad(c, image,
        "its Pieces leave " + std::to_string(v.voxelCount() - stated) +
            " voxels of WholeExtent without data");
  allocateSamples(v.values, v.voxelCount(), c.path, c.limits);
  std::vector<uint8_t> covered(v.voxelCount(), 0);
  size_t filled = 0;
  for (const pugi::xml_node& piece : pieces) {
    const Extent e = extentAttr(c, piece, "Extent");
    const size_t nx = extentSize(e, 0), ny = extentSize(e, 1), nz = extentSize(e, 2);
    if (nx == 0 || ny == 0 || nz == 0) continue;
    const pugi::xml_node arr = piece == pieces[0] ? first : arrayLike(c, piece, first);
    std::vector<float> part(nx * ny * nz);
    decodeArray(c, arr, v.type, part.size(), part.data());
    for (size_t z = 0; z < nz; ++z)
      for (size_t y = 0; y < ny; ++y) {
        const size_t dst = static_cast<size_t>(e[0] - whole[0]) +
                           v.dims[0] * (static_cast<size_t>(e[2] - whole[2]) + y +
                                        v.dims[1] * (static_cast<size_t>(e[4] - whole[4]) + z));
        std::copy_n(part.data() + (z * ny + y) * nx, nx, v.values.data() + dst);
        for (size_t x = 0; x < nx; ++x)
          if (covered[dst + x]++) bad(c, piece, "overlaps another Piece");
      }
    filled += part.size();
  }
  if (filled != v.voxelCount())
    bad(c, image,
        "its Pieces leave " + std::to_string(v.voxelCount() - filled) +
            " voxels of WholeExtent without data");
}

// VTK maps index (i,j,k) to Origin + Direction * (i*sx, j*sy, k*sz), with
// Direction stored row-major, so its columns are the index-axis directions.
// Column lengths other than 1 are folded into the spacing to keep the
// mapping exact while `direction` stays unit.
void readGeometry(const Context& c, const pugi::xml_node& image, const Extent& whole,
                  VoxelData& v) {
  if (image.attribute("Spacing")) {
    const std::vector<double> s = numberAttr(c, image, "Spacing", 3);
    for (int i = 0; i < 3; ++i) {
      if (!(s[i] > 0.0))
        bad(c, image,
            "Spacing must be positive, got " + quoteText(image.attribute("Spacing").as_string()));
      v.spacing[i] = s[i];
    }
  }
  openvdb::math::Vec3d origin(0.0);
  if (image.attribute("Origin")) {
    const std::vector<double> o = numberAttr(c, image, "Origin", 3);
    origin = openvdb::math::Vec3d(o[0], o[1], o[2]);
  }
  openvdb::math::Mat3d d = openvdb::math::Mat3d::identity();
  if (image.attribute("Direction")) {
    const std::vector<double> m = numberAttr(c, image, "Direction", 9);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) d(i, j) = m[3 * i + j];
    const std::string problem = applyDirectionColumns(v, d);
    if (!problem.empty()) bad(c, image, "Direction: " + problem);
  }
  // Our voxel (0,0,0) is the extent's first point, not index (0,0,0).
  const openvdb::math::Vec3d first(whole[0] * v.spacing[0], whole[2] * v.spacing[1],
                                   whole[4] * v.spacing[2]);
  v.origin = origin + d * first;
}

pugi::xml_node parseXml(Context& c, pugi::xml_document& doc) {
  const pugi::xml_parse_result r = doc.load_buffer(c.xml.data(), c.xml.size());
  if (!r)
    badInput(c.path, "invalid XML at line " + std::to_string(lineAt(c.xml, r.offset)) + ": " +
                         r.description());
  const pugi::xml_node root = doc.child("VTKFile");
  if (!root) badInput(c.path, "not a VTK XML file (no <VTKFile> root element)");
  return root;
}

}  // namespace

}  // namespace vti

VoxelData loadVti(const std::string& path, const LoadOptions& options) {
  using namespace vti;
  const std::vector<uint8_t> bytes = readFileBytes(path, options.limits);
  Context c;
  c.path = path;
  c.limits = options.limits;
  c.xml = splitAppended(bytes, c);
  pugi::xml_document doc;
  const pugi::xml_node root = parseXml(c, doc);
  readFileSettings(c, root);
  readAppendedSettings(c, root);
  const pugi::xml_node image = root.child("ImageData");
  if (!image) bad(c, root, "has no <ImageData> element");
  const Extent whole = extentAttr(c, image, "WholeExtent");
  for (int a = 0; a < 3; ++a)
    if (extentSize(whole, a) == 0)
      bad(c, image,
          "WholeExtent is empty along axis " + std::to_string(a) + ": " +
              quoteText(image.attribute("WholeExtent").as_string()));
  VoxelData v;
  v.source = path;
  const std::array<uint64_t, 3> dims{extentSize(whole, 0), extentSize(whole, 1),
                                     extentSize(whole, 2)};
  checkDimensions(path, dims);
  for (int i = 0; i < 3; ++i) v.dims[i] = static_cast<size_t>(dims[i]);
  readGeometry(c, image, whole, v);
  readPieces(c, image, whole, v);
  return v;
}

}  // namespace vf

