#include "scene/empty_drawing.h"

#include <cmath>
#include <sstream>

#include "styles/visualiser.h"

namespace vf {

std::string fewMarksWarning(const SwarmInView& in, const Visualiser& v, const std::string& type, const MarkList& marks) {
  const Swarm& s = in.swarm;
  if (s.size() == 0 || !v.drawsMarks()) return "";
  const Camera& cam = in.view.camera;
  size_t seen = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    if (in.filtered()) seen += in.visible(i);
    else seen += Vec3d(s.normal[i]).dot(cam.toEye(Vec3d(s.position[i]))) > 0.0;
  }
  const double spacing = in.pageSpacing() > 0 ? in.pageSpacing() : 1.0;
  double marked = 0;
  for (const Mark& m : marks.marks) {
    if (m.kind != Mark::Kind::Stroke) {
      marked += 1;
      continue;
    }
    double len = 0;
    for (uint32_t k = 1; k < m.count; ++k) {
      const PagePoint a = marks.point(m, k - 1), b = marks.point(m, k);
      len += std::hypot(double(b[0] - a[0]), double(b[1] - a[1]));
    }
    marked += len / spacing;
  }
  const bool outlines = v.drawsOutlines();
  const double expected = outlines ? 2.0 * std::sqrt(M_PI * double(seen)) : double(seen);
  std::ostringstream w;
  w << "swarm \"" << in.style.name << "\": " << type << " drew ";
  if (seen == 0) {
    w << "no mark: none of its " << s.size() << " flies is seen in view \"" << in.view.name
      << "\" (nothing faces the eye, or another surface hides all of it; check [camera] and the swarms' [swarm.visibility] groups)";
    return w.str();
  }
  if (marks.size() > 0 && marked >= 0.01 * expected) return "";
  const std::string ofSeen = std::to_string(seen) + " flies seen in view \"" + in.view.name + "\"";
  if (marks.size() == 0) w << "no mark for the " << ofSeen;
  else if (outlines)
    w << "only " << std::lround(marked) << " particle spacings of outline for the " << ofSeen
      << " (a round surface of that many has about " << std::lround(expected) << ")";
  else w << "marks for only " << std::lround(marked) << " of the " << ofSeen << " (under 1 %)";
  w << "; " << v.fewMarksHint();
  return w.str();
}

}  // namespace vf
