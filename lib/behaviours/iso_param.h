// The iso-value parameter the locating and surface-following behaviours
// share. It belongs to the plugins: the volume knows iso-values
// (IsoValue, Volume::checkedIso), not scene tables.
#pragma once
#include <string>

#include "core/params.h"
#include "volume/volume.h"

namespace vf {

// An iso-value parameter: read and syntax-checked when the scene is parsed
// (before any volume exists), checked against the volume's data range once
// it is loaded. Errors carry the parameter's file:line.
struct IsoParam {
  IsoValue value;
  std::string site;  // "file:line: table" for messages
  bool given = false;
  // Reads `key`; an absent key leaves given false.
  static IsoParam read(Params& p, const std::string& key, const std::string& help);
  // The normalised iso-value on `v`; BadInput when outside its data range.
  double resolve(const Volume& v) const;
  // What it came to on `v` ("otsu:1 = 28.5 raw (Otsu: class 1 | 2 of 4 ...)"),
  // for the swarm's isoName and the progress line.
  std::string describe(const Volume& v) const { return v.describeIso(value); }
};

}  // namespace vf
