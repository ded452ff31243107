#include "volume/volume.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <sstream>
#include <tuple>

#include <openvdb/tools/Dense.h>

#include "core/error.h"
#include "volume/cubic_field.h"
#include "volume/histogram.h"
#include "volume/trilinear.h"
#include "volume/volume_grid.h"

namespace vf {

IsoValue IsoValue::parse(const std::string& text) {
  IsoValue iso;
  std::string s = text;
  auto trim = [](std::string& t) {
    while (!t.empty() && std::isspace(static_cast<unsigned char>(t.back()))) t.pop_back();
    size_t i = 0;
    while (i < t.size() && std::isspace(static_cast<unsigned char>(t[i]))) ++i;
    t.erase(0, i);
  };
  trim(s);
  // Named from the histogram: "otsu", "otsu:K", "suggested:N".
  std::string lower;
  for (char ch : s) lower += char(std::tolower(static_cast<unsigned char>(ch)));
  for (const auto& [word, unit, bound] : {std::tuple{std::string("otsu"), Unit::Otsu, 3},
                                          std::tuple{std::string("suggested"), Unit::Suggested, 1000000}}) {
    if (lower.compare(0, word.size(), word) != 0) continue;
    std::string rest = lower.substr(word.size());
    trim(rest);
    iso.unit = unit;
    if (rest.empty() && unit == Unit::Otsu) {
      iso.value = 0;  // the background | first tissue boundary
      return iso;
    }
    int k = 0;
    size_t used = 0;
    if (!rest.empty() && rest[0] == ':') {
      rest.erase(0, 1);
      trim(rest);
      try {
        k = std::stoi(rest, &used);
      } catch (const std::exception&) {
        used = 0;
      }
    }
    if (used == 0 || used != rest.size() || k < 1 || k > bound)
      badInput("iso-value \"" + text + "\": " +
               (unit == Unit::Otsu ? std::string("\"otsu\" is the background | first tissue boundary and \"otsu:K\" "
                                                 "4-class Otsu boundary K = 1..3 (as `volumeflies info` prints them)")
                                   : std::string("\"suggested:N\" names the N-th iso-value `volumeflies info` suggests, N = 1, 2, ...")));
    iso.value = k;
    return iso;
  }
  auto strip = [&](const std::string& suffix) {
    if (s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0) {
      s.erase(s.size() - suffix.size());
      trim(s);
      return true;
    }
    return false;
  };
  if (strip("%")) iso.unit = Unit::Percent;
  else if (strip("normalised") || strip("normalized") || strip("norm")) iso.unit = Unit::Normalised;
  else if (strip("raw")) iso.unit = Unit::Raw;
  char* end = nullptr;
  iso.value = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(iso.value))
    badInput("iso-value \"" + text + "\" is not a number with an optional unit "
             "(e.g. 50, \"50 raw\", \"19.6%\", \"0.196 normalised\") or a name from the scan's histogram "
             "(\"otsu\", \"otsu:2\", \"suggested:1\")");
  return iso;
}

std::string IsoValue::describe() const {
  std::ostringstream o;
  if (unit == Unit::Otsu) return value == 0 ? std::string("otsu") : "otsu:" + std::to_string(int(value));
  if (unit == Unit::Suggested) return "suggested:" + std::to_string(int(value));
  o << value << (unit == Unit::Percent ? "%" : unit == Unit::Normalised ? " normalised" : " raw");
  return o.str();
}

openvdb::FloatGrid::Ptr makeGrid(const VoxelData& data, const std::vector<float>& normalised) {
  openvdb::initialize();
  auto grid = openvdb::FloatGrid::create(0.0f);
  openvdb::math::Mat4d m = openvdb::math::Mat4d::identity();
  // OpenVDB multiplies row vectors: world = ijk * M.
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m[r][c] = data.direction[c][r] * data.spacing[r];
  for (int c = 0; c < 3; ++c) m[3][c] = data.origin[c];
  grid->setTransform(openvdb::math::Transform::createLinearTransform(m));
  openvdb::CoordBBox box(openvdb::Coord(0, 0, 0),
                         openvdb::Coord(int(data.dims[0]) - 1, int(data.dims[1]) - 1,
                                        int(data.dims[2]) - 1));
  openvdb::tools::Dense<const float, openvdb::tools::LayoutXYZ> dense(box, normalised.data());
  openvdb::tools::copyFromDense(dense, *grid, 0.0f);
  grid->setGridClass(openvdb::GRID_FOG_VOLUME);
  grid->setName("density");
  return grid;
}

Volume::Volume(VoxelData data) : named_(std::make_shared<NamedIsoCache>()) {
  finaliseRanges(data);
  dims_ = data.dims;
  spacing_ = data.spacing;
  origin_ = data.origin;
  direction_ = data.direction;
  patient_ = spaceToLps(data.space) * direction_;
  space_ = data.space;
  type_ = data.type;
  source_ = data.source;
  formatRange_ = data.formatRange;
  float lo = std::numeric_limits<float>::max(), hi = -lo;
  for (float x : data.values) { lo = std::min(lo, x); hi = std::max(hi, x); }
  rawRange_ = {lo, hi};

  const double scale = 1.0 / (formatRange_[1] - formatRange_[0]);
  dense_.resize(data.values.size());
  for (size_t i = 0; i < data.values.size(); ++i)
    dense_[i] = static_cast<float>((data.values[i] - formatRange_[0]) * scale);
  data.values.clear();
  data.values.shrink_to_fit();
  grid_ = makeGrid(data, dense_);

  Vec3d extent;
  for (int a = 0; a < 3; ++a)
    extent[a] = double(std::max<size_t>(dims_[a], 2) - 1) * spacing_[a];
  windowLength_ = std::max({extent[0], extent[1], extent[2]});
  for (int a = 0; a < 3; ++a) {
    windowExtent_[a] = double(dims_[a] - 1) * spacing_[a] / windowLength_;
    voxelWindow_[a] = spacing_[a] / windowLength_;
    indexPerWindow_[a] = windowLength_ / spacing_[a];
  }
}

Volume::~Volume() = default;
Volume::Volume(Volume&&) noexcept = default;
Volume& Volume::operator=(Volume&&) noexcept = default;

double Volume::toNormalised(double raw) const {
  return (raw - formatRange_[0]) / (formatRange_[1] - formatRange_[0]);
}
double Volume::toRaw(double n) const {
  return formatRange_[0] + n * (formatRange_[1] - formatRange_[0]);
}
struct Volume::NamedIsoCache {
  std::once_flag once;
  NamedIsoValues values;
};

const NamedIsoValues& Volume::namedIsoValues() const {
  std::call_once(named_->once, [this] { named_->values = nameIsoValues(histogramOf(*this, 256)); });
  return named_->values;
}

namespace {

// The suggestion a named iso-value picks; BadInput when the scan has none.
const IsoSuggestion& namedSuggestion(const Volume& v, const IsoValue& iso, const std::string& where) {
  const NamedIsoValues& named = v.namedIsoValues();
  const size_t k = size_t(iso.value);
  if (iso.unit == IsoValue::Unit::Otsu && k == 0 && named.outer) return *named.outer;
  const auto& list = iso.unit == IsoValue::Unit::Otsu ? named.otsu : named.suggested;
  if (k >= 1 && k <= list.size()) return list[k - 1];
  std::ostringstream o;
  o << (where.empty() ? "" : where + ": ") << "iso-value " << iso.describe() << ": " << v.source();
  const auto range = v.rawRange();
  if (list.empty())
    o << " has no " << (iso.unit == IsoValue::Unit::Otsu ? "Otsu thresholds" : "suggested iso-values")
      << " (its values are all " << range[0] << ")";
  else {
    o << " has " << list.size() << " " << (iso.unit == IsoValue::Unit::Otsu ? "Otsu thresholds" : "suggested iso-values")
      << " (";
    for (size_t i = 0; i < list.size(); ++i) o << (i ? ", " : "") << list[i].value;
    o << " raw; `volumeflies info` lists them)";
  }
  badInput(o.str());
}

}  // namespace

double Volume::isoNormalised(const IsoValue& iso, const std::string& where) const {
  switch (iso.unit) {
    case IsoValue::Unit::Raw: return toNormalised(iso.value);
    case IsoValue::Unit::Normalised: return iso.value;
    case IsoValue::Unit::Percent: return iso.value / 100.0;
    case IsoValue::Unit::Otsu:
    case IsoValue::Unit::Suggested: return toNormalised(namedSuggestion(*this, iso, where).value);
  }
  return iso.value;
}

std::string Volume::describeIso(const IsoValue& iso) const {
  std::ostringstream o;
  if (iso.unit == IsoValue::Unit::Raw) {
    o << iso.value << " raw";
    return o.str();
  }
  if (iso.named()) {
    const IsoSuggestion& s = namedSuggestion(*this, iso, "");
    o << iso.describe() << " = " << s.value << " raw (" << s.separates << ")";
    return o.str();
  }
  o << iso.describe() << " = " << toRaw(isoNormalised(iso)) << " raw";
  return o.str();
}
double Volume::checkedIso(const IsoValue& iso, const std::string& where) const {
  double n = isoNormalised(iso, where);
  double lo = toNormalised(rawRange_[0]), hi = toNormalised(rawRange_[1]);
  if (!(n > lo && n < hi)) {
    // A surface needs voxels on both sides: at an end of the range there
    // are none on one side, which is not the same as lying outside it.
    std::ostringstream o;
    o << where << ": iso-value " << iso.describe();
    if (iso.unit != IsoValue::Unit::Raw) o << " (raw " << toRaw(n) << ")";
    const double eps = 1e-9 * std::max(1.0, std::abs(hi - lo));
    if (std::abs(n - lo) <= eps || std::abs(n - hi) <= eps)
      o << " is the data's " << (std::abs(n - lo) <= eps ? "minimum" : "maximum") << " (range " << rawRange_[0]
        << ".." << rawRange_[1] << " of " << source_ << "): no voxel lies "
        << (std::abs(n - lo) <= eps ? "below" : "above") << " it, so there is no surface; choose a value strictly between "
        << rawRange_[0] << " and " << rawRange_[1];
    else {
      o << " lies outside the data range " << rawRange_[0] << ".." << rawRange_[1] << " of " << source_
        << ", so there is no surface";
      // Percentages and normalised values are of the format's range (the
      // whole int16 range for an int16 file), not of the data's: say what
      // the same fraction of the data's range would be.
      if (iso.unit == IsoValue::Unit::Percent || iso.unit == IsoValue::Unit::Normalised) {
        const double f = iso.unit == IsoValue::Unit::Percent ? iso.value / 100.0 : iso.value;
        if (f > 0.0 && f < 1.0)
          o << "; " << iso.describe() << " is of the format's range " << formatRange_[0] << ".." << formatRange_[1]
            << ": the same fraction of the data's range is raw " << rawRange_[0] + f * (rawRange_[1] - rawRange_[0])
            << " (iso = " << rawRange_[0] + f * (rawRange_[1] - rawRange_[0]) << ")";
        else
          o << "; give a raw value between " << rawRange_[0] << " and " << rawRange_[1];
      }
    }
    badInput(o.str());
  }
  return n;
}

double Volume::meanVoxelInWindow() const {
  return (voxelWindow_[0] + voxelWindow_[1] + voxelWindow_[2]) / 3.0;
}
Vec3d Volume::windowToIndex(const Vec3d& w) const {
  return Vec3d(w[0] * indexPerWindow_[0], w[1] * indexPerWindow_[1], w[2] * indexPerWindow_[2]);
}
Vec3d Volume::indexToWindow(const Vec3d& ijk) const {
  return Vec3d(ijk[0] * voxelWindow_[0], ijk[1] * voxelWindow_[1], ijk[2] * voxelWindow_[2]);
}
Vec3d Volume::windowToWorld(const Vec3d& w) const {
  return volumeGrid(*this)->indexToWorld(windowToIndex(w));
}

Vec3d Volume::worldToWindow(const Vec3d& world) const {
  return indexToWindow(volumeGrid(*this)->worldToIndex(world));
}

Vec3d Volume::windowToPatient(const Vec3d& w) const { return spaceToLps(space_) * windowToWorld(w); }
// spaceToLps only flips axes, so it is its own inverse.
Vec3d Volume::patientToWindow(const Vec3d& lps) const { return worldToWindow(spaceToLps(space_) * lps); }

double Volume::bytes() const {
  // The dense copy, and the OpenVDB grid's leaves (4 bytes a voxel plus masks).
  return double(dense_.size()) * (4.0 + 4.2);
}

float Volume::valueIndex(double x, double y, double z) const {
  return static_cast<float>(trilinearAt(dense_.data(), dims_, x, y, z));
}

float Volume::value(const Vec3d& w) const {
  Vec3d i = windowToIndex(w);
  return valueIndex(i[0], i[1], i[2]);
}

Vec3d Volume::gradient(const Vec3d& w) const { return gradient(w, 1.0); }

Vec3d Volume::gradient(const Vec3d& w, double h) const {
  Vec3d i = windowToIndex(w);
  Vec3d g;
  const double k = 0.5 / h;
  g[0] = (valueIndex(i[0] + h, i[1], i[2]) - valueIndex(i[0] - h, i[1], i[2])) * k * indexPerWindow_[0];
  g[1] = (valueIndex(i[0], i[1] + h, i[2]) - valueIndex(i[0], i[1] - h, i[2])) * k * indexPerWindow_[1];
  g[2] = (valueIndex(i[0], i[1], i[2] + h) - valueIndex(i[0], i[1], i[2] - h)) * k * indexPerWindow_[2];
  return g;
}

void Volume::setSurfaceInterpolation(SurfaceInterpolation how) {
  if (how == SurfaceInterpolation::Cubic) cubic_ = std::make_shared<const CubicField>(*this);
  else cubic_.reset();
}

double Volume::surfaceValue(const Vec3d& w) const {
  if (!cubic_) return double(value(w));
  Vec3d i = windowToIndex(w);
  return cubic_->valueAtIndex(i[0], i[1], i[2]);
}

double Volume::surfaceValueIndex(double x, double y, double z) const {
  return cubic_ ? cubic_->valueAtIndex(x, y, z) : double(valueIndex(x, y, z));
}

Vec3d Volume::surfaceGradient(const Vec3d& w) const {
  if (!cubic_) return gradient(w);
  Vec3d g;
  cubic_->valueGradient(w, g);
  return g;
}

double Volume::surfaceSample(const Vec3d& w, Vec3d& g) const {
  if (!cubic_) {
    g = gradient(w);
    return double(value(w));
  }
  return cubic_->valueGradient(w, g);
}

}  // namespace vf
