#include "styles/contour_seeds.h"

#include <map>
#include <mutex>
#include <utility>

#include "core/parallel.h"
#include "core/session.h"
#include "particles/domain.h"
#include "volume/volume.h"

namespace vf {
namespace {

struct SurfaceCellCache {
  using Key = std::pair<std::weak_ptr<const void>, double>;
  struct Less {
    bool operator()(const Key& a, const Key& b) const {
      std::owner_less<std::weak_ptr<const void>> o;
      if (o(a.first, b.first)) return true;
      if (o(b.first, a.first)) return false;
      return a.second < b.second;
    }
  };
  std::mutex mutex;
  std::map<Key, std::shared_ptr<const SurfaceCells>, Less> entries;
};

std::shared_ptr<const SurfaceCells> findCells(const Volume& v, double iso, int threads) {
  auto out = std::make_shared<SurfaceCells>();
  out->iso = iso;
  const auto& d = v.dims();
  if (d[0] < 2 || d[1] < 2 || d[2] < 2) return out;
  const float* f = v.dense().data();
  const size_t sy = d[0], sz = d[0] * d[1];
  const float t = float(iso);
  // Slabs of z in order, so the list does not depend on the thread count.
  std::vector<std::vector<uint32_t>> slabs(d[2] - 1);
  parallelFor(d[2] - 1, threads, [&](size_t b, size_t e) {
    for (size_t z = b; z < e; ++z)
      for (size_t y = 0; y + 1 < d[1]; ++y) {
        const float* r = f + y * sy + z * sz;
        for (size_t x = 0; x + 1 < d[0]; ++x) {
          const float* c = r + x;
          const bool in = c[0] >= t;
          if ((c[1] >= t) != in || (c[sy] >= t) != in || (c[sy + 1] >= t) != in || (c[sz] >= t) != in ||
              (c[sz + 1] >= t) != in || (c[sz + sy] >= t) != in || (c[sz + sy + 1] >= t) != in)
            slabs[z].push_back(uint32_t(x + y * sy + z * sz));
        }
      }
  });
  size_t n = 0;
  for (const auto& s : slabs) n += s.size();
  out->cells.reserve(n);
  for (const auto& s : slabs) out->cells.insert(out->cells.end(), s.begin(), s.end());
  return out;
}

}  // namespace

std::shared_ptr<const SurfaceCells> surfaceCells(Session& session, const Volume& v, double iso, int threads) {
  if (!v.gridHandle()) return findCells(v, iso, threads);
  SurfaceCellCache& c = session.resource<SurfaceCellCache>();
  std::lock_guard<std::mutex> lock(c.mutex);
  for (auto it = c.entries.begin(); it != c.entries.end();)
    it = it->first.first.expired() ? c.entries.erase(it) : std::next(it);
  auto& slot = c.entries[{std::weak_ptr<const void>(v.gridHandle()), iso}];
  if (!slot) slot = findCells(v, iso, threads);
  return slot;
}

std::vector<Vec3d> contourCells(const Volume& v, const SurfaceCells& cells, const Camera& cam, const FlyDomain* domain,
                                int threads) {
  const auto& d = v.dims();
  const float* f = v.dense().data();
  const size_t sy = d[0], sz = d[0] * d[1];
  const Vec3d& vw = v.voxelInWindow();
  // ∇f·e per corner by central differences (one-sided at the border), in
  // index units scaled to window ones: only its sign matters.
  auto along = [&](size_t x, size_t y, size_t z, const Vec3d& e) {
    const size_t i = x + y * sy + z * sz;
    const size_t xm = x > 0 ? i - 1 : i, xp = x + 1 < d[0] ? i + 1 : i;
    const size_t ym = y > 0 ? i - sy : i, yp = y + 1 < d[1] ? i + sy : i;
    const size_t zm = z > 0 ? i - sz : i, zp = z + 1 < d[2] ? i + sz : i;
    return double(f[xp] - f[xm]) / vw[0] * e[0] + double(f[yp] - f[ym]) / vw[1] * e[1] +
           double(f[zp] - f[zm]) / vw[2] * e[2];
  };
  const size_t n = cells.cells.size();
  const size_t chunks = std::max<size_t>(1, std::min<size_t>(256, n / 4096 + 1));
  std::vector<std::vector<Vec3d>> part(chunks);
  parallelFor(chunks, threads, [&](size_t b, size_t e) {
    for (size_t k = b; k < e; ++k)
      for (size_t j = k * n / chunks; j < (k + 1) * n / chunks; ++j) {
        const uint32_t c = cells.cells[j];
        const size_t x = c % sy, y = (c / sy) % d[1], z = c / sz;
        const Vec3d centre = v.indexToWindow(Vec3d(double(x) + 0.5, double(y) + 0.5, double(z) + 0.5));
        const Vec3d eye = cam.toEye(centre);
        bool pos = false, neg = false;
        for (int q = 0; q < 8 && !(pos && neg); ++q) {
          const double g = along(x + (q & 1), y + ((q >> 1) & 1), z + ((q >> 2) & 1), eye);
          pos = pos || g > 0;
          neg = neg || g < 0;
        }
        if (!(pos && neg)) continue;
        if (domain && !domain->empty() && !domain->contains(centre)) continue;
        if (!cam.project(centre).inFront) continue;
        part[k].push_back(centre);
      }
  });
  std::vector<Vec3d> out;
  for (const auto& p : part) out.insert(out.end(), p.begin(), p.end());
  return out;
}

}  // namespace vf
