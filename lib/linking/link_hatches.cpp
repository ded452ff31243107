#include "linking/link_hatches.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/parallel.h"
#include "core/random.h"
#include "redistribution/floaters.h"
#include "redistribution/surface.h"

namespace vf::linking {

Vec3d tangentUnit(const Vec3d& v, const Vec3d& n) {
  const Vec3d t = v - n * v.dot(n);
  const double len = t.length();
  return len > 1e-9 * std::max(1.0, v.length()) ? t / len : Vec3d(0.0);
}

Vec3d preferredAt(const DirectionSource& src, const Vec3d& normal, const Vec3f* d1, const Vec3f* d2,
                  const Vec3d& current) {
  if (!src.useField) {
    Vec3d d = tangentUnit(src.preferred, normal);
    if (current.lengthSqr() > 0.0 && d.dot(current) < 0.0) d = -d;
    return d;
  }
  if (!d1) return Vec3d(0.0);
  const Vec3d a = tangentUnit(Vec3d(*d1), normal);
  if (current.lengthSqr() == 0.0) return a;
  Vec3d best = a.dot(current) >= 0.0 ? a : -a;
  if (d2) {
    const Vec3d b = tangentUnit(Vec3d(*d2), normal);
    const Vec3d bs = b.dot(current) >= 0.0 ? b : -b;
    if (bs.dot(current) > best.dot(current)) best = bs;
  }
  return best;
}

namespace {

const Vec3f* at(const std::vector<Vec3f>* v, size_t i) { return v && i < v->size() ? &(*v)[i] : nullptr; }

}  // namespace

LinkStats linkHatches(const LinkSettings& s, const std::vector<Vec3f>& pos, const std::vector<Vec3f>& normal,
                      const std::vector<Vec3f>* d1, const std::vector<Vec3f>* d2, const CellGrid& grid,
                      const std::vector<uint32_t>& order, std::vector<LinkPair>& link) {
  const size_t n = pos.size();
  link.assign(n, LinkPair{-1, -1});
  std::vector<uint8_t> used(n, 0);
  const double r2 = s.radius * s.radius, tiny2 = 1e-12 * r2;
  const double minCos = std::cos(std::clamp(s.maxAngle, 0.0, 180.0) * M_PI / 180.0);
  const int maxLinks = std::max(1, s.maxLength);

  // One growing end of a hatch: its fly, its direction of travel and the
  // error of its last link (eq. 5.15).
  struct End {
    int32_t fly;
    Vec3d dir, error;
    bool open;
  };
  // Picks the next fly from end e, or −1; updates e (eqs. 5.15, 5.16).
  auto extend = [&](End& e) -> int32_t {
    const size_t i = size_t(e.fly);
    const Vec3d pi(pos[i]), ni(normal[i]);
    Vec3d d = preferredAt(s.direction, ni, at(d1, i), at(d2, i), e.dir);
    if (d.lengthSqr() == 0.0) return -1;
    // Eq. 5.16: d_j ← d_j − e_i, in p_j's tangent plane. The corrected d is
    // not normalised again, so the error of the next link includes this one
    // and the error accumulates over the hatch (error diffusion): the mean
    // direction follows d even when every link deviates.
    if (s.errorCorrection != ErrorCorrection::Off && e.error.lengthSqr() > 0.0) {
      const Vec3d c = d - e.error;
      const Vec3d t = c - ni * c.dot(ni);
      if (tangentUnit(t, ni).lengthSqr() > 0.0) d = t;
    }
    const Vec3d dUnit = d.unit();
    int32_t best = -1;
    double bestCos = minCos;
    Vec3d bestSeg(0.0);
    grid.forEachNear(pos[i], [&](uint32_t j, const Vec3f& qf) {
      if (j == i || used[j]) return;
      if (s.sameSideOnly && normal[i].dot(normal[j]) <= 0.0f) return;
      const Vec3d r = Vec3d(qf) - pi;
      const double l2 = r.lengthSqr();
      if (l2 > r2 || l2 <= tiny2) return;
      const Vec3d u = r / std::sqrt(l2);
      const double c = u.dot(dUnit);
      // Ties go to the lower index: the grid visits flies in a fixed order,
      // but say so explicitly.
      if (c > bestCos || (c == bestCos && best >= 0 && int32_t(j) < best)) {
        bestCos = c;
        best = int32_t(j);
        bestSeg = u;
      }
    });
    if (best < 0) return -1;
    // Eq. 5.15 as printed, e = d − û, makes eq. 5.16 give d − e = û: the
    // next link repeats this one's deviation. Compensating (the default)
    // takes e = û − d, so the next preferred direction is d + (d − û), the
    // mirror image of this link about d, and the hatch zig-zags about d —
    // what the thesis describes (figure 5.17).
    e.error = s.errorCorrection == ErrorCorrection::Literal ? d - bestSeg : bestSeg - d;
    // Where the hatch cannot follow (its neighbours used), the error would
    // grow without bound and turn it round; keep it below one link.
    const double el = e.error.length();
    if (el > s.maxError) e.error *= s.maxError / el;
    e.dir = bestSeg;
    return best;
  };

  std::vector<int32_t> members;
  for (uint32_t seed : order) {
    if (seed >= n || used[seed]) continue;
    const Vec3d start = preferredAt(s.direction, Vec3d(normal[seed]), at(d1, seed), at(d2, seed), Vec3d(0.0));
    if (start.lengthSqr() == 0.0) continue;
    used[seed] = 1;
    members.assign(1, int32_t(seed));
    End ends[2] = {{int32_t(seed), start, Vec3d(0.0), true}, {int32_t(seed), -start, Vec3d(0.0), true}};
    int links = 0;
    // Alternate the two ends so a hatch is centred on its seed.
    while (links < maxLinks && (ends[0].open || ends[1].open)) {
      for (int side = 0; side < 2 && links < maxLinks; ++side) {
        End& e = ends[side];
        if (!e.open) continue;
        const int32_t j = extend(e);
        if (j < 0) {
          e.open = false;
          continue;
        }
        used[size_t(j)] = 1;
        members.push_back(j);
        // side 0 grows forwards (next), side 1 backwards (prev).
        if (side == 0) {
          link[size_t(e.fly)][1] = j;
          link[size_t(j)][0] = e.fly;
        } else {
          link[size_t(e.fly)][0] = j;
          link[size_t(j)][1] = e.fly;
        }
        e.fly = j;
        ++links;
      }
    }
    if (links < std::max(1, s.minLength)) {  // dissolved: its flies are free again
      for (int32_t m : members) {
        used[size_t(m)] = 0;
        link[size_t(m)] = LinkPair{-1, -1};
      }
      used[seed] = 1;  // but a seed is tried once (and stays alone)
    }
  }
  return measureLinks(s.direction, pos, normal, d1, d2, link);
}

LinkStats measureLinks(const DirectionSource& src, const std::vector<Vec3f>& pos, const std::vector<Vec3f>& normal,
                       const std::vector<Vec3f>* d1, const std::vector<Vec3f>* d2, const std::vector<LinkPair>& link) {
  LinkStats st;
  size_t links = 0, angles = 0;
  double length = 0.0, angle = 0.0;
  for (size_t i = 0; i < link.size(); ++i) {
    if (link[i][0] >= 0 || link[i][1] >= 0) ++st.linkedFlies;
    if (link[i][0] < 0 && link[i][1] >= 0) ++st.hatches;
    const int32_t k = link[i][1];
    if (k < 0) continue;
    const Vec3d r = Vec3d(pos[size_t(k)]) - Vec3d(pos[i]);
    const double l = r.length();
    ++links;
    length += l;
    if (l <= 0.0) continue;
    const Vec3d d = preferredAt(src, Vec3d(normal[i]), at(d1, i), at(d2, i), r / l);
    if (d.lengthSqr() == 0.0) continue;
    angle += std::acos(std::clamp(std::abs(d.dot(r / l)), 0.0, 1.0)) * 180.0 / M_PI;
    ++angles;
  }
  st.meanLinks = st.hatches ? double(links) / double(st.hatches) : 0.0;
  st.meanLinkLength = links ? length / double(links) : 0.0;
  st.meanAngle = angles ? angle / double(angles) : 0.0;
  return st;
}

bool linksAreChains(const std::vector<LinkPair>& link, std::string* why) {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  const int32_t n = int32_t(link.size());
  for (int32_t i = 0; i < n; ++i) {
    const auto [p, q] = link[size_t(i)];
    if (p >= n || q >= n || p < -1 || q < -1) return fail("fly " + std::to_string(i) + " links out of range");
    if (p == i || q == i) return fail("fly " + std::to_string(i) + " links to itself");
    if (p >= 0 && p == q) return fail("fly " + std::to_string(i) + " has prev == next");
    if (q >= 0 && link[size_t(q)][0] != i) return fail("next of " + std::to_string(i) + " does not point back");
    if (p >= 0 && link[size_t(p)][1] != i) return fail("prev of " + std::to_string(i) + " does not point back");
  }
  // With consistent pointers every fly has at most one prev and one next, so
  // the linked flies form chains and cycles; a chain has a start. Count the
  // flies reached from starts: any linked fly not reached lies on a cycle.
  std::vector<uint8_t> seen(link.size(), 0);
  for (int32_t i = 0; i < n; ++i) {
    if (link[size_t(i)][0] >= 0) continue;
    for (int32_t k = i; k >= 0; k = link[size_t(k)][1]) {
      if (seen[size_t(k)]) return fail("fly " + std::to_string(k) + " reached twice");
      seen[size_t(k)] = 1;
    }
  }
  for (int32_t i = 0; i < n; ++i)
    if (!seen[size_t(i)]) return fail("fly " + std::to_string(i) + " lies on a cycle");
  return true;
}

// ---- Rules (figure 5.18)

Vec3d straighteningForce(const Vec3d& pi, const Vec3d& prev, const Vec3d& next) { return (prev + next) * 0.5 - pi; }

Vec3d alignmentForce(const Vec3d& pi, const Vec3d& prev, const Vec3d& dPrev) {
  const Vec3d rji = pi - prev;
  return dPrev * rji.length() - rji;
}

Vec3d foldForce(const Vec3d& pi, const Vec3d& prev, const Vec3d& prevPrev) {
  const Vec3d rij = prev - pi, rjk = prevPrev - prev;
  return rij - rjk;
}

Vec3d lengthForce(const Vec3d& pi, const Vec3d& pj, double targetLength) {
  const Vec3d r = pj - pi;
  const double l = r.length();
  return l > 0.0 ? r * ((l - targetLength) / l) : Vec3d(0.0);
}

Vec3d separationForce(const DistributeLinksSettings& s, const CellGrid& grid, const std::vector<Vec3f>& pos,
                      const std::vector<Vec3f>& normal, size_t i) {
  // As floatersStepReference: Σ −E'(r) r̂ over the flies within σ, divided by
  // the summed pair stiffness (floored at stiffnessFloor·σ), times rate.
  const double sigma = s.sigma, sigma2 = sigma * sigma, tiny = 1e-6 * sigma;
  const double floorDistance = s.stiffnessFloor * sigma;
  const double floorStiffness = cotEnergySecondDerivative(floorDistance, sigma);
  const Vec3d p(pos[i]);
  Vec3d v(0.0);
  double stiffness = 0.0;
  grid.forEachNear(pos[i], [&](uint32_t j, const Vec3f& qf) {
    if (j == i) return;
    if (s.sameSideOnly && normal[i].dot(normal[j]) < 0.0f) return;
    Vec3d r;
    double d;
    if (!pairSeparation(uint32_t(i), j, p, Vec3d(qf), sigma2, tiny, r, d)) return;
    v -= r * cotEnergyDerivative(d, sigma);
    stiffness += d < floorDistance ? floorStiffness : cotEnergySecondDerivative(d, sigma);
  });
  return stiffness > 0.0 ? v * (s.rate / stiffness) : Vec3d(0.0);
}

Vec3d linkRulesForce(const DistributeLinksSettings& s, const CellGrid& grid, const std::vector<Vec3f>& pos,
                     const std::vector<Vec3f>& normal, const std::vector<Vec3f>* d1, const std::vector<Vec3f>* d2,
                     const std::vector<LinkPair>& link, size_t i) {
  Vec3d f(0.0);
  if (s.separation != 0.0) f += separationForce(s, grid, pos, normal, i) * s.separation;
  if (i >= link.size()) return f;
  const Vec3d pi(pos[i]);
  const int32_t j = link[i][0], k = link[i][1];
  if (j >= 0 && k >= 0 && s.straightening != 0.0)
    f += straighteningForce(pi, Vec3d(pos[size_t(j)]), Vec3d(pos[size_t(k)])) * s.straightening;
  if (j >= 0 && s.alignment != 0.0) {
    const Vec3d pj(pos[size_t(j)]);
    const Vec3d dj = preferredAt(s.direction, Vec3d(normal[size_t(j)]), at(d1, size_t(j)), at(d2, size_t(j)), pi - pj);
    if (dj.lengthSqr() > 0.0) f += alignmentForce(pi, pj, dj) * s.alignment;
  }
  if (j >= 0 && s.folding != 0.0) {
    const int32_t jj = link[size_t(j)][0];
    if (jj >= 0) f += foldForce(pi, Vec3d(pos[size_t(j)]), Vec3d(pos[size_t(jj)])) * s.folding;
  }
  if (s.length != 0.0 && s.targetLength > 0.0) {
    if (j >= 0) f += lengthForce(pi, Vec3d(pos[size_t(j)]), s.targetLength) * s.length;
    if (k >= 0) f += lengthForce(pi, Vec3d(pos[size_t(k)]), s.targetLength) * s.length;
  }
  return f;
}

DistributeLinksResult distributeLinksStep(const DistributeLinksSettings& s, const Volume& vol, const CellGrid& grid,
                                          const std::vector<Vec3f>& pos, const std::vector<Vec3f>& normal,
                                          const std::vector<Vec3f>* d1, const std::vector<Vec3f>* d2,
                                          const std::vector<LinkPair>& link, std::vector<Vec3f>& newPos,
                                          std::vector<Vec3f>& newNormal, int threads) {
  const size_t n = pos.size();
  newPos.resize(n);
  newNormal.resize(n);
  const size_t chunks = 64;  // fixed, so the sums do not depend on threads
  std::vector<double> motion(chunks, 0.0);
  parallelChunks(n, threads, chunks, [&](size_t c, size_t b, size_t e) {
    double mc = 0.0;
    for (size_t i = b; i < e; ++i) {
      const Vec3d p(pos[i]);
      const Vec3d ni(normal[i]);
      const Vec3d g = ni.lengthSqr() > 0.0 ? -ni : vol.gradient(p);
      Vec3d move = tangentPart(linkRulesForce(s, grid, pos, normal, d1, d2, link, i), g);
      const double len = move.length();
      if (len > s.maxStep) move *= s.maxStep / len;
      Vec3d q = clampToWindow(p + move, vol.windowExtent());
      const Vec3d gq = reproject(vol, q, s.iso, s.damping, s.reprojections, s.maxStep);
      newPos[i] = Vec3f(q);
      newNormal[i] = Vec3f(normalFromGradient(gq, g.length() > 0 ? -g / g.length() : Vec3d(0, 0, 1)));
      mc += (q - p).length();
    }
    motion[c] = mc;
  });
  DistributeLinksResult r;
  for (double m : motion) r.meanMotion += m;
  r.meanMotion = n ? r.meanMotion / double(n) : 0.0;
  return r;
}

}  // namespace vf::linking
