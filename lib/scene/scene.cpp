#include "scene/scene.h"

#include <toml++/toml.h>

#include "core/error.h"
#include "core/file_io.h"
#include "volume/volume.h"

namespace vf {

namespace {

std::string lineOf(const std::string& file, const toml::node& n) {
  return n.source().begin.line ? file + ":" + std::to_string(n.source().begin.line) : file;
}

const toml::table* subTable(Params& parent, const toml::table& root, const std::string& key,
                            const std::string& file) {
  const toml::node* n = root.get(key);
  if (!n) return nullptr;
  if (!n->is_table()) badInput(lineOf(file, *n) + ": '" + key + "' must be a table ([" + key + "])");
  return n->as_table();
}

void parseVolume(Scene& s, const toml::table* t) {
  if (!t) badInput(s.file + ": missing [volume] table (give file = \"...\" or phantom = \"head\")");
  Params p(t, s.file, "[volume]");
  std::string file = p.getString("file", "", "volume file (.vdb .nrrd .nhdr .mha .mhd .vti .nii .nii.gz .desc)");
  s.volume.grid = p.getString("grid", "", "grid name inside a .vdb file");
  s.volume.phantom = p.getString("phantom", "", "synthetic volume: head, sphere, cylinder, torus");
  s.volume.phantomSize = int(p.getInt("size", 128, "phantom resolution (voxels per side)"));
  s.volume.location = p.location(t && t->contains("file") ? "file" : "phantom");
  p.checkAllUsed();
  if (file.empty() == s.volume.phantom.empty())
    p.fail(file.empty() ? "" : "phantom", "give exactly one of 'file' or 'phantom'");
  if (!file.empty()) s.volume.file = resolveRelative(s.dir, file);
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
  p.checkAllUsed();
  if (proj != "orthographic" && proj != "perspective")
    p.fail("projection", "'projection' must be \"orthographic\" or \"perspective\", got \"" + proj + "\"");
  s.camera.perspective = proj == "perspective";
  if (!(s.camera.zoom > 0)) p.fail("zoom", "'zoom' must be positive");
  if (!(s.camera.fovDeg > 1 && s.camera.fovDeg < 170)) p.fail("fov", "'fov' must be between 1 and 170 degrees");
  if (s.camera.distance < 0) p.fail("distance", "'distance' must not be negative");
  if (s.camera.elevationDeg < -90 || s.camera.elevationDeg > 90)
    p.fail("elevation", "'elevation' must be between -90 and 90 degrees");
}

Colour parseColour(Params& p, const std::string& key, const std::string& def, const std::string& help) {
  std::string text = p.getString(key, def, help);
  Colour c;
  if (!Colour::parse(text, c))
    p.fail(key, "'" + key + "' must be \"#rrggbb\", \"#rrggbbaa\" or a colour name, got \"" + text + "\"");
  return c;
}

void parseOutput(Scene& s, const toml::table* t) {
  if (!t) badInput(s.file + ": missing [output] table (files = [\"picture.svg\", ...])");
  Params p(t, s.file, "[output]");
  s.output.widthMm = p.getDouble("width_mm", 150.0, "page width in millimetres");
  s.output.heightMm = p.getDouble("height_mm", 150.0, "page height in millimetres");
  s.output.dpi = p.getDouble("dpi", 200.0, "PNG resolution in pixels per inch");
  s.output.background = parseColour(p, "background", "#ffffff", "page colour");
  p.declare("files", "array of strings", "output files; .svg, .pdf or .png each");
  const toml::node* files = t->get("files");
  if (!files || !files->is_array() || files->as_array()->empty())
    p.fail("files", "'files' must be a non-empty array of file names, e.g. [\"out.svg\", \"out.png\"]");
  for (const auto& f : *files->as_array()) {
    if (!f.is_string()) p.fail("files", "every entry of 'files' must be a string");
    std::string name = *f.value<std::string>();
    auto dot = name.find_last_of('.');
    std::string ext = dot == std::string::npos ? "" : name.substr(dot);
    if (ext != ".svg" && ext != ".pdf" && ext != ".png")
      p.fail("files", "output '" + name + "' must end in .svg, .pdf or .png");
    s.output.files.push_back(name);
  }
  p.checkAllUsed();
  for (double v : {s.output.widthMm, s.output.heightMm})
    if (!(v >= 10 && v <= 2000)) p.fail("width_mm", "page size must be between 10 and 2000 mm");
  if (!(s.output.dpi >= 10 && s.output.dpi <= 2400)) p.fail("dpi", "'dpi' must be between 10 and 2400");
}

void parseFilter(SwarmSpec& spec, const toml::table& swarm, const std::string& file, const std::string& where) {
  const toml::node* n = swarm.get("visibility");
  if (n && !n->is_table()) badInput(lineOf(file, *n) + ": " + where + ": 'visibility' must be a table ([swarm.visibility])");
  Params p(n ? n->as_table() : nullptr, file, where + " visibility");
  FilterSettings& f = spec.filter;
  f.radius = p.getDouble("radius", kDefaultConeRadius, "cone radius r in particle spacings (eqs 5.1-5.4)");
  f.length = p.getDouble("length", kDefaultConeLength, "cone length l in particle spacings");
  f.slack = p.getDouble("slack", kDefaultDepthSlack, "depth slack in particle spacings: a fly this close behind its apex pixel's nearest cone is seen too (0 = pure ID scan)");
  f.triangles = int(p.getInt("triangles", 8, "triangles per cone fan"));
  f.layers = int(p.getInt("layers", 1, "peeling passes: 2 or more also labels the surfaces behind the first"));
  p.checkAllUsed();
  if (!(f.radius > 0)) p.fail("radius", "'radius' must be positive");
  if (!(f.length >= 0)) p.fail("length", "'length' must not be negative");
  if (!(f.slack >= 0)) p.fail("slack", "'slack' must not be negative");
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
  spec.style.colour = parseColour(named, "colour", "#000000", "ink colour");
  spec.style.drawOrder = int(named.getInt("order", int64_t(index), "draw order; higher draws on top"));
  spec.filter.enabled = named.getBool("filter", false, "cone-splat hidden-surface removal (thesis 5.1)");
  spec.style.depthTest = named.getBool("depth_test", true, "draw far to near so nearer marks cover farther ones");
  named.declare("visibility", "table", "[swarm.visibility]: the filter's cone radius, length, triangles, layers");
  named.declare("script", "array of tables", "[[swarm.script]]: the behaviours, in order");
  named.declare("visualiser", "table", "[swarm.visualiser]");
  named.checkAllUsed();
  parseFilter(spec, t, s.file, where);

  const toml::node* script = t.get("script");
  if (!script || !script->is_array_of_tables() || script->as_array()->empty())
    named.fail("script", "missing 'script': add [[swarm.script]] tables, e.g. type = \"InitIsoBruteforce\"");
  size_t n = 0;
  for (const auto& step : *script->as_array()) {
    ++n;
    const toml::table& st = *step.as_table();
    Params sp(&st, s.file, where + " script step " + std::to_string(n));
    std::string type = sp.getString("type", "", "behaviour name");
    if (type.empty()) sp.fail("type", "missing 'type' (a behaviour name; see `volumeflies list`)");
    Params bp(&st, s.file, where + " script step " + std::to_string(n) + " (" + type + ")");
    bp.getString("type", "");
    spec.script.push_back({type, makeBehaviour(type, bp)});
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
  s.swarms.push_back(std::move(spec));
}

void parseVisibility(Scene& s, const toml::table* t) {
  Params p(t, s.file, "[visibility]");
  s.visibility.resolution = int(p.getInt("resolution", 0, "ID-buffer pixels along the page's longer side; 0 = oversample x the PNG's"));
  s.visibility.oversample = p.getDouble("oversample", s.visibility.oversample, "auto resolution as a multiple of the PNG's pixels");
  p.checkAllUsed();
  if (s.visibility.resolution != 0 && (s.visibility.resolution < 16 || s.visibility.resolution > 16384))
    p.fail("resolution", "'resolution' must be 0 (auto) or 16..16384 pixels");
  if (!(s.visibility.oversample >= 0.05 && s.visibility.oversample <= 8))
    p.fail("oversample", "'oversample' must be between 0.05 and 8");
}

}  // namespace

Scene parseSceneText(const std::string& text, const std::string& name, const std::string& dir) {
  Scene s;
  toml::table root;
  s.file = name;
  s.dir = dir;
  try {
    root = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    std::string d(e.description());
    badInput(name + ":" + std::to_string(e.source().begin.line) + ": " + d);
  }
  Params top(&root, s.file, "scene");
  s.seed = uint64_t(top.getInt("seed", 1, "random seed for every behaviour"));
  top.declare("volume", "table", "[volume]");
  top.declare("camera", "table", "[camera]");
  top.declare("output", "table", "[output]");
  top.declare("visibility", "table", "[visibility]: the ID buffer of hidden-surface removal");
  top.declare("swarm", "array of tables", "[[swarm]]");
  top.checkAllUsed();
  parseVolume(s, subTable(top, root, "volume", s.file));
  parseCamera(s, subTable(top, root, "camera", s.file));
  parseOutput(s, subTable(top, root, "output", s.file));
  parseVisibility(s, subTable(top, root, "visibility", s.file));
  const toml::node* swarms = root.get("swarm");
  if (!swarms || !swarms->is_array_of_tables() || swarms->as_array()->empty())
    badInput(s.file + ": no swarms: add at least one [[swarm]] table");
  size_t i = 0;
  for (const auto& t : *swarms->as_array()) parseSwarm(s, *t.as_table(), i++);
  return s;
}

Scene parseSceneFile(const std::string& path) {
  return parseSceneText(readFileText(path), path, directoryOf(path));
}

void prepareScene(Scene& scene, const Volume& volume) {
  for (auto& spec : scene.swarms) {
    for (auto& step : spec.script) step.behaviour->prepare(volume);
    spec.visualiser->prepare(volume);
  }
}

Page OutputSpec::page() const {
  const double mm = 72.0 / 25.4;
  return Page{widthMm * mm, heightMm * mm, dpi, background};
}

}  // namespace vf
