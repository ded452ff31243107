// Where an NRRD volume lies in its world: "space directions" and "space
// origin" when the file names a space, else per-axis "spacings" or the extent
// of "axis mins"/"axis maxs" with their centerings. Also refuses axes that
// hold components rather than positions ("kinds") and spaces that are not 3D.
// Directions and origin are kept in the file's own space, never converted.
#include <cctype>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/text.h"
#include "volume/loaders/nrrd_internal.h"

namespace vf::nrrd {

using openvdb::math::Vec3d;

namespace {

int spaceDimensionOf(const Header& h, const Field& f) {
  static const std::map<std::string, int> spaces = {
      {"right-anterior-superior", 3}, {"ras", 3}, {"left-anterior-superior", 3}, {"las", 3},
      {"left-posterior-superior", 3}, {"lps", 3}, {"scanner-xyz", 3}, {"3d-right-handed", 3},
      {"3d-left-handed", 3}, {"right-anterior-superior-time", 4}, {"rast", 4},
      {"left-anterior-superior-time", 4}, {"last", 4}, {"left-posterior-superior-time", 4},
      {"lpst", 4}, {"scanner-xyz-time", 4}, {"3d-right-handed-time", 4},
      {"3d-left-handed-time", 4}};
  auto it = spaces.find(lower(f.value));
  if (it == spaces.end()) badInput(at(h, f.line), "unknown space " + quoteText(f.value, '"'));
  return it->second;
}

// Files may name the space, give only its dimension, or (leniently) neither.
void checkSpaceIs3D(const Header& h) {
  const Field* space = findField(h, "space");
  const Field* dim = findField(h, "space dimension");
  int fromName = space ? spaceDimensionOf(h, *space) : 0;
  long long given = 0;
  if (dim && (!parseInt(dim->value, given) || given < 1))
    badInput(at(h, dim->line), "space dimension " + quoteText(dim->value, '"') +
                                   " is not a positive integer");
  if (space && dim && fromName != given)
    badInput(at(h, dim->line), "space dimension " + std::to_string(given) + " contradicts space " +
                                   quoteText(space->value, '"') + " (line " +
                                   std::to_string(space->line) + ")");
  int d = fromName ? fromName : static_cast<int>(given);
  if (d != 0 && d != 3)
    badInput(at(h, space ? space->line : dim->line),
             "a " + std::to_string(d) + "-dimensional space is not supported: vf needs 3D space");
}

// Parses "(x,y,z)", spaces allowed around the components.
Vec3d parseVector(const Header& h, const Field& f, const std::string& name,
                  const std::string& text) {
  std::string inner = text.substr(1, text.size() - 2);
  std::vector<double> comps;
  size_t start = 0;
  while (true) {
    size_t comma = inner.find(',', start);
    std::string part = trim(std::string_view(inner).substr(
        start, comma == std::string::npos ? std::string::npos : comma - start));
    double v = 0;
    if (!parseDouble(part, v))
      badInput(at(h, f.line), name + ": " + quoteText(part, '"') + " in " + quoteText(text, '"') +
                                  " is not a number");
    comps.push_back(v);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (comps.size() != 3)
    badInput(at(h, f.line), name + ": vector " + quoteText(text, '"') + " has " +
                                std::to_string(comps.size()) +
                                " components, expected 3 (3D space)");
  return Vec3d(comps[0], comps[1], comps[2]);
}

// Splits "(1,0,0) none (0, 1, 0)" into vectors and "none" entries.
std::vector<std::optional<Vec3d>> parseVectors(const Header& h, const Field& f,
                                               const std::string& name) {
  std::vector<std::optional<Vec3d>> out;
  const std::string& s = f.value;
  size_t i = 0;
  while (true) {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    if (i >= s.size()) return out;
    size_t end = i;
    if (s[i] == '(') {
      end = s.find(')', i);
      if (end == std::string::npos)
        badInput(at(h, f.line), name + ": vector " + quoteText(s.substr(i), '"') + " lacks its ')'");
      out.emplace_back(parseVector(h, f, name, s.substr(i, ++end - i)));
    } else {
      while (end < s.size() && !std::isspace(static_cast<unsigned char>(s[end]))) ++end;
      std::string word = s.substr(i, end - i);
      if (lower(word) != "none")
        badInput(at(h, f.line), name + ": expected a vector like (1,0,0) or none, got " +
                                    quoteText(word, '"'));
      out.emplace_back(std::nullopt);
    }
    i = end;
  }
}

bool finite(const Vec3d& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

void applySpaceDirections(const Header& h, const Layout& l, const Field& f, Geometry& g) {
  auto vectors = parseVectors(h, f, "space directions");
  if (static_cast<int>(vectors.size()) != l.dimension)
    badInput(at(h, f.line), "space directions has " + std::to_string(vectors.size()) +
                                " entries but dimension is " + std::to_string(l.dimension));
  for (int i = 0; i < 3; ++i) {
    int axis = firstSpatialAxis(l) + i;
    const auto& v = vectors[axis];
    if (!v)
      badInput(at(h, f.line), "space directions: axis " + std::to_string(axis) +
                                  " is \"none\" but vf needs it to be a spatial axis");
    double len = v->length();
    if (!(len > 0.0) || !finite(*v))
      badInput(at(h, f.line), "space directions: axis " + std::to_string(axis) +
                                  " has a zero or non-finite vector");
    g.spacing[i] = len;
    g.direction.setCol(i, *v / len);
  }
  if (std::abs(g.direction.det()) < 1e-6)
    badInput(at(h, f.line), "space directions are not linearly independent");
}

std::vector<double> parsePerAxis(const Header& h, const Layout& l, const Field& f,
                                 const std::string& name) {
  auto words = vf::words(f.value);
  if (static_cast<int>(words.size()) != l.dimension)
    badInput(at(h, f.line), name + " has " + std::to_string(words.size()) +
                                " values but dimension is " + std::to_string(l.dimension));
  std::vector<double> values;
  for (const auto& w : words) {
    double v = 0;
    if (!parseDouble(w, v))
      badInput(at(h, f.line), name + ": " + quoteText(w, '"') + " is not a number");
    values.push_back(v);
  }
  return values;
}

// NRRD's default centering is cell; only "node" changes where samples sit.
std::vector<bool> nodeCentered(const Header& h, const Layout& l) {
  std::vector<bool> node(l.dimension, false);
  const Field* f = findField(h, "centerings");
  if (!f) return node;
  auto words = vf::words(lower(f->value));
  if (static_cast<int>(words.size()) != l.dimension)
    badInput(at(h, f->line), "centerings has " + std::to_string(words.size()) +
                                 " values but dimension is " + std::to_string(l.dimension));
  for (int i = 0; i < l.dimension; ++i) {
    if (words[i] != "node" && words[i] != "cell" && words[i] != "none" && words[i] != "???")
      badInput(at(h, f->line), "centerings: " + quoteText(words[i], '"') +
                                   " is not cell, node, none or ???");
    node[i] = words[i] == "node";
  }
  return node;
}

// Without a space, geometry is per axis: spacings, or else the extent given by
// axis mins/maxs. A negative spacing means the index runs against world axis i.
void applyAxisGeometry(const Header& h, const Layout& l, Geometry& g) {
  const Field* sp = findField(h, "spacings");
  const Field* mn = findField(h, "axis mins");
  const Field* mx = findField(h, "axis maxs");
  std::vector<double> spacings = sp ? parsePerAxis(h, l, *sp, "spacings") : std::vector<double>();
  std::vector<double> mins = mn ? parsePerAxis(h, l, *mn, "axis mins") : std::vector<double>();
  std::vector<double> maxs = mx ? parsePerAxis(h, l, *mx, "axis maxs") : std::vector<double>();
  std::vector<bool> node = nodeCentered(h, l);
  for (int i = 0; i < 3; ++i) {
    int axis = firstSpatialAxis(l) + i;
    double s = std::nan("");
    if (sp) s = spacings[axis];
    if (std::isnan(s) && mn && mx && std::isfinite(mins[axis]) && std::isfinite(maxs[axis])) {
      double intervals = static_cast<double>(l.sizes[axis]) - (node[axis] ? 1.0 : 0.0);
      if (intervals > 0) s = (maxs[axis] - mins[axis]) / intervals;
    }
    if (std::isnan(s)) s = 1.0;  // unknown spacing: unit voxels
    if (s == 0.0 || !std::isfinite(s))
      badInput(at(h, sp ? sp->line : mn->line),
               "spacing of axis " + std::to_string(axis) + " is zero or infinite");
    g.spacing[i] = std::abs(s);
    if (s < 0) g.direction(i, i) = -1.0;
    // Axis mins locate the first cell's edge for cell centering, its sample for node.
    if (mn && std::isfinite(mins[axis]))
      g.origin[i] = mins[axis] + (node[axis] ? 0.0 : 0.5 * s);
  }
}

void applySpaceOrigin(const Header& h, const Field& f, Geometry& g) {
  auto vectors = parseVectors(h, f, "space origin");
  if (vectors.size() != 1 || !vectors[0] || !finite(*vectors[0]))
    badInput(at(h, f.line), "space origin must be one finite vector like (0,0,0), got " +
                                quoteText(f.value, '"'));
  g.origin = *vectors[0];
}

// Without space directions, kinds are the only sign that an axis holds
// components (RGB, vectors, tensors) rather than positions; such data is not
// a scalar volume. Domain-like kinds, and any kind on a leading size-1 axis, pass.
void checkKinds(const Header& h, const Layout& l) {
  const Field* f = findField(h, "kinds");
  if (!f) return;
  auto words = vf::words(f->value);
  if (static_cast<int>(words.size()) != l.dimension)
    badInput(at(h, f->line), "kinds has " + std::to_string(words.size()) +
                                 " values but dimension is " + std::to_string(l.dimension));
  static const std::set<std::string> spatial = {"domain", "space", "time", "list", "scalar",
                                                "stub", "none", "???"};
  for (int axis = firstSpatialAxis(l); axis < l.dimension; ++axis)
    if (!spatial.count(lower(words[axis])))
      badInput(at(h, f->line), "axis " + std::to_string(axis) + " has kind " +
                                   quoteText(words[axis], '"') +
                                   ", so it is not a spatial axis: vf handles scalar volumes");
}

}  // namespace

Geometry parseGeometry(const Header& h, const Layout& l) {
  checkSpaceIs3D(h);
  checkKinds(h, l);
  Geometry g;
  const Field* dirs = findField(h, "space directions");
  const Field* spacings = findField(h, "spacings");
  if (dirs && spacings)
    badInput(at(h, spacings->line), "both \"spacings\" and \"space directions\" (line " +
                                        std::to_string(dirs->line) +
                                        ") are given; NRRD allows only one");
  if (dirs) applySpaceDirections(h, l, *dirs, g);
  else applyAxisGeometry(h, l, g);
  if (const Field* origin = findField(h, "space origin")) applySpaceOrigin(h, *origin, g);
  return g;
}

}  // namespace vf::nrrd
