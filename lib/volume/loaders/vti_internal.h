// What the .vti reader's two files share (vti.cpp reads the XML structure,
// vti_decode.cpp the arrays' bytes): the file-wide encoding settings and the
// appended blob, and how a problem names the element it is in.
#pragma once
#include <array>
#include <cstdint>
#include <pugixml.hpp>
#include <string>

#include "core/limits.h"
#include "volume/voxel_data.h"

namespace vf::vti {

using Extent = std::array<int64_t, 6>;  // x0 x1 y0 y1 z0 z1, inclusive

// Everything an array read needs: file-wide encoding settings, the appended
// blob, and the XML text for turning node offsets into line numbers.
struct Context {
  std::string path;
  std::string xml;
  Endian endian = Endian::Little;
  bool header64 = false;
  bool zlib = false;
  bool hasAppended = false;  // an <AppendedData> element exists
  bool appendedBase64 = false;
  const uint8_t* blob = nullptr;  // first byte after the '_' marker
  size_t blobSize = 0;
  ResourceLimits limits;  // LoadOptions: what reading may allocate
};

// "<DataArray Name="x"> (line 5)": names the element a problem is in.
std::string where(const Context& c, const pugi::xml_node& n);
// BadInput "FILE: <element> (line N): problem".
[[noreturn]] void bad(const Context& c, const pugi::xml_node& n, const std::string& problem);
// The integer `w` of attribute `name`, or bad() saying it is not one.
int64_t integerOf(const Context& c, const pugi::xml_node& n, const char* name, const std::string& w);

// Decodes `count` samples of the DataArray `n` (appended, binary or ascii,
// raw or zlib) into floats at `out`.
void decodeArray(const Context& c, const pugi::xml_node& n, ScalarType type, size_t count, float* out);
// Refuses an array the file is too small to hold before anything is
// allocated for it (large arrays only; decodeArray explains small ones).
void checkArrayFits(const Context& c, const pugi::xml_node& n, ScalarType type, size_t count);

}  // namespace vf::vti
