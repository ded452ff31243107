// Hide (thesis A.1.3 VHide): draws nothing. The swarm keeps its flies, and
// when it filters it still hides what lies behind it — a way to let a surface
// occlude without being seen.
#include "styles/visualiser.h"

namespace vf {
namespace {

class Hide : public Visualiser {
 public:
  Hide(Params&, const BuildContext&) {}
  void draw(const SwarmInView&, MarkList&) const override {}
  bool drawsMarks() const override { return false; }
};

}  // namespace

VF_REGISTER_VISUALISER(Hide, "Hide", "draws nothing; a filtering swarm still occludes (A.1.3)");

}  // namespace vf
