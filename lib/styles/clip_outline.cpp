#include "styles/clip_outline.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "volume/volume.h"

namespace vf {

namespace {

// A point of the outline lies on one cell edge of the plane's grid:
// (i, j) and whether the edge runs along u (0) or v (1).
struct EdgeKey {
  long i, j;
  int dir;
  bool operator<(const EdgeKey& o) const { return std::tie(i, j, dir) < std::tie(o.i, o.j, o.dir); }
  bool operator==(const EdgeKey& o) const { return i == o.i && j == o.j && dir == o.dir; }
  bool operator!=(const EdgeKey& o) const { return !(*this == o); }
};

}  // namespace

std::vector<std::vector<Vec3d>> cutOutline(const Volume& volume, double iso, const CutPlane& plane,
                                           const std::function<bool(const Vec3d&)>& keep) {
  // An orthonormal basis (u, v) of the plane.
  Vec3d n = plane.normal;
  n.normalize();
  Vec3d u = std::abs(n[0]) < 0.9 ? Vec3d(1, 0, 0).cross(n) : Vec3d(0, 1, 0).cross(n);
  u.normalize();
  const Vec3d v = n.cross(u);
  // The volume's window box, seen in the plane's coordinates.
  const Vec3d ext = volume.windowExtent();
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
  for (int c = 0; c < 8; ++c) {
    const Vec3d q(c & 1 ? ext[0] : 0.0, c & 2 ? ext[1] : 0.0, c & 4 ? ext[2] : 0.0);
    const Vec3d d = q - plane.point;
    lo[0] = std::min(lo[0], d.dot(u));
    hi[0] = std::max(hi[0], d.dot(u));
    lo[1] = std::min(lo[1], d.dot(v));
    hi[1] = std::max(hi[1], d.dot(v));
  }
  const double cell = 0.5 * volume.meanVoxelInWindow();
  const long nu = long(std::ceil((hi[0] - lo[0]) / cell)) + 1, nv = long(std::ceil((hi[1] - lo[1]) / cell)) + 1;
  auto at = [&](long i, long j) { return plane.point + u * (lo[0] + double(i) * cell) + v * (lo[1] + double(j) * cell); };
  auto inBox = [&](const Vec3d& p) {
    for (int a = 0; a < 3; ++a)
      if (p[a] < 0.0 || p[a] > ext[a]) return false;
    return true;
  };
  // Values minus iso; NaN outside the volume, where nothing is traced.
  std::vector<double> f(size_t(nu * nv));
  for (long j = 0; j < nv; ++j)
    for (long i = 0; i < nu; ++i) {
      const Vec3d p = at(i, j);
      f[size_t(j * nu + i)] = inBox(p) ? double(volume.value(p)) - iso : std::nan("");
    }
  auto F = [&](long i, long j) { return f[size_t(j * nu + i)]; };
  auto crossing = [&](const EdgeKey& e) {
    const long i1 = e.dir == 0 ? e.i + 1 : e.i, j1 = e.dir == 0 ? e.j : e.j + 1;
    const double a = F(e.i, e.j), b = F(i1, j1);
    const double t = std::clamp(a / (a - b), 0.0, 1.0);
    return at(e.i, e.j) + (at(i1, j1) - at(e.i, e.j)) * t;
  };
  // Marching squares: each cell joins the crossings on its edges in pairs.
  std::map<EdgeKey, std::vector<EdgeKey>> links;
  for (long j = 0; j + 1 < nv; ++j)
    for (long i = 0; i + 1 < nu; ++i) {
      const double c[4] = {F(i, j), F(i + 1, j), F(i + 1, j + 1), F(i, j + 1)};
      if (std::isnan(c[0]) || std::isnan(c[1]) || std::isnan(c[2]) || std::isnan(c[3])) continue;
      int mask = 0;
      for (int k = 0; k < 4; ++k) mask |= (c[k] >= 0.0 ? 1 : 0) << k;
      if (mask == 0 || mask == 15) continue;
      const EdgeKey bottom{i, j, 0}, right{i + 1, j, 1}, top{i, j + 1, 0}, left{i, j, 1};
      const EdgeKey edges[4] = {bottom, right, top, left};  // edge k runs from corner k to k+1
      std::vector<EdgeKey> cut;
      for (int k = 0; k < 4; ++k)
        if ((c[k] >= 0.0) != (c[(k + 1) % 4] >= 0.0)) cut.push_back(edges[k]);
      auto join = [&](const EdgeKey& a, const EdgeKey& b) {
        links[a].push_back(b);
        links[b].push_back(a);
      };
      if (cut.size() == 2) {
        join(cut[0], cut[1]);
      } else if (cut.size() == 4) {
        // A saddle: the centre's value decides which corners connect.
        const bool centreIn = (c[0] + c[1] + c[2] + c[3]) * 0.25 >= 0.0;
        const bool corner0In = c[0] >= 0.0;
        if (centreIn == corner0In) {
          join(cut[0], cut[1]);
          join(cut[2], cut[3]);
        } else {
          join(cut[3], cut[0]);
          join(cut[1], cut[2]);
        }
      }
    }
  // Chains, then pieces of them where `keep` holds. A piece ends on the
  // edge of `keep` (found by bisection along the chain), so the pieces of
  // two planes of a wedge meet on their common line and can be joined; a
  // closed loop is cut open where `keep` fails, so its first and last
  // pieces come out as one.
  std::vector<std::vector<Vec3d>> out;
  std::map<EdgeKey, bool> used;
  auto edgeOf = [&](Vec3d in, Vec3d outside) {
    for (int k = 0; k < 24; ++k) {
      const Vec3d m = (in + outside) * 0.5;
      (keep(m) ? in : outside) = m;
    }
    return in;
  };
  auto emit = [&](std::vector<Vec3d> chain) {
    std::vector<uint8_t> kept(chain.size());
    for (size_t k = 0; k < chain.size(); ++k) kept[k] = keep(chain[k]);
    const bool closed = chain.size() > 3 && chain.front() == chain.back();
    if (closed) {
      const size_t cut = size_t(std::find(kept.begin(), kept.end(), uint8_t(0)) - kept.begin());
      if (cut == kept.size()) {
        out.push_back(chain);
        return;
      }
      chain.pop_back();
      kept.pop_back();
      std::rotate(chain.begin(), chain.begin() + long(cut), chain.end());
      std::rotate(kept.begin(), kept.begin() + long(cut), kept.end());
      chain.push_back(chain.front());
      kept.push_back(kept.front());
    }
    std::vector<Vec3d> piece;
    for (size_t k = 0; k < chain.size(); ++k) {
      if (kept[k]) {
        if (piece.empty() && k > 0) piece.push_back(edgeOf(chain[k], chain[k - 1]));
        piece.push_back(chain[k]);
        continue;
      }
      if (!piece.empty()) piece.push_back(edgeOf(chain[k - 1], chain[k]));
      if (piece.size() >= 2) out.push_back(piece);
      piece.clear();
    }
    if (piece.size() >= 2) out.push_back(piece);
  };
  for (const auto& [start, next] : links) {
    if (used[start]) continue;
    // Walk from an end if the chain is open, so it comes out in one piece.
    EdgeKey first = start;
    {
      EdgeKey prev = start, cur = start;
      std::map<EdgeKey, bool> seen;
      while (links[cur].size() == 2 && !seen[cur]) {
        seen[cur] = true;
        const EdgeKey nxt = links[cur][0] != prev ? links[cur][0] : links[cur][1];
        prev = cur;
        cur = nxt;
        if (cur == start) break;
      }
      if (links[cur].size() != 2) first = cur;
    }
    std::vector<Vec3d> chain;
    EdgeKey cur = first;
    bool have = true;
    while (have) {
      used[cur] = true;
      chain.push_back(crossing(cur));
      have = false;
      for (const EdgeKey& nb : links[cur])
        if (!used[nb]) {
          cur = nb;
          have = true;
          break;
        }
    }
    // A closed loop returns to its start.
    for (const EdgeKey& nb : links[first])
      if (chain.size() > 2 && nb == cur) chain.push_back(chain.front());
    emit(chain);
  }
  return out;
}

bool cutFaceSeen(const CutPlane& plane, const Camera& camera) {
  return camera.toEye(plane.point).dot(plane.normal) > 0.0;
}

std::vector<std::vector<Vec3d>> joinCutPieces(std::vector<std::vector<Vec3d>> pieces, double join) {
  auto closed = [](const std::vector<Vec3d>& l) { return l.size() > 3 && l.front() == l.back(); };
  const double j2 = join * join;
  for (bool merged = true; merged;) {
    merged = false;
    for (size_t a = 0; a < pieces.size() && !merged; ++a) {
      if (pieces[a].empty() || closed(pieces[a])) continue;
      // The nearest end of another open piece to a's last point.
      size_t best = 0;
      bool bestStart = true;
      double bestD = j2;
      for (size_t b = 0; b < pieces.size(); ++b) {
        if (b == a || pieces[b].empty() || closed(pieces[b])) continue;
        const double ds = (pieces[b].front() - pieces[a].back()).lengthSqr();
        const double de = (pieces[b].back() - pieces[a].back()).lengthSqr();
        if (ds <= bestD) best = b, bestStart = true, bestD = ds, merged = true;
        if (de < bestD) best = b, bestStart = false, bestD = de, merged = true;
      }
      if (!merged) continue;
      std::vector<Vec3d> next = std::move(pieces[best]);
      pieces[best].clear();
      if (!bestStart) std::reverse(next.begin(), next.end());
      auto& l = pieces[a];
      l.insert(l.end(), next.begin() + 1, next.end());
    }
    if (!merged)
      for (size_t a = 0; a < pieces.size() && !merged; ++a) {
        // Reversed, a piece may still join at its first point.
        if (pieces[a].empty() || closed(pieces[a])) continue;
        for (size_t b = 0; b < pieces.size(); ++b) {
          if (b == a || pieces[b].empty() || closed(pieces[b])) continue;
          if ((pieces[b].front() - pieces[a].front()).lengthSqr() <= j2 ||
              (pieces[b].back() - pieces[a].front()).lengthSqr() <= j2) {
            std::reverse(pieces[a].begin(), pieces[a].end());
            merged = true;
            break;
          }
        }
      }
  }
  std::vector<std::vector<Vec3d>> out;
  for (auto& l : pieces) {
    if (l.size() < 2) continue;
    // Ends that met again close the loop exactly.
    if (!closed(l) && l.size() > 3 && (l.front() - l.back()).lengthSqr() <= j2) l.back() = l.front();
    out.push_back(std::move(l));
  }
  return out;
}

void drawCutLines(const std::vector<std::vector<Vec3d>>& lines, const CutSight& sight, const View& view,
                  const Colour& colour, float width, bool straight, MarkList& out) {
  const Camera& cam = view.camera;
  std::vector<Vec3d> all;
  for (const auto& l : lines) all.insert(all.end(), l.begin(), l.end());
  const std::vector<uint8_t> seen = cutPointsSeen(all, sight.occluders, cam, sight.session, sight.threads);
  size_t at = 0;
  auto stroke = [&](const std::vector<Vec3d>& run) {
    std::vector<PagePoint> pts;
    double depth = 0.0;
    for (size_t k = 0; k < run.size(); ++k) {
      if (straight && k != 0 && k + 1 != run.size()) continue;
      const Camera::Projected q = cam.project(run[k]);
      if (!q.inFront) continue;
      pts.push_back({float(q.x), float(q.y)});
      depth += q.depth;
    }
    if (pts.size() >= 2) out.stroke(pts, width, colour, float(depth / double(pts.size())));
  };
  for (const auto& line : lines) {
    std::vector<Vec3d> l = line;
    std::vector<uint8_t> s(seen.begin() + long(at), seen.begin() + long(at + line.size()));
    at += line.size();
    // A loop hidden in part starts where it is hidden, so its seen runs
    // each come out whole.
    const bool closed = l.size() > 3 && l.front() == l.back();
    const size_t cut = size_t(std::find(s.begin(), s.end(), uint8_t(0)) - s.begin());
    if (closed && cut < s.size()) {
      l.pop_back();
      s.pop_back();
      std::rotate(l.begin(), l.begin() + long(cut), l.end());
      std::rotate(s.begin(), s.begin() + long(cut), s.end());
      l.push_back(l.front());
      s.push_back(s.front());
    }
    // A seen run ends halfway to its hidden neighbours.
    std::vector<Vec3d> run;
    for (size_t k = 0; k < l.size(); ++k) {
      if (s[k]) {
        if (run.empty() && k > 0) run.push_back((l[k - 1] + l[k]) * 0.5);
        run.push_back(l[k]);
        continue;
      }
      if (!run.empty()) run.push_back((l[k - 1] + l[k]) * 0.5);
      stroke(run);
      run.clear();
    }
    stroke(run);
  }
}

}  // namespace vf
