// Curvature (thesis 5.3.1, 5.3.2): principal curvatures and directions of
// the iso-surface at every fly, measured on the volume blurred with a
// Gaussian of `scale` voxels (Kindlmann et al. 2003; surface/curvature). Fills
// the swarm fields k1, k2 (unit directions in the fly's tangent plane),
// kappa1 ≥ kappa2 (1/window units, positive where convex) and rho (field
// reliability, eq 5.11, with `epsilon`). Flies do not move and keep their
// normals. One step. The blurred volume is cached per volume and scale, so
// several swarms (or a later SmoothField) at the same scale blur once.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "behaviours/behaviour.h"
#include "core/parallel.h"
#include "surface/curvature.h"
#include "volume/volume.h"

namespace vf {
namespace {

class Curvature : public Behaviour {
 public:
  Curvature(Params& p, const BuildContext& c) {
    scale_ = p.getDouble("scale", 1.5,
                         "Gaussian blur σ in voxels (of the finest axis) before measuring; 0 = no blur");
    epsilon_ = p.getDouble("epsilon", 1.0,
                           "ρ's ε (eq 5.11), 1/window units: a fly with |κ1| and |κ2| below it is flat (ρ = 0)");
    if (c.documenting) return;
    if (!(scale_ >= 0.0) || !std::isfinite(scale_)) p.fail("scale", "'scale' must be zero (no blur) or positive");
    if (scale_ > 32.0) p.fail("scale", "'scale' above 32 voxels blurs away every surface");
    if (!(epsilon_ >= 0.0) || !std::isfinite(epsilon_)) p.fail("epsilon", "'epsilon' must be zero or positive");
  }

  std::vector<std::string> fills() const override { return {"k1", "k2", "kappa1", "kappa2", "rho"}; }

  void step(Swarm& swarm, RunContext& ctx) override {
    const CurvatureField field(ctx.session, ctx.volume, scale_, ctx.threads);
    const auto blurred = std::chrono::steady_clock::now();
    blurSeconds_ = field.blurComputed() ? field.blurred().seconds() : 0.0;
    blurCached_ = !field.blurComputed();
    const size_t n = swarm.size();
    swarm.fill(swarm.k1, Vec3f(0.0f));
    swarm.fill(swarm.k2, Vec3f(0.0f));
    swarm.fill(swarm.kappa1, 0.0f);
    swarm.fill(swarm.kappa2, 0.0f);
    swarm.fill(swarm.rho, 0.0f);
    std::vector<uint8_t> valid(n, 0);
    parallelFor(n, ctx.threads, [&](size_t b, size_t e) {
      for (size_t i = b; i < e; ++i) {
        Vec3d normal(swarm.normal[i]);
        const double len = normal.length();
        const CurvatureData c = len > 0.5 ? field.at(Vec3d(swarm.position[i]), normal / len, epsilon_)
                                          : field.at(Vec3d(swarm.position[i]), epsilon_);
        swarm.k1[i] = Vec3f(c.k1);
        swarm.k2[i] = Vec3f(c.k2);
        swarm.kappa1[i] = float(c.kappa1);
        swarm.kappa2[i] = float(c.kappa2);
        swarm.rho[i] = float(c.rho);
        valid[i] = c.valid;
      }
    });
    curvatureSeconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - blurred).count();
    flies_ = n;
    invalid_ = size_t(std::count(valid.begin(), valid.end(), uint8_t(0)));
    medianK1_ = median(swarm.kappa1.values);
    medianK2_ = median(swarm.kappa2.values);
    medianRho_ = median(swarm.rho.values);
    done_ = true;
  }

  bool done() const override { return done_; }

  std::string report() const override {
    std::ostringstream o;
    o.precision(3);
    o << "curvature at σ=" << scale_ << " voxels: median κ1 " << medianK1_ << ", κ2 " << medianK2_
      << " /window, ρ " << medianRho_ << " (ε " << epsilon_ << ")";
    if (invalid_) o << ", " << invalid_ << " flies with no gradient";
    o << "; blur ";
    if (blurCached_) o << "cached";
    else o << blurSeconds_ << " s";
    o << ", " << flies_ << " flies in " << curvatureSeconds_ << " s";
    return o.str();
  }

 private:
  static double median(std::vector<float> v) {
    if (v.empty()) return 0.0;
    auto mid = v.begin() + ptrdiff_t(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    return double(*mid);
  }

  double scale_ = 1.5, epsilon_ = 1.0;
  bool done_ = false, blurCached_ = false;
  double blurSeconds_ = 0.0, curvatureSeconds_ = 0.0;
  double medianK1_ = 0.0, medianK2_ = 0.0, medianRho_ = 0.0;
  size_t flies_ = 0, invalid_ = 0;
};

}  // namespace

VF_REGISTER_BEHAVIOUR(Curvature, "Curvature",
                      "principal curvatures, directions and field reliability at every fly, on the blurred volume "
                      "(5.3.1, eq 5.11)");

}  // namespace vf
