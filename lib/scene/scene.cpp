#include "scene/scene.h"

#include "output/writer.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "core/error.h"
#include "core/file_io.h"
#include "scene/scene_parse.h"
#include "scene/scene_table.h"
#include "scene/scene_volumes.h"
#include "volume/volume.h"

namespace vf {

namespace scene_parse {

std::string lineOf(const std::string& file, const toml::node& n) {
  return n.source().begin.line ? file + ":" + std::to_string(n.source().begin.line) : file;
}

}  // namespace scene_parse

namespace {

using scene_parse::lineOf;

const toml::table* subTable(Params& parent, const toml::table& root, const std::string& key,
                            const std::string& file) {
  const toml::node* n = root.get(key);
  if (!n) return nullptr;
  if (!n->is_table()) badInput(lineOf(file, *n) + ": '" + key + "' must be a table ([" + key + "])");
  return n->as_table();
}

void parseCamera(Scene& s, const toml::table* t) {
  Params p(t, s.file, "[camera]");
  std::string proj = p.getString("projection", "orthographic", "orthographic or perspective");
  s.camera.azimuthDeg = p.getDouble("azimuth", 0.0, "degrees about the superior (z) axis; 0 = anterior view");
  s.camera.elevationDeg = p.getDouble("elevation", 0.0, "degrees above the axial plane");
  s.camera.zoom = p.getDouble("zoom", 1.0, "magnification; 1 frames the whole volume");
  s.camera.rollDeg = p.getDouble("roll", 0.0, "degrees the picture turns counter-clockwise about the view axis");
  s.camera.fovDeg = p.getDouble("fov", 30.0, "perspective field of view in degrees");
  s.camera.distance = p.getDouble("distance", 0.0, "perspective eye distance from the centre, window units; 0 = frame the data");
  const std::string frame = p.getString("frame", "volume", "volume: fit the first volume's bounding sphere; drawing: fit what the swarms draw (after regions and clips)");
  p.checkAllUsed();
  if (frame != "volume" && frame != "drawing") p.fail("frame", "'frame' must be \"volume\" or \"drawing\", got \"" + frame + "\"");
  s.frameDrawing = frame == "drawing";
  if (proj != "orthographic" && proj != "perspective")
    p.fail("projection", "'projection' must be \"orthographic\" or \"perspective\", got \"" + proj + "\"");
  s.camera.perspective = proj == "perspective";
  if (!(s.camera.zoom > 0)) p.fail("zoom", "'zoom' must be positive");
  if (!(s.camera.fovDeg > 1 && s.camera.fovDeg < 170)) p.fail("fov", "'fov' must be between 1 and 170 degrees");
  if (s.camera.distance < 0) p.fail("distance", "'distance' must not be negative");
  if (s.camera.elevationDeg < -90 || s.camera.elevationDeg > 90)
    p.fail("elevation", "'elevation' must be between -90 and 90 degrees");
}

void parseAnimation(Scene& s, const toml::table* t) {
  Params p(t, s.file, "[animation]");
  AnimationSpec& a = s.animation;
  a.frames = int(p.getInt("frames", 72, 1, 100000, "turntable frames"));
  a.degrees = p.getDouble("degrees", 360.0, -3600.0, 3600.0, "the sweep in degrees of azimuth, from [camera] azimuth");
  if (p.has("elevation"))
    a.elevation = p.getDouble("elevation", 0.0, -90.0, 90.0, "degrees above the axial plane (default: [camera] elevation)");
  else
    p.declare("elevation", "float", "degrees above the axial plane (default: [camera] elevation)");
  a.fps = p.getDouble("fps", 24.0, 0.1, 240.0, "frames per second of the video");
  a.png = p.getBool("png", true, "write frame_NNNN.png (the video is made from them)");
  a.svg = p.getBool("svg", false, "write frame_NNNN.svg too");
  a.video = p.getBool("video", true, "encode turntable.mp4 (H.264) with ffmpeg");
  p.checkAllUsed();
}

Colour parseColour(Params& p, const std::string& key, const std::string& def, const std::string& help) {
  std::string text = p.getString(key, def, help);
  Colour c;
  if (!Colour::parse(text, c))
    p.fail(key, "'" + key + "' must be \"#rrggbb\", \"#rrggbbaa\" or a colour name (" + Colour::names() + "), got \"" + text + "\"");
  return c;
}

struct PagePreset { const char* name; double w, h; };
constexpr PagePreset kPages[] = {{"A3", 297, 420}, {"A4", 210, 297}, {"A5", 148, 210}, {"A6", 105, 148},
                                 {"letter", 215.9, 279.4}, {"legal", 215.9, 355.6}};

void parseOutput(Scene& s, const toml::table* t) {
  if (!t) badInput(s.file + ": missing [output] table (files = [\"picture.svg\", ...])");
  Params p(t, s.file, "[output]");
  const std::string page = p.getString("page", "custom", "A3, A4, A5, A6, letter, legal, or custom (width_mm x height_mm)");
  const std::string orient = p.getString("orientation", "portrait", "portrait or landscape (page presets)");
  const bool sized = t->contains("width_mm") || t->contains("height_mm");
  s.output.widthMm = p.getDouble("width_mm", 150.0, "page width in millimetres (custom page)");
  s.output.heightMm = p.getDouble("height_mm", 150.0, "page height in millimetres (custom page)");
  s.output.marginGiven = p.has("margin_mm");
  s.output.marginMm = p.getDouble("margin_mm", 0.0, "empty border on every side, mm; the view is fitted inside it (default: 5 with annotations, 0 without)");
  s.output.dpi = p.getDouble("dpi", 200.0, "PNG resolution in pixels per inch");
  s.output.minDotMm = p.getDouble("min_dot_mm", 0.08, "print floor: no dot is drawn smaller across than this (0.08 mm: what a 1200 dpi press holds); stipples keep their tone with fewer dots of this size; 0 = none");
  s.output.minLineMm = p.getDouble("min_line_mm", 0.05, "print floor: no line is drawn thinner than this; 0 = none");
  const std::string bg = p.getString("background", "#ffffff", "page colour, or \"transparent\"");
  s.output.grey = p.getBool("grey", false, "true: every colour (marks, text, background) written as its Rec. 709 luminance, grey inks only");
  s.output.interleave = p.getBool("interleave", false, "false = one layer per swarm, in swarm order, each sorted far to near (the thesis); true = depth-tested swarms interleave by depth where their marks overlap (exact occlusion between swarms, but a swarm's marks split over many layers)");
  const bool plotter = p.getBool("plotter", false, "also write a pen plotter's file: the first file's name with .plot.svg (docs/plotter.md)");
  s.output.plotterSpeedMmS = p.getDouble("plotter_speed_mm_s", 25.0, "pen-down speed for the plot time estimate, mm/s");
  s.output.plotMergeMm = p.getDouble("plot_merge_mm", 0.1, "plotter files: polylines whose ends are this close (mm) are joined");
  p.declare("files", "array of strings", "output files; .svg, .pdf or .png each (.plot.svg: a pen plotter's file), or .ply for the flies");
  const toml::node* files = t->get("files");
  if (!files || !files->is_array() || files->as_array()->empty())
    p.fail("files", "'files' must be a non-empty array of file names, e.g. [\"out.svg\", \"out.png\"]");
  for (const auto& f : *files->as_array()) {
    if (!f.is_string()) p.fail("files", "every entry of 'files' must be a string");
    std::string name = *f.value<std::string>();
    auto dot = name.find_last_of('.');
    std::string ext = dot == std::string::npos ? "" : name.substr(dot);
    if (ext != ".svg" && ext != ".pdf" && ext != ".png" && ext != ".ply")
      p.fail("files", "output '" + name + "' must end in .svg, .pdf or .png (a drawing) or .ply (the flies)");
    s.output.files.push_back(name);
  }
  if (!(s.output.plotterSpeedMmS > 0 && s.output.plotterSpeedMmS <= 10000))
    p.fail("plotter_speed_mm_s", "'plotter_speed_mm_s' must be in (0, 10000] mm/s");
  if (!(s.output.plotMergeMm >= 0 && s.output.plotMergeMm <= 10)) p.fail("plot_merge_mm", "'plot_merge_mm' must be in 0..10 mm");
  if (plotter) {
    std::string first;
    for (const auto& f : s.output.files)
      if (isPlotterFile(f)) first = "";  // one is listed already
      else if (first.empty() && isDrawingFormat(f)) first = f;
    bool listed = false;
    for (const auto& f : s.output.files) listed = listed || isPlotterFile(f);
    if (!listed) {
      if (first.empty()) p.fail("plotter", "'plotter = true' needs a drawing in 'files' to name the plot after");
      s.output.files.push_back(first.substr(0, first.find_last_of('.')) + ".plot.svg");
    }
  }
  p.checkAllUsed();
  if (bg == "transparent" || bg == "none") {
    s.output.background = {1, 1, 1, 0};
  } else if (!Colour::parse(bg, s.output.background)) {
    p.fail("background", "'background' must be \"#rrggbb\", \"#rrggbbaa\", a colour name (" + Colour::names() + ") or \"transparent\", got \"" + bg + "\"");
  }
  if (orient != "portrait" && orient != "landscape")
    p.fail("orientation", "'orientation' must be \"portrait\" or \"landscape\", got \"" + orient + "\"");
  if (page != "custom") {
    const PagePreset* found = nullptr;
    for (const auto& pp : kPages)
      if (page == pp.name) found = &pp;
    if (!found) p.fail("page", "unknown page '" + page + "' (known: A3, A4, A5, A6, letter, legal, custom)");
    if (sized) p.fail("page", "give either 'page' or 'width_mm'/'height_mm', not both");
    s.output.widthMm = found->w;
    s.output.heightMm = found->h;
    if (orient == "landscape") std::swap(s.output.widthMm, s.output.heightMm);
  } else if (p.has("orientation")) {
    p.fail("orientation", "'orientation' applies to page presets; swap width_mm and height_mm instead");
  }
  for (double v : {s.output.widthMm, s.output.heightMm})
    if (!(v >= 10 && v <= 2000)) p.fail("width_mm", "page size must be between 10 and 2000 mm");
  const double smaller = std::min(s.output.widthMm, s.output.heightMm);
  if (!(s.output.marginMm >= 0 && s.output.marginMm * 2 <= smaller - 5))
    p.fail("margin_mm", "'margin_mm' must be at least 0 and leave 5 mm of page inside the margins");
  if (!(s.output.dpi >= 10 && s.output.dpi <= 2400)) p.fail("dpi", "'dpi' must be between 10 and 2400");
  if (!(s.output.minDotMm >= 0 && s.output.minDotMm <= 5)) p.fail("min_dot_mm", "'min_dot_mm' must be in 0..5 mm");
  if (!(s.output.minLineMm >= 0 && s.output.minLineMm <= 5)) p.fail("min_line_mm", "'min_line_mm' must be in 0..5 mm");
}

}  // namespace

// [light]: where the light of every view comes from (docs/scene-format.md);
// [swarm.light] the same for one swarm.
void scene_parse::parseLightTable(const std::string& file, const std::string& where, const toml::table* t,
                                  LightSettings& l) {
  Params p(t, file, where);
  p.declare("directions", "array", "[x, y, z] or a list of them, each pointing towards a light; absent = one light at the eye");
  p.declare("weights", "array of numbers", "per direction; default equal, summing to 1");
  const std::string space = p.getString("space", "camera", "camera: x right, y up, z towards the viewer; world: patient axes (x left, y posterior, z superior)");
  const std::string sided = p.getString("sided", "one", "one: L = max(n.l, 0); two: L = |n.l|");
  p.checkAllUsed();
  if (space != "camera" && space != "world") p.fail("space", "'space' must be \"camera\" or \"world\", got \"" + space + "\"");
  if (sided != "one" && sided != "two") p.fail("sided", "'sided' must be \"one\" or \"two\", got \"" + sided + "\"");
  l.inCamera = space == "camera";
  l.twoSided = sided == "two";
  if (!t) return;
  auto vec = [&](const toml::node& n) {
    const toml::array* a = n.as_array();
    if (!a || a->size() != 3) p.fail("directions", "'directions' must be [x, y, z] or a list of [x, y, z]");
    Vec3d v;
    for (int k = 0; k < 3; ++k) {
      if (!(*a)[k].is_number()) p.fail("directions", "'directions' entries must be numbers");
      v[k] = *(*a)[k].value<double>();
    }
    if (!std::isfinite(v.length()) || v.length() < 1e-9)
      p.fail("directions", "a light direction must be a non-zero finite vector");
    return v / v.length();
  };
  if (const toml::node* d = t->get("directions")) {
    const toml::array* a = d->as_array();
    if (!a || a->empty()) p.fail("directions", "'directions' must be [x, y, z] or a list of [x, y, z]");
    if ((*a)[0].is_number()) l.directions.push_back(vec(*d));
    else for (const auto& e : *a) l.directions.push_back(vec(e));
    if (l.directions.size() > 16) p.fail("directions", "at most 16 light directions");
  }
  if (const toml::node* w = t->get("weights")) {
    const toml::array* a = w->as_array();
    if (!a || a->size() != l.directions.size())
      p.fail("weights", "'weights' must list one number per light direction");
    for (const auto& e : *a) {
      if (!e.is_number() || !(*e.value<double>() >= 0) || !(*e.value<double>() <= 16))
        p.fail("weights", "'weights' must be numbers in 0..16");
      l.weights.push_back(*e.value<double>());
    }
  }
}

namespace {

void parseFilter(SwarmSpec& spec, const toml::table& swarm, const std::string& file, const std::string& where) {
  const toml::node* n = swarm.get("visibility");
  if (n && !n->is_table()) badInput(lineOf(file, *n) + ": " + where + ": 'visibility' must be a table ([swarm.visibility])");
  Params p(n ? n->as_table() : nullptr, file, where + " visibility");
  FilterSettings& f = spec.filter;
  f.radius = p.getDouble("radius", kDefaultConeRadius, "cone radius r in particle spacings (eqs 5.1-5.4)");
  f.length = p.getDouble("length", kDefaultConeLength, "cone length l in particle spacings");
  f.slack = p.getDouble("slack", kDefaultDepthSlack, "depth slack in particle spacings: a fly this close behind its apex pixel's nearest cone is seen too (0 = pure ID scan)");
  f.nearField = p.getDouble("near_field", kDefaultNearFieldVoxels, "near-field check in voxels: flies the cones show are walked this far towards the eye through the trilinear surfaces, at least (slack + length) spacings (inf = to where the line of sight leaves the data; 0 = cones alone, the thesis's method)");
  f.triangles = int(p.getInt("triangles", 8, 3, 64, "triangles per cone fan"));
  f.layers = int(p.getInt("layers", 1, 1, 254, "peeling passes: 2 or more also labels the surfaces behind the first"));
  f.group = p.getString("group", "", "filtering swarms of one group hide each other, not those of other groups; \"\" = the common group");
  const std::string cones = p.getString("cones", "auto", "\"auto\": cones are splatted only where they decide something the line-of-sight walk does not (peeling, line styles, a bounded near field, a swarm without an iso-value); \"always\": also as the walk's pre-selection");
  p.checkAllUsed();
  if (cones == "auto") f.cones = FilterSettings::Cones::Auto;
  else if (cones == "always") f.cones = FilterSettings::Cones::Always;
  else p.fail("cones", "'cones' must be \"auto\" or \"always\", got \"" + cones + "\"");
  if (!(f.radius > 0)) p.fail("radius", "'radius' must be positive");
  if (!(f.length >= 0)) p.fail("length", "'length' must not be negative");
  if (!(f.slack >= 0)) p.fail("slack", "'slack' must not be negative");
  if (!(f.nearField >= 0)) p.fail("near_field", "'near_field' must be a non-negative number of voxels, or inf (the whole line of sight)");
  if (f.triangles < 3 || f.triangles > 64) p.fail("triangles", "'triangles' must be 3..64");
  if (f.layers < 1 || f.layers > 254) p.fail("layers", "'layers' must be 1..254");
}

void parseSwarm(Scene& s, const toml::table& t, size_t index) {
  SwarmSpec spec;
  std::string where = "swarm " + std::to_string(index + 1);
  Params p(&t, s.file, where);
  spec.style.name = p.getString("name", "swarm" + std::to_string(index + 1), "label for messages and layers");
  spec.swarm.name = spec.style.name;
  where = "swarm \"" + spec.style.name + "\"";
  Params named(&t, s.file, where);
  named.getString("name", "");
  if (const toml::node* c = t.get("colour"); c && c->value<std::string>() == std::string("label")) {
    named.getString("colour", "", "");
    spec.colourFromLabel = true;
  } else {
    spec.style.colour = parseColour(named, "colour", "#000000", "ink colour: \"#rrggbb\", a name, or \"label\" (the colour of the label it shows)");
  }
  spec.style.drawOrder = int(named.getInt("order", int64_t(index), "draw order; higher draws on top"));
  spec.filter.enabled = named.getBool("filter", false, "cone-splat hidden-surface removal (thesis 5.1)");
  const std::string copyOf = named.getString("copy_of", "", "start from a copy of the named earlier swarm's flies (thesis B.1 \"x2\")");
  spec.style.depthTest = named.getBool("depth_test", true, "draw far to near so nearer marks cover farther ones");
  const std::string volumeName = named.getString("volume", "", "the volume its flies live on (a [[volume]] name); default the first");
  spec.allowEmpty = named.getBool("allow_empty", false, "no flies after the script is fine (otherwise an error naming the iso-value and data range)");
  spec.site = named.site("name");
  named.declare("visibility", "table", "[swarm.visibility]: the filter's cone radius, length, triangles, layers");
  named.declare("script", "array of tables", "[[swarm.script]]: the behaviours, in order");
  named.declare("visualiser", "table", "[swarm.visualiser]");
  named.declare("region", "table", "[swarm.region]: where its flies may live (labels, box, sphere)");
  named.declare("light", "table", "[swarm.light]: its own light, the keys of [light]");
  named.checkAllUsed();
  parseFilter(spec, t, s.file, where);
  scene_parse::parseSwarmAnatomy(s, spec, t, volumeName, where, named);
  if (!copyOf.empty()) {
    for (size_t k = 0; k < s.swarms.size(); ++k)
      if (s.swarms[k].style.name == copyOf) spec.copyOf = int(k);
    if (spec.copyOf < 0)
      named.fail("copy_of", "'copy_of' names no earlier swarm: \"" + copyOf + "\" (a copy must come after its source)");
    // A copy's flies lie on its source's surface, so it lives on its source's
    // volume unless it names one: defaulting to the first volume, a copy of
    // a swarm on a derived label surface traced and reprojected its contours
    // on the scan's field at the label surface's iso-value (0.5 normalised),
    // a surface its flies are nowhere near, and drew nothing.
    const SwarmSpec& src = s.swarms[size_t(spec.copyOf)];
    if (volumeName.empty()) {
      spec.volumeIndex = src.volumeIndex;
    } else if (spec.volumeIndex != src.volumeIndex && !t.contains("script")) {
      named.fail("volume", "a copy without a script draws its source's flies, which live on volume \"" +
                               s.volumes.at(size_t(src.volumeIndex)).name + "\", not \"" + volumeName +
                               "\": drop 'volume' (a copy lives on its source's volume) or give it a script");
    }
  }
  for (const auto& other : s.swarms)
    if (other.style.name == spec.style.name)
      named.fail("name", "two swarms are named \"" + spec.style.name + "\": names must be unique (layers, copy_of)");

  const toml::node* script = t.get("script");
  if (script && !script->is_array_of_tables())
    named.fail("script", "'script' must be [[swarm.script]] tables");
  if (spec.copyOf < 0 && (!script || script->as_array()->empty()))
    named.fail("script", "missing 'script': add [[swarm.script]] tables, e.g. type = \"InitIsoBruteforce\" (or copy_of = \"another swarm\")");
  size_t n = 0;
  if (script) for (const auto& step : *script->as_array()) {
    ++n;
    const toml::table& st = *step.as_table();
    Params sp(&st, s.file, where + " script step " + std::to_string(n));
    std::string type = sp.getString("type", "", "behaviour name");
    if (type.empty()) sp.fail("type", "missing 'type' (a behaviour name; see `volumeflies list`)");
    Params bp(&st, s.file, where + " script step " + std::to_string(n) + " (" + type + ")");
    bp.getString("type", "");
    spec.script.push_back({type, bp.site("type"), makeBehaviour(type, bp)});
  }
  const toml::node* vis = t.get("visualiser");
  if (!vis || !vis->is_table())
    named.fail("visualiser", "missing [swarm.visualiser] table with type = \"Dots\"");
  Params vp(vis->as_table(), s.file, where + " visualiser");
  spec.visualiserType = vp.getString("type", "", "visualiser name");
  if (spec.visualiserType.empty()) vp.fail("type", "missing 'type' (a visualiser name; see `volumeflies list`)");
  Params tp(vis->as_table(), s.file, where + " visualiser (" + spec.visualiserType + ")");
  tp.getString("type", "");
  spec.visualiser = makeVisualiser(spec.visualiserType, tp);
  // Strokes cost their segments; the visualiser's own table says how many.
  for (const auto& q : visualiserRegistry().parameters(spec.visualiserType))
    if (q.key == "segments") {
      const toml::node* seg = vis->as_table()->get("segments");
      spec.segmentsPerFly = int(seg && seg->is_integer() ? *seg->value<int64_t>() : std::atoll(q.defaultValue.c_str()));
    }
  s.swarms.push_back(std::move(spec));
}

// Every per-fly field a step or visualiser reads must be filled by a step
// before it (or the swarm copied): checked here, before any volume loads,
// with the message a run would give later (Swarm::require).
void checkScriptFields(const Scene& s) {
  std::vector<std::vector<std::string>> finalFields(s.swarms.size());
  for (size_t i = 0; i < s.swarms.size(); ++i) {
    const SwarmSpec& spec = s.swarms[i];
    std::vector<std::string> have;
    if (spec.copyOf >= 0) have = finalFields[size_t(spec.copyOf)];
    auto need = [&](const FieldNeed& n, const std::string& site) {
      if (std::find(have.begin(), have.end(), n.field) != have.end()) return;
      const std::string by = Swarm::filledBy(n.field);
      badInput(site + ": " + n.neededBy + " needs " + n.field + ", which " + by + " fills: add a " + by +
               " step before it in the swarm's script" +
               (n.field == "link" ? " (or link again after a step that removes flies)" : ""));
    };
    for (const auto& step : spec.script) {
      for (const FieldNeed& n : step.behaviour->needs()) need(n, step.site);
      for (const std::string& f : step.behaviour->fills())
        if (std::find(have.begin(), have.end(), f) == have.end()) have.push_back(f);
      if (step.behaviour->removesFlies()) have.erase(std::remove(have.begin(), have.end(), "link"), have.end());
    }
    for (const FieldNeed& n : spec.visualiser->needs()) need(n, spec.site + " visualiser (" + spec.visualiserType + ")");
    finalFields[i] = have;
  }
}

void parseVisibility(Scene& s, const toml::table* t) {
  Params p(t, s.file, "[visibility]");
  s.visibility.resolution = int(p.getInt("resolution", 0, 0, 16384, "ID-buffer pixels along the page's longer side; 0 = oversample x the PNG's"));
  s.visibility.oversample = p.getDouble("oversample", s.visibility.oversample, "auto resolution as a multiple of the PNG's pixels");
  p.checkAllUsed();
  if (s.visibility.resolution != 0 && (s.visibility.resolution < 16 || s.visibility.resolution > 16384))
    p.fail("resolution", "'resolution' must be 0 (auto) or 16..16384 pixels");
  if (!(s.visibility.oversample >= 0.05 && s.visibility.oversample <= 8))
    p.fail("oversample", "'oversample' must be between 0.05 and 8");
}

// toml++ stops at the '%' of an unquoted percentage (iso = 46.67%) with a
// message about decimal digits; say what was meant.
std::string percentHint(const std::string& description) {
  if (description.find("'%'") == std::string::npos) return "";
  return " (a percentage is a string: quote it, e.g. iso = \"46.67%\")";
}

// One "a.b.2.c=VALUE" override, in place. Intermediate tables are created
// as needed; an index must name an existing entry of an array of tables.
void applyOverride(toml::table& root, const std::string& text, const std::string& file) {
  const auto fail = [&](const std::string& why) { badInput(file + ": --set " + text + ": " + why); };
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) fail("expected KEY.PATH=VALUE");
  std::vector<std::string> path;
  for (size_t at = 0; at <= eq;) {
    size_t dot = text.find('.', at);
    if (dot == std::string::npos || dot > eq) dot = eq;
    path.push_back(text.substr(at, dot - at));
    if (path.back().empty()) fail("empty key in the path");
    at = dot + 1;
  }
  toml::table value;
  try {
    value = toml::parse(std::string_view("v = " + text.substr(eq + 1)), std::string_view("--set"));
  } catch (const toml::parse_error& e) {
    const std::string d(e.description());
    fail("the value is not TOML (" + d + ")" + (percentHint(d).empty() ? "; strings need quotes: key='\"A4\"'" : percentHint(d)));
  }
  toml::table* t = &root;
  for (size_t k = 0; k + 1 < path.size(); ++k) {
    toml::node* n = t->get(path[k]);
    if (n && n->is_array_of_tables()) {
      toml::array& a = *n->as_array();
      const std::string& idx = path.at(++k);
      char* end = nullptr;
      const long i = std::strtol(idx.c_str(), &end, 10);
      if (*end || i < 1 || size_t(i) > a.size())
        fail("'" + path[k - 1] + "' has " + std::to_string(a.size()) + " entries; '" + idx + "' is not 1.." + std::to_string(a.size()));
      if (k + 1 == path.size()) fail("the path ends at an entry of '" + path[k - 1] + "', not a key");
      t = a[size_t(i - 1)].as_table();
      continue;
    }
    if (!n) n = t->insert(path[k], toml::table{}).first->second.as_table();
    if (!n->is_table()) fail("'" + path[k] + "' is not a table");
    t = n->as_table();
  }
  t->insert_or_assign(path.back(), *value.get("v"));
}

}  // namespace

toml::table sceneTable(const std::string& text, const std::string& name, const std::vector<std::string>& overrides) {
  toml::table root;
  try {
    root = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    std::string d(e.description());
    badInput(name + ":" + std::to_string(e.source().begin.line) + ": " + d + percentHint(d));
  }
  for (const auto& o : overrides) applyOverride(root, o, name);
  return root;
}

Scene parseSceneText(const std::string& text, const std::string& name, const std::string& dir,
                     const std::vector<std::string>& overrides) {
  return parseSceneTable(sceneTable(text, name, overrides), name, dir);
}

Scene parseSceneTable(const toml::table& root, const std::string& name, const std::string& dir) {
  Scene s;
  s.file = name;
  s.dir = dir;
  Params top(&root, s.file, "scene");
  s.seed = uint64_t(top.getInt("seed", 1, 0, INT64_MAX, "random seed for every behaviour"));
  top.declare("volume", "table or array of tables", "[volume], or [[volume]] tables each with a name");
  top.declare("clip", "array of tables", "[[clip]]: cutaway planes");
  top.declare("camera", "table", "[camera]");
  top.declare("output", "table", "[output]");
  top.declare("light", "table", "[light]: where the light comes from");
  top.declare("visibility", "table", "[visibility]: the ID buffer of hidden-surface removal");
  top.declare("swarm", "array of tables", "[[swarm]]");
  top.declare("annotations", "table", "[annotations]: scale bar, legend, labels");
  top.declare("animation", "table", "[animation]: the turntable (volumeflies turntable)");
  top.checkAllUsed();
  scene_parse::parseVolumes(s, root.get("volume"));
  parseCamera(s, subTable(top, root, "camera", s.file));
  parseOutput(s, subTable(top, root, "output", s.file));
  scene_parse::parseLightTable(s.file, "[light]", subTable(top, root, "light", s.file), s.light);
  parseVisibility(s, subTable(top, root, "visibility", s.file));
  const toml::node* swarms = root.get("swarm");
  if (!swarms || !swarms->is_array_of_tables() || swarms->as_array()->empty())
    badInput(s.file + ": no swarms: add at least one [[swarm]] table");
  size_t i = 0;
  for (const auto& t : *swarms->as_array()) parseSwarm(s, *t.as_table(), i++);
  scene_parse::parseClips(s, root.get("clip"));
  scene_parse::parseAnnotations(s, root.get("annotations"));
  // Annotations (scale bar, legend, labels) get a 5 mm margin unless the
  // scene sets one: the drawing bleeds to the trim only when asked. A page
  // too small for it gets what still leaves 5 mm inside (the rule above).
  if (!s.output.marginGiven && s.annotations.any())
    s.output.marginMm = std::min(5.0, 0.5 * (std::min(s.output.widthMm, s.output.heightMm) - 5.0));
  parseAnimation(s, subTable(top, root, "animation", s.file));
  checkScriptFields(s);
  return s;
}

Scene parseSceneFile(const std::string& path, const ResourceLimits& limits, const std::vector<std::string>& overrides) {
  return parseSceneText(readFileText(path, limits), path, directoryOf(path), overrides);
}

void prepareScene(Scene& scene, const SceneVolumes& volumes, const ResourceLimits& limits) {
  for (auto& spec : scene.swarms) {
    const Volume& volume = volumes.of(spec);
    for (auto& step : spec.script) {
      if (spec.within) step.behaviour->prepareWithin(volume, limits, *spec.within);
      else step.behaviour->prepare(volume, limits);
    }
    spec.visualiser->prepare(volume);
  }
}

int Scene::volumeIndex(const std::string& name) const {
  for (size_t i = 0; i < volumes.size(); ++i)
    if (volumes[i].name == name) return int(i);
  return -1;
}

bool ClipSpec::applies(const std::string& swarm) const {
  if (swarms.empty()) return true;
  for (const auto& s : swarms)
    if (s == swarm) return true;
  return false;
}

Page OutputSpec::page() const {
  const double mm = 72.0 / 25.4;
  Page p{widthMm * mm, heightMm * mm, marginMm * mm, dpi, background};
  p.minDot = minDotMm * mm;
  p.minLine = minLineMm * mm;
  return p;
}

}  // namespace vf
