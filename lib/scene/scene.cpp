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
  p.checkAllUsed();
  if (proj != "orthographic" && proj != "perspective")
    p.fail("projection", "'projection' must be \"orthographic\" or \"perspective\", got \"" + proj + "\"");
  s.camera.perspective = proj == "perspective";
  if (!(s.camera.zoom > 0)) p.fail("zoom", "'zoom' must be positive");
  if (!(s.camera.fovDeg > 1 && s.camera.fovDeg < 170)) p.fail("fov", "'fov' must be between 1 and 170 degrees");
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

void parseSwarm(Scene& s, const toml::table& t, size_t index) {
  SwarmSpec spec;
  std::string where = "swarm " + std::to_string(index + 1);
  Params p(&t, s.file, where);
  spec.swarm.name = p.getString("name", "swarm" + std::to_string(index + 1), "label for messages and layers");
  where = "swarm \"" + spec.swarm.name + "\"";
  Params named(&t, s.file, where);
  named.getString("name", "");
  spec.swarm.colour = parseColour(named, "colour", "#000000", "ink colour");
  spec.swarm.drawOrder = int(named.getInt("order", int64_t(index), "draw order; higher draws on top"));
  spec.swarm.filterHidden = named.getBool("filter", false, "cone-splat hidden-surface removal (thesis 5.1)");
  spec.swarm.depthTest = named.getBool("depth_test", true, "draw far to near so nearer marks cover farther ones");
  named.declare("script", "array of tables", "[[swarm.script]]: the behaviours, in order");
  named.declare("visualiser", "table", "[swarm.visualiser]");
  named.checkAllUsed();
  if (spec.swarm.filterHidden)
    named.fail("filter", "hidden-surface filtering (cone splats) is not available yet; set filter = false");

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
    if (!BehaviourRegistry::instance().find(type)) makeBehaviour(type, sp, {});  // reports known names
    spec.script.push_back({type, nullptr});
  }
  const toml::node* vis = t.get("visualiser");
  if (!vis || !vis->is_table())
    named.fail("visualiser", "missing [swarm.visualiser] table with type = \"Dots\"");
  Params vp(vis->as_table(), s.file, where + " visualiser");
  spec.visualiserType = vp.getString("type", "", "visualiser name");
  if (spec.visualiserType.empty()) vp.fail("type", "missing 'type' (a visualiser name; see `volumeflies list`)");
  if (!VisualiserRegistry::instance().find(spec.visualiserType)) makeVisualiser(spec.visualiserType, vp, {});
  s.swarms.push_back(std::move(spec));
}

}  // namespace

Scene parseSceneText(const std::string& text, const std::string& name, const std::string& dir) {
  Scene s;
  s.file = name;
  s.dir = dir;
  try {
    s.root = std::make_shared<toml::table>(toml::parse(text, name));
  } catch (const toml::parse_error& e) {
    std::string d(e.description());
    badInput(name + ":" + std::to_string(e.source().begin.line) + ": " + d);
  }
  const toml::table& root = *s.root;
  Params top(&root, s.file, "scene");
  s.seed = uint64_t(top.getInt("seed", 1, "random seed for every behaviour"));
  top.declare("volume", "table", "[volume]");
  top.declare("camera", "table", "[camera]");
  top.declare("output", "table", "[output]");
  top.declare("swarm", "array of tables", "[[swarm]]");
  top.checkAllUsed();
  parseVolume(s, subTable(top, root, "volume", s.file));
  parseCamera(s, subTable(top, root, "camera", s.file));
  parseOutput(s, subTable(top, root, "output", s.file));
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

void buildScene(Scene& scene, const Volume& volume) {
  BuildContext ctx{&volume};
  const auto& swarms = *(*scene.root)["swarm"].as_array();
  for (size_t i = 0; i < scene.swarms.size(); ++i) {
    auto& spec = scene.swarms[i];
    const toml::table& t = *swarms[i].as_table();
    std::string where = "swarm \"" + spec.swarm.name + "\"";
    const auto& script = *t["script"].as_array();
    for (size_t k = 0; k < spec.script.size(); ++k) {
      Params sp(script[k].as_table(), scene.file,
                where + " script step " + std::to_string(k + 1) + " (" + spec.script[k].type + ")");
      sp.getString("type", "");
      spec.script[k].behaviour = makeBehaviour(spec.script[k].type, sp, ctx);
    }
    Params vp(t["visualiser"].as_table(), scene.file, where + " visualiser (" + spec.visualiserType + ")");
    vp.getString("type", "");
    spec.visualiser = makeVisualiser(spec.visualiserType, vp, ctx);
  }
}

}  // namespace vf
