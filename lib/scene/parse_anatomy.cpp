// What a swarm shows of the anatomy: the volume its flies live on, the
// region they keep to ([swarm.region]), its own light ([swarm.light]), and
// the scene's cutaways ([[clip]]).
#include <cmath>

#include "core/error.h"
#include "scene/scene_parse.h"

namespace vf::scene_parse {

Vec3d vec3(const Params& p, const toml::table& t, const std::string& key) {
  const toml::array* a = t.get(key) ? t.get(key)->as_array() : nullptr;
  if (!a || a->size() != 3) p.fail(key, "'" + key + "' must be [x, y, z] (patient mm, LPS)");
  Vec3d v;
  for (int k = 0; k < 3; ++k) {
    if (!(*a)[size_t(k)].is_number()) p.fail(key, "'" + key + "' entries must be numbers");
    v[k] = *(*a)[size_t(k)].value<double>();
    if (!std::isfinite(v[k])) p.fail(key, "'" + key + "' entries must be finite");
  }
  return v;
}

namespace {

void parseRegion(Scene& s, SwarmSpec& spec, const toml::table& t, const std::string& where) {
  Params p(&t, s.file, where + " region");
  RegionSpec& r = spec.region;
  r.volume = p.getString("volume", "", "a label map (with 'labels') or a derived volume: flies stay where it selects");
  p.declare("labels", "array", "label values or names of the region's label map");
  p.declare("box", "array", "[[x0, y0, z0], [x1, y1, z1]]: opposite corners in patient mm (LPS)");
  p.declare("sphere", "table", "{ centre = [x, y, z], radius_mm = R } in patient mm (LPS)");
  r.inside = p.getBool("inside", true, "true: flies live inside the region; false: outside it");
  r.marginMm = p.getDouble("margin_mm", 0.0, "grows the region by this many mm (negative shrinks it)");
  r.location = p.location(t.contains("volume") ? "volume" : t.contains("box") ? "box" : "sphere");
  p.checkAllUsed();
  const int given = int(t.contains("volume")) + int(t.contains("box")) + int(t.contains("sphere"));
  if (given != 1) p.fail("", "give exactly one of 'volume' (with 'labels'), 'box' or 'sphere'");
  if (!std::isfinite(r.marginMm) || std::abs(r.marginMm) > 1e4) p.fail("margin_mm", "'margin_mm' must be a finite number of mm");
  if (t.contains("volume")) {
    r.kind = RegionSpec::Kind::Labels;
    r.volumeIndex = s.volumeIndex(r.volume);
    if (r.volumeIndex < 0) {
      std::string known;
      for (const auto& v : s.volumes) known += (known.empty() ? "" : ", ") + v.name;
      p.fail("volume", "the region names no volume \"" + r.volume + "\" (known: " + known + ")");
    }
    const VolumeSpec& v = s.volumes[size_t(r.volumeIndex)];
    if (!v.labels && !v.derived())
      p.fail("volume", "a region's volume must be a label map (kind = \"labels\") or a derived volume ('from'); \"" +
                           r.volume + "\" is a scan");
    if (const toml::node* l = t.get("labels")) {
      if (!v.labels) p.fail("labels", "\"" + r.volume + "\" is a derived volume: it selects its labels itself");
      const toml::array* a = l->as_array();
      if (!a || a->empty()) p.fail("labels", "'labels' must be a non-empty array of label values or names");
      for (const auto& e : *a) {
        if (e.is_integer()) r.labels.push_back(std::to_string(*e.value<int64_t>()));
        else if (e.is_string()) r.labels.push_back(*e.value<std::string>());
        else p.fail("labels", "'labels' entries must be integers (label values) or strings (label names)");
      }
    } else if (v.labels) {
      p.fail("volume", "a region on the label map \"" + r.volume + "\" needs 'labels' = [values or names]");
    }
  } else if (t.contains("box")) {
    if (t.contains("labels")) p.fail("labels", "'labels' goes with 'volume'");
    r.kind = RegionSpec::Kind::Box;
    const toml::array* a = t.get("box")->as_array();
    if (!a || a->size() != 2 || !(*a)[0].is_array() || !(*a)[1].is_array())
      p.fail("box", "'box' must be [[x0, y0, z0], [x1, y1, z1]]");
    toml::table corners;
    corners.insert("lo", *(*a)[0].as_array());
    corners.insert("hi", *(*a)[1].as_array());
    const Vec3d c0 = vec3(p, corners, "lo"), c1 = vec3(p, corners, "hi");
    for (int k = 0; k < 3; ++k) {
      r.lo[k] = std::min(c0[k], c1[k]);
      r.hi[k] = std::max(c0[k], c1[k]);
      if (!(r.hi[k] > r.lo[k])) p.fail("box", "'box' must have a positive size along every axis");
    }
  } else {
    if (t.contains("labels")) p.fail("labels", "'labels' goes with 'volume'");
    r.kind = RegionSpec::Kind::Sphere;
    const toml::node* n = t.get("sphere");
    if (!n->is_table()) p.fail("sphere", "'sphere' must be { centre = [x, y, z], radius_mm = R }");
    Params sp(n->as_table(), s.file, where + " region sphere");
    sp.declare("centre", "array", "[x, y, z] in patient mm (LPS)");
    r.radiusMm = sp.getDouble("radius_mm", 0.0, "radius in mm");
    sp.checkAllUsed();
    r.centre = vec3(sp, *n->as_table(), "centre");
    if (!(r.radiusMm > 0) || !std::isfinite(r.radiusMm)) sp.fail("radius_mm", "'radius_mm' must be a positive number of mm");
  }
}

}  // namespace

void parseSwarmAnatomy(Scene& s, SwarmSpec& spec, const toml::table& swarm, const std::string& volumeName,
                       const std::string& where, const Params& named) {
  if (!volumeName.empty()) {
    spec.volumeIndex = s.volumeIndex(volumeName);
    if (spec.volumeIndex < 0) {
      std::string known;
      for (const auto& v : s.volumes) known += (known.empty() ? "" : ", ") + v.name;
      named.fail("volume", "no volume is named \"" + volumeName + "\" (known: " + known + ")");
    }
  }
  if (const toml::node* r = swarm.get("region")) {
    if (!r->is_table()) named.fail("region", "'region' must be a table ([swarm.region])");
    parseRegion(s, spec, *r->as_table(), where);
  }
  if (const toml::node* l = swarm.get("light")) {
    if (!l->is_table()) named.fail("light", "'light' must be a table ([swarm.light])");
    spec.ownLight = true;
    parseLightTable(s.file, where + " light", l->as_table(), spec.light);
  }
}

void parseClips(Scene& s, const toml::node* node) {
  if (!node) return;
  if (!node->is_array_of_tables()) badInput(lineOf(s.file, *node) + ": 'clip' must be [[clip]] tables");
  size_t n = 0;
  for (const auto& e : *node->as_array()) {
    const toml::table& t = *e.as_table();
    Params p(&t, s.file, "clip " + std::to_string(++n));
    ClipSpec c;
    p.declare("point", "array", "[x, y, z]: a point of the plane, patient mm (LPS)");
    p.declare("normal", "array", "[nx, ny, nz]: the side it points to is removed");
    p.declare("normals", "array", "[[nx, ny, nz], ...] through 'point': removes only where every one points (a wedge)");
    p.declare("swarms", "array of strings", "the swarms it cuts; absent = every swarm");
    c.outline = p.getBool("outline", false, "draw the cut's edge in each cut swarm's colour");
    c.outlineWidthMm = p.getDouble("outline_width_mm", 0.25, "the outline's stroke width on the page");
    const std::string fill = p.getString("fill", "none", "\"hatch\": the cut face lined with parallel lines in the swarm's colour (section lining); \"none\"");
    c.fillSpacingMm = p.getDouble("fill_spacing_mm", 1.0, "between the section lining's lines, on the page");
    c.fillAngleDeg = p.getDouble("fill_angle", 45.0, "the section lining's angle on the page, degrees counter-clockwise from horizontal");
    c.location = p.location(t.contains("point") ? "point" : "");
    p.checkAllUsed();
    if (fill == "hatch") c.fill = ClipSpec::Fill::Hatch;
    else if (fill != "none") p.fail("fill", "'fill' must be \"none\" or \"hatch\", not \"" + fill + "\"");
    // At 0.1 mm a 1 m page holds 10,000 lines: the limit keeps the work bounded.
    if (!(c.fillSpacingMm >= 0.1) || c.fillSpacingMm > 50)
      p.fail("fill_spacing_mm", "'fill_spacing_mm' must be in [0.1, 50] mm");
    if (!std::isfinite(c.fillAngleDeg) || std::abs(c.fillAngleDeg) > 360)
      p.fail("fill_angle", "'fill_angle' must be in [-360, 360] degrees");
    c.point = vec3(p, t, "point");
    if (!(c.outlineWidthMm > 0) || c.outlineWidthMm > 20) p.fail("outline_width_mm", "'outline_width_mm' must be in (0, 20] mm");
    if (t.contains("normal") == t.contains("normals")) p.fail("normal", "give one of 'normal' or 'normals'");
    std::vector<Vec3d> raw;
    if (t.contains("normal")) {
      raw.push_back(vec3(p, t, "normal"));
    } else {
      const toml::array* a = t.get("normals")->as_array();
      if (!a || a->empty() || a->size() > 3) p.fail("normals", "'normals' must list 1 to 3 vectors [nx, ny, nz]");
      for (const auto& v : *a) {
        toml::table one;
        if (!v.is_array()) p.fail("normals", "'normals' entries must be [nx, ny, nz]");
        one.insert("normals", *v.as_array());
        raw.push_back(vec3(p, one, "normals"));
      }
    }
    for (Vec3d v : raw) {
      const double len = v.length();
      if (!(len > 1e-9) || !std::isfinite(len))
        p.fail(t.contains("normal") ? "normal" : "normals", "a clip normal must have a non-zero length");
      c.normals.push_back(v / len);
    }
    if (const toml::node* sw = t.get("swarms")) {
      const toml::array* a = sw->as_array();
      if (!a) p.fail("swarms", "'swarms' must be an array of swarm names");
      for (const auto& x : *a) {
        if (!x.is_string()) p.fail("swarms", "'swarms' entries must be swarm names");
        const std::string name = *x.value<std::string>();
        bool found = false;
        for (const auto& sp : s.swarms) found = found || sp.style.name == name;
        if (!found) p.fail("swarms", "no swarm is named \"" + name + "\"");
        c.swarms.push_back(name);
      }
    }
    s.clips.push_back(std::move(c));
  }
  if (s.clips.size() > 32) badInput(lineOf(s.file, *node) + ": at most 32 [[clip]] tables");
}

}  // namespace vf::scene_parse
