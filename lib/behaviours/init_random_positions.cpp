// InitRandomPositions (thesis A.1.2): flies at uniformly random positions in
// the window, the start for the local-search FindIsoHillclimber. Positions
// come from counter-based streams keyed by fly index, so they are the same
// for any thread count.
#include "core/random.h"
#include "behaviours/behaviour.h"
#include "volume/volume.h"

namespace vf {
namespace {

class InitRandomPositions : public Behaviour {
 public:
  InitRandomPositions(Params& p, const BuildContext& c) {
    count_ = p.getInt("count", 10000, 1, 100000000, "number of flies to create");
    append_ = p.getBool("append", false, "keep existing flies instead of replacing them");
    if (!c.documenting && (count_ <= 0 || count_ > 100000000))
      p.fail("count", "'count' must be between 1 and 100000000, got " + std::to_string(count_));
  }

  void step(Swarm& swarm, RunContext& ctx) override {
    if (!append_) swarm.clear();
    const Vec3d ext = ctx.volume.windowExtent();
    const uint64_t stream = streamId("InitRandomPositions", ctx.swarmIndex);
    swarm.reserve(swarm.size() + size_t(count_));
    for (int64_t i = 0; i < count_; ++i) {
      const uint64_t c = uint64_t(i) * 4;
      Vec3d w(uniform01(ctx.seed, stream, c) * ext[0], uniform01(ctx.seed, stream, c + 1) * ext[1],
              uniform01(ctx.seed, stream, c + 2) * ext[2]);
      Vec3d g = ctx.volume.surfaceGradient(w);
      double len = g.length();
      Vec3d n = len > 0 ? -g / len : Vec3d(0, 0, 1);
      swarm.add(Vec3f(w), Vec3f(n), float(uniform01(ctx.seed, stream, c + 3)));
    }
    done_ = true;
  }
  bool done() const override { return done_; }
  std::string report() const override { return std::to_string(count_) + " flies"; }

 private:
  int64_t count_ = 0;
  bool append_ = false, done_ = false;
};

}  // namespace

VF_REGISTER_BEHAVIOUR(InitRandomPositions, "InitRandomPositions",
                      "flies at uniformly random positions in the window (A.1.2)");

}  // namespace vf
