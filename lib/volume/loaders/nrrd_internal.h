// What the NRRD reader's files share (nrrd.cpp, nrrd_header.cpp,
// nrrd_geometry.cpp, nrrd_data_files.cpp): the parsed header with the line of
// every field, so each message can point at the line that caused it, the
// sample layout it implies, and the steps loadNrrd runs in order.
#pragma once
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "volume/loaders/loaders.h"

namespace vf::nrrd {

struct Field {
  std::string value;
  int line = 0;
};

struct Header {
  std::string path;
  std::vector<uint8_t> bytes;  // the whole header file; attached data lives here too
  std::map<std::string, Field> fields;
  std::map<std::string, std::string> keyValues;  // "key:=value" lines, unescaped (last wins)
  std::vector<std::string> listedFiles;  // lines after "data file: LIST"
  std::optional<size_t> dataOffset;      // start of attached data, if a blank line ended the header
  int lastLine = 0;
  bool allowOutsideData = false;         // LoadOptions: data files outside the header's folder
  ResourceLimits limits;                 // LoadOptions: what reading may allocate
};

enum class Encoding { Raw, Gzip, Ascii, Hex };

struct Layout {
  int dimension = 0;
  std::vector<uint64_t> sizes;  // all NRRD axes, fastest first
  // Label layers of a layered segmentation (4-D, first axis of kind "list",
  // as 3D Slicer writes .seg.nrrd): sizes[0]; 1 for a scalar volume.
  uint64_t layers = 1;
  ScalarType type = ScalarType::UInt8;
  Encoding encoding = Encoding::Raw;
  Endian endian = Endian::Little;
  long long lineSkip = 0;
  long long byteSkip = 0;
};

struct Geometry {
  openvdb::math::Vec3d spacing{1.0, 1.0, 1.0};
  openvdb::math::Vec3d origin{0.0, 0.0, 0.0};
  openvdb::math::Mat3d direction = openvdb::math::Mat3d::identity();
};

struct DataFiles {
  std::vector<std::string> paths;  // empty: data attached to the header
  int subdim = 0;                  // NRRD axes held by each file
  int line = 0;                    // of the "data file" field, for messages
};

// Whole-string integer and number parsing, locale-independent; parseDouble
// accepts "nan", which NRRD uses for unknown per-axis values.
bool parseInt(const std::string& s, long long& out);
bool parseDouble(std::string_view s, double& out);

// "FILE: line N", the prefix of every message about a header line.
std::string at(const Header& h, int line);
const Field* findField(const Header& h, const std::string& name);
// BadInput naming the field when the header lacks it.
const Field& requireField(const Header& h, const std::string& name);
// True for "data file: LIST [subdim]", whose file names follow the header.
bool isListDataFile(const std::string& value);

// The volume's three spatial axes among the NRRD axes (skipping a leading size-1 axis).
inline int firstSpatialAxis(const Layout& l) { return l.dimension - 3; }

// The steps of loadNrrd, in order; each throws BadInput on what it refuses.
Header readHeader(const std::string& path, const LoadOptions& options);  // nrrd_header.cpp
Layout parseLayout(const Header& h);                                      // nrrd_header.cpp
Geometry parseGeometry(const Header& h, const Layout& l);                 // nrrd_geometry.cpp
DataFiles findDataFiles(const Header& h, const Layout& l);                // nrrd_data_files.cpp
// Decodes the samples (attached or from `files`) into `values`, allocating
// them only once the first chunk's data has proved to be there (nrrd.cpp).
void readSamples(const Header& h, const Layout& l, const DataFiles& files,
                 std::vector<float>& values, size_t total);

}  // namespace vf::nrrd
