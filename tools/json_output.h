// The --json outputs, built with nlohmann-json so strings are escaped
// properly and no comma is placed by hand. ordered_json keeps the keys in
// the order they are set, the order docs/benchmarks.md lists them.
// Non-finite numbers are written as null, and bytes that are not UTF-8 (a
// Latin-1 DICOM description, a label name) as U+FFFD.
#pragma once
#include <string>

#include <nlohmann/json.hpp>

namespace vf::cli {

using Json = nlohmann::ordered_json;

inline std::string dumpText(const Json& j, int indent = -1) {
  return j.dump(indent, ' ', false, Json::error_handler_t::replace);
}

// An object with one key per line, and an array of objects (report rows)
// with one element per line; everything inside those is compact. Easy to
// read and to grep, still one valid JSON document.
inline std::string jsonText(const Json& j, int depth = 0) {
  const std::string pad(size_t(depth + 1) * 2, ' '), end(size_t(depth) * 2, ' ');
  if (j.is_object() && !j.empty() && depth < 2) {
    std::string out = "{\n";
    size_t i = 0;
    for (auto it = j.begin(); it != j.end(); ++it, ++i)
      out += pad + dumpText(Json(it.key())) + ": " + jsonText(it.value(), depth + 1) + (i + 1 < j.size() ? ",\n" : "\n");
    return out + end + "}";
  }
  if (j.is_array() && !j.empty() && j.front().is_object()) {
    std::string out = "[\n";
    for (size_t i = 0; i < j.size(); ++i) out += pad + dumpText(j[i]) + (i + 1 < j.size() ? ",\n" : "\n");
    return out + end + "]";
  }
  return dumpText(j);
}

}  // namespace vf::cli
