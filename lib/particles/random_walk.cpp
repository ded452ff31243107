#include "particles/random_walk.h"

#include <cmath>

#include "core/parallel.h"
#include "core/random.h"
#include "particles/surface_moves.h"

namespace vf {

void randomWalkDraw(const RandomWalkSettings& s, uint64_t i, double& angle, double& fraction) {
  // Float arithmetic as in kernels/random_walk.cl, so both draw the same.
  angle = double(2.0f * float(M_PI) * uniform01f(s.seed, s.stream, 2 * i));
  fraction = double(uniform01f(s.seed, s.stream, 2 * i + 1));
}

double randomStepReference(const RandomWalkSettings& s, const Volume& vol, const std::vector<Vec3f>& pos,
                           const std::vector<Vec3f>& normal, std::vector<Vec3f>& newPos,
                           std::vector<Vec3f>& newNormal, int threads) {
  const size_t n = pos.size();
  newPos.resize(n);
  newNormal.resize(n);
  constexpr size_t chunks = 64;
  std::vector<double> motion(chunks, 0.0);
  parallelChunks(n, threads, chunks, [&](size_t c, size_t b, size_t e) {
    double m = 0.0;
    for (size_t i = b; i < e; ++i) {
      double angle, fraction;
      randomWalkDraw(s, i, angle, fraction);
      Vec3d nrm(normal[i]), t1, t2;
      if (nrm.lengthSqr() == 0.0) nrm = Vec3d(0, 0, 1);
      randomWalkTangents(nrm, t1, t2);
      const Vec3d p(pos[i]);
      Vec3d q = clampToWindow(p + (t1 * std::cos(angle) + t2 * std::sin(angle)) * (fraction * s.maxStep),
                              vol.windowExtent());
      const Vec3d g = reproject(vol, q, s.iso, s.damping, s.reprojections, s.maxStep);
      newPos[i] = Vec3f(q);
      newNormal[i] = Vec3f(normalFromGradient(g, nrm));
      m += (q - p).length();
    }
    motion[c] = m;
  });
  double total = 0.0;
  for (double m : motion) total += m;
  return n ? total / double(n) : 0.0;
}

}  // namespace vf
