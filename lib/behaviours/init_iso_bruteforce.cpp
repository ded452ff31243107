// InitIsoBruteforce (thesis 4.1.2): samples the window on a regular lattice of
// step Δx with trilinear interpolation and creates a fly wherever the
// iso-value lies between a sample and one of its three positive-axis
// neighbours, at the linearly interpolated crossing, with normal −g/|g|.
// Cost: one interpolation per lattice point plus a gradient per fly. Slabs of
// the lattice run in parallel; flies are merged in (z, y, x, axis) order so
// the output never depends on the thread count.
#include <cmath>
#include <vector>

#include "core/error.h"
#include "core/parallel.h"
#include "core/random.h"
#include "behaviours/behaviour.h"
#include "volume/volume.h"

namespace vf {
namespace {

class InitIsoBruteforce : public Behaviour {
 public:
  InitIsoBruteforce(Params& p, const BuildContext& c) {
    isoParam_ = IsoParam::read(p, "iso", "required: raw number, \"N%\" of the format range, or \"N normalised\"");
    step_ = p.getDouble("step", 0.01, "lattice step Δx as a fraction of the window");
    append_ = p.getBool("append", false, "keep existing flies instead of replacing them");
    if (c.documenting) return;
    if (!isoParam_.given) p.fail("iso", "missing required key 'iso'");
    if (!(step_ > 0.0)) p.fail("step", "'step' must be positive, got " + std::to_string(step_));
    stepSite_ = p.site("step");
  }

  void prepare(const Volume& v) override {
    iso_ = isoParam_.resolve(v);
    Vec3d n = v.windowExtent() / step_ + Vec3d(1.0);
    if (n[0] * n[1] * n[2] > 4.0e9)
      badInput(stepSite_ + ": 'step' " + std::to_string(step_) + " would sample more than 4e9 lattice points");
  }

  void step(Swarm& swarm, RunContext& ctx) override {
    const Volume& vol = ctx.volume;
    if (!append_) swarm.clear();
    const Vec3d ext = vol.windowExtent();
    const size_t nx = size_t(std::floor(ext[0] / step_ + 1e-9)) + 1;
    const size_t ny = size_t(std::floor(ext[1] / step_ + 1e-9)) + 1;
    const size_t nz = size_t(std::floor(ext[2] / step_ + 1e-9)) + 1;
    const Vec3d idx = vol.windowToIndex(Vec3d(step_));  // lattice step in index units per axis
    const float iso = float(iso_);
    const uint64_t stream = streamId("InitIsoBruteforce", ctx.swarmIndex);

    struct Found { Vec3f p, n; float r; };
    const size_t chunks = std::min(nz, size_t(ctx.threads) * 16);
    std::vector<std::vector<Found>> parts(chunks);
    parallelChunks(nz, ctx.threads, chunks, [&](size_t c, size_t kb, size_t ke) {
      std::vector<float> plane0(nx * ny), plane1(nx * ny);
      auto fill = [&](std::vector<float>& plane, size_t k) {
        for (size_t j = 0; j < ny; ++j)
          for (size_t i = 0; i < nx; ++i)
            plane[j * nx + i] = vol.valueIndex(double(i) * idx[0], double(j) * idx[1], double(k) * idx[2]) - iso;
      };
      auto& out = parts[c];
      auto emit = [&](size_t i, size_t j, size_t k, int axis, float a, float b) {
        // A crossing needs one sample at or above the iso-value and one below.
        if ((a >= 0.0f) == (b >= 0.0f)) return;
        const double t = double(a) / double(a - b);
        Vec3d w(double(i) * step_, double(j) * step_, double(k) * step_);
        w[axis] += t * step_;
        Vec3d g = vol.gradient(w);
        double len = g.length();
        Vec3d n = len > 0.0 ? -g / len : Vec3d(0.0);
        if (len == 0.0) n[axis] = a < b ? -1.0 : 1.0;
        const uint64_t edge = ((uint64_t(k) * ny + j) * nx + i) * 3 + uint64_t(axis);
        out.push_back({Vec3f(w), Vec3f(n), float(uniform01(ctx.seed, stream, edge))});
      };
      fill(plane0, kb);
      for (size_t k = kb; k < ke; ++k) {
        const bool hasNext = k + 1 < nz;
        if (hasNext) fill(plane1, k + 1);
        for (size_t j = 0; j < ny; ++j)
          for (size_t i = 0; i < nx; ++i) {
            const float v = plane0[j * nx + i];
            if (i + 1 < nx) emit(i, j, k, 0, v, plane0[j * nx + i + 1]);
            if (j + 1 < ny) emit(i, j, k, 1, v, plane0[(j + 1) * nx + i]);
            if (hasNext) emit(i, j, k, 2, v, plane1[j * nx + i]);
          }
        std::swap(plane0, plane1);
      }
    });
    size_t total = swarm.size();
    for (const auto& p : parts) total += p.size();
    swarm.reserve(total);
    for (const auto& part : parts)
      for (const auto& f : part) swarm.add(f.p, f.n, f.r);
    swarm.locationStep = step_;
    swarm.isoNormalised = iso_;
    created_ = total;
    done_ = true;
  }

  bool done() const override { return done_; }
  std::string report() const override { return std::to_string(created_) + " flies"; }

 private:
  IsoParam isoParam_;
  std::string stepSite_;
  double iso_ = 0.5, step_ = 0.01;
  bool append_ = false, done_ = false;
  size_t created_ = 0;
};

}  // namespace

VF_REGISTER_BEHAVIOUR(InitIsoBruteforce, "InitIsoBruteforce",
                      "flies at every crossing of the iso-surface with a regular lattice of step Δx (4.1.2)");

}  // namespace vf
