// Scene files (TOML): the volume, camera, output, visibility buffer and a list
// of swarms, each with its style, its filter settings, its script (an ordered
// list of behaviours) and its visualiser. Parsing builds every plugin from its
// table, so a misspelt key fails before any volume is loaded; prepareScene
// then checks what depends on the volume (iso-values against its range).
// Every error carries the scene file and line. docs/scene-format.md is the
// reference.
#pragma once
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "behaviours/behaviour.h"
#include "core/colour.h"
#include "particles/domain.h"
#include "view/camera.h"
#include "particles/swarm.h"
#include "view/view.h"
#include "view/visibility.h"
#include "styles/annotations.h"
#include "styles/visualiser.h"
#include "volume/label_surface.h"
#include "volume/loaders/loaders.h"

namespace vf {

class Volume;

// One [[volume]] table (a lone [volume] is the volume named "main"). A
// volume is read from a file or made (a phantom), or derived from a label
// map (`from`): the indicator of the chosen labels, blurred by `smooth`.
struct VolumeSpec {
  std::string name = "main";
  std::string file;     // resolved against the scene's folder; empty for a phantom
  std::string grid;     // .vdb grid name
  std::string series;   // DICOM series (UID or 1-based index)
  bool allowOutsideData = false;  // header data files outside the header's folder
  std::string phantom;  // head, sphere, cylinder, torus
  int phantomSize = 128;
  // A volume a caller already holds in memory (the Python module's numpy
  // arrays): read instead of `file`, which then only names it in messages.
  std::shared_ptr<const VoxelData> provided;
  bool labels = false;     // kind = "labels": an integer label map
  std::string labelsFile;  // a colour table naming the labels (resolved)
  int layer = -1;          // layer of a layered .seg.nrrd; -1 = the only one
  // Derived volumes: the label map they select from, and what they select.
  std::string from;
  int fromIndex = -1;
  std::vector<std::string> select;  // label values or names as written
  double smoothVoxels = 1.0;        // σ of the blur, in voxels of the label grid
  double smoothMm = 0.0;            // σ in mm when given (wins over smoothVoxels); on a scan (not
                                    // derived, not labels): its Gaussian σ in mm, 0 = off
                                    // (volume/scan_smoothing.h)
  LabelSmoothing smoothing = LabelSmoothing::Constrained;  // volume/label_surface.h
  bool cubic = false;  // interpolation = "cubic": flies on the Catmull–Rom tricubic (Volume::surfaceSample)
  std::string location;  // file:line of the table
  bool derived() const { return !from.empty(); }
  // What the loaders get; the runner adds the session's limits.
  LoadOptions loadOptions(const ResourceLimits& limits) const { return {grid, series, allowOutsideData, limits}; }
};

struct OutputSpec {
  std::vector<std::string> files;  // as written in the scene
  double widthMm = 150, heightMm = 150, marginMm = 0, dpi = 200;
  bool marginGiven = false;       // margin_mm set in the scene (else: 5 mm with annotations, 0 without)
  Colour background{1, 1, 1, 1};  // alpha 0: transparent
  bool grey = false;              // every colour written as its luminance (output/writer.h toGrey)
  bool interleave = false;        // output/compose.h
  double minDotMm = 0.08, minLineMm = 0.05;  // the print floor (core/page.h)
  double plotterSpeedMmS = 25.0, plotMergeMm = 0.1;  // plotter files (output/plot_writer.h)
  Page page() const;
};

// [swarm.region]: where a swarm's flies may live (particles/domain.h).
struct RegionSpec {
  enum class Kind { None, Labels, Box, Sphere } kind = Kind::None;
  std::string volume;  // Labels: the label map, or a derived volume (its value >= 0.5)
  int volumeIndex = -1;
  std::vector<std::string> labels;
  Vec3d lo{0.0}, hi{0.0};  // Box, patient mm
  Vec3d centre{0.0};       // Sphere, patient mm
  double radiusMm = 0.0;
  bool inside = true;
  double marginMm = 0.0;  // grows the region (shrinks it when negative)
  std::string location;
};

// [[clip]]: removes the side its normals point to. Several normals through
// one point remove only where every one of them points (a wedge: a quarter
// cut with two).
struct ClipSpec {
  Vec3d point{0.0};
  std::vector<Vec3d> normals;         // unit, patient frame
  std::vector<std::string> swarms;    // empty: every swarm
  bool outline = false;               // draw the cut's edge
  double outlineWidthMm = 0.25;       // also the section lining's lines
  // The cut face filled with section lining (scene/clip_drawing.h).
  enum class Fill { None, Hatch };
  Fill fill = Fill::None;
  double fillSpacingMm = 1.0;         // between lines, on the page
  double fillAngleDeg = 45.0;         // on the page, counter-clockwise from horizontal
  std::string location;
  bool applies(const std::string& swarm) const;
};

struct ScriptStep {
  std::string type;
  std::string site;  // "file:line: swarm ... script step N (Type)" for messages
  std::unique_ptr<Behaviour> behaviour;
};

struct SwarmSpec {
  // A duplicate (thesis B.1 "x2") starts from a copy of another swarm's flies
  // as that swarm's script left them; -1 when the swarm makes its own.
  int copyOf = -1;
  SwarmStyle style;
  FilterSettings filter;
  Swarm swarm;  // the flies, made by the script
  std::vector<ScriptStep> script;
  std::string visualiserType;
  std::unique_ptr<Visualiser> visualiser;
  // Stroke segments a visualiser draws per fly (its 'segments' key; 1 for
  // dots), for the memory estimate made before drawing.
  int segmentsPerFly = 1;
  // No flies after the script is an error unless the scene allows it.
  bool allowEmpty = false;
  std::string site;  // "file:line: swarm \"name\"" for messages
  int volumeIndex = 0;  // the scene volume its flies live on
  RegionSpec region;
  bool colourFromLabel = false;  // colour = "label" (scene/scene_volumes.h)
  bool ownLight = false;  // [swarm.light] replaces the scene's light
  LightSettings light;
  // Its region and clips in the scene frame, once the volumes are loaded
  // (runScripts); null: everywhere.
  std::shared_ptr<const FlyDomain> domain;
  // The window box the domain lies in when it is less than the window
  // (swarmWindowBox): the behaviours' RunContext::within.
  std::optional<WindowBox> within;
};

// [animation]: the turntable `volumeflies turntable` renders (its flags
// override these).
struct AnimationSpec {
  int frames = 72;
  double degrees = 360.0;  // the sweep; frame k looks from azimuth start + k·degrees/frames
  double elevation = std::numeric_limits<double>::quiet_NaN();  // NaN: [camera] elevation
  bool png = true, svg = false, video = true;
  double fps = 24.0;
};

struct Scene {
  std::string file;  // for messages ("<default scene>" when embedded)
  std::string dir;   // folder relative paths resolve against
  uint64_t seed = 1;
  std::vector<VolumeSpec> volumes;  // the first sets the frame (volume/resample.h)
  CameraSettings camera;
  bool frameDrawing = false;  // [camera] frame = "drawing": fit what is drawn
  OutputSpec output;
  LightSettings light;
  BufferSettings visibility;
  std::vector<SwarmSpec> swarms;
  std::vector<ClipSpec> clips;
  AnnotationSettings annotations;  // [annotations]
  AnimationSpec animation;         // [animation]
  // The volume called `name`, or -1.
  int volumeIndex(const std::string& name) const;
};

// `overrides` are "KEY.PATH=VALUE" settings applied to the file's tables
// before they are read, e.g. "swarm.1.visualiser.threshold=0.8" (arrays of
// tables are indexed from 1; VALUE is TOML: 0.8, true, "A4", [0, 1, 1]).
// `limits` bound reading the file (the session's).
Scene parseSceneFile(const std::string& path, const ResourceLimits& limits,
                     const std::vector<std::string>& overrides = {});
Scene parseSceneText(const std::string& text, const std::string& name, const std::string& dir,
                     const std::vector<std::string>& overrides = {});
class SceneVolumes;
// Checks every plugin against its swarm's volume (Behaviour::prepare; with
// SwarmSpec::within set, Behaviour::prepareWithin that box).
void prepareScene(Scene& scene, const SceneVolumes& volumes, const ResourceLimits& limits);

// The embedded default scene (the phantom head), used by `volumeflies demo`.
const std::string& defaultSceneText();
// A one-swarm scene of the iso-surface `iso` (TOML value text: 300, "40%")
// of the volume "main", which it leaves for the caller to give (a file, or
// the Python module's volumes=), in style "stipple" or "contours".
std::string isoSceneText(const std::string& iso, const std::string& style);

}  // namespace vf
