#include "surface/hatch_links.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/parallel.h"
#include "particles/pair_energy.h"
#include "particles/surface_moves.h"
#include "particles/surface_step.h"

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

// One growing end of a hatch: its fly, its direction of travel and the
// error of its last link (eq. 5.15).
struct HatchEnd {
  int32_t fly;
  Vec3d dir, error;
  bool open;
};

// linkHatches' state: what it reads, the links so far and which flies are
// already in a hatch, shared by every seed in turn.
class HatchGrower {
 public:
  HatchGrower(const LinkSettings& s, const std::vector<Vec3f>& pos, const std::vector<Vec3f>& normal,
              const std::vector<Vec3f>* d1, const std::vector<Vec3f>* d2, const CellGrid& grid,
              std::vector<LinkPair>& link)
      : s_(s), pos_(pos), normal_(normal), d1_(d1), d2_(d2), grid_(grid), link_(link), used_(pos.size(), 0),
        r2_(s.radius * s.radius), tiny2_(1e-12 * r2_),
        minCos_(std::cos(std::clamp(s.maxAngle, 0.0, 180.0) * M_PI / 180.0)), maxLinks_(std::max(1, s.maxLength)) {
    link_.assign(pos.size(), LinkPair{-1, -1});
  }

  // Grows the hatch of one seed, or leaves the seed alone.
  void grow(uint32_t seed) {
    if (seed >= pos_.size() || used_[seed]) return;
    const Vec3d start = preferredAt(s_.direction, Vec3d(normal_[seed]), at(d1_, seed), at(d2_, seed), Vec3d(0.0));
    if (start.lengthSqr() == 0.0) return;
    used_[seed] = 1;
    members_.assign(1, int32_t(seed));
    HatchEnd ends[2] = {{int32_t(seed), start, Vec3d(0.0), true}, {int32_t(seed), -start, Vec3d(0.0), true}};
    int links = 0;
    // Alternate the two ends so a hatch is centred on its seed.
    while (links < maxLinks_ && (ends[0].open || ends[1].open)) {
      for (int side = 0; side < 2 && links < maxLinks_; ++side) {
        HatchEnd& e = ends[side];
        if (!e.open) continue;
        const int32_t j = extend(e);
        if (j < 0) {
          e.open = false;
          continue;
        }
        attach(side, e.fly, j);
        e.fly = j;
        ++links;
      }
    }
    if (links < std::max(1, s_.minLength)) dissolve(seed);
  }

 private:
  // Picks the next fly from end e, or −1; updates e (eqs. 5.15, 5.16).
  int32_t extend(HatchEnd& e) {
    const size_t i = size_t(e.fly);
    Vec3d d = preferredAt(s_.direction, Vec3d(normal_[i]), at(d1_, i), at(d2_, i), e.dir);
    if (d.lengthSqr() == 0.0) return -1;
    d = corrected(d, e.error, Vec3d(normal_[i]));
    Vec3d seg;
    const int32_t best = closestAlong(i, d.unit(), seg);
    if (best < 0) return -1;
    // Eq. 5.15 as printed, e = d − û, makes eq. 5.16 give d − e = û: the
    // next link repeats this one's deviation. Compensating (the default)
    // takes e = û − d, so the next preferred direction is d + (d − û), the
    // mirror image of this link about d, and the hatch zig-zags about d —
    // what the thesis describes (figure 5.17).
    e.error = s_.errorCorrection == ErrorCorrection::Literal ? d - seg : seg - d;
    // Where the hatch cannot follow (its neighbours used), the error would
    // grow without bound and turn it round; keep it below one link.
    const double el = e.error.length();
    if (el > s_.maxError) e.error *= s_.maxError / el;
    e.dir = seg;
    return best;
  }

  // Eq. 5.16: d_j ← d_j − e_i, in p_j's tangent plane. The corrected d is
  // not normalised again, so the error of the next link includes this one
  // and the error accumulates over the hatch (error diffusion): the mean
  // direction follows d even when every link deviates.
  Vec3d corrected(const Vec3d& d, const Vec3d& error, const Vec3d& ni) const {
    if (s_.errorCorrection == ErrorCorrection::Off || !(error.lengthSqr() > 0.0)) return d;
    const Vec3d c = d - error;
    const Vec3d t = c - ni * c.dot(ni);
    return tangentUnit(t, ni).lengthSqr() > 0.0 ? t : d;
  }

  // The unused neighbour of fly i within the radius whose direction û from
  // i is closest to dUnit and within maxAngle, or −1; *seg gets its û.
  int32_t closestAlong(size_t i, const Vec3d& dUnit, Vec3d& seg) const {
    const Vec3d pi(pos_[i]);
    int32_t best = -1;
    double bestCos = minCos_;
    seg = Vec3d(0.0);
    grid_.forEachNear(pos_[i], [&](uint32_t j, const Vec3f& qf) {
      if (j == i || used_[j]) return;
      if (s_.sameSideOnly && normal_[i].dot(normal_[j]) <= 0.0f) return;
      const Vec3d r = Vec3d(qf) - pi;
      const double l2 = r.lengthSqr();
      if (l2 > r2_ || l2 <= tiny2_) return;
      const Vec3d u = r / std::sqrt(l2);
      const double c = u.dot(dUnit);
      // Ties go to the lower index: the grid visits flies in a fixed order,
      // but say so explicitly.
      if (c > bestCos || (c == bestCos && best >= 0 && int32_t(j) < best)) {
        bestCos = c;
        best = int32_t(j);
        seg = u;
      }
    });
    return best;
  }

  // Links fly j onto the end at `from`: side 0 grows forwards (next), side 1
  // backwards (prev).
  void attach(int side, int32_t from, int32_t j) {
    used_[size_t(j)] = 1;
    members_.push_back(j);
    const int ahead = side == 0 ? 1 : 0;
    link_[size_t(from)][ahead] = j;
    link_[size_t(j)][1 - ahead] = from;
  }

  // A hatch too short: its flies are free again, but its seed is tried only
  // once (and stays alone).
  void dissolve(uint32_t seed) {
    for (int32_t m : members_) {
      used_[size_t(m)] = 0;
      link_[size_t(m)] = LinkPair{-1, -1};
    }
    used_[seed] = 1;
  }

  const LinkSettings& s_;
  const std::vector<Vec3f>& pos_;
  const std::vector<Vec3f>& normal_;
  const std::vector<Vec3f>* d1_;
  const std::vector<Vec3f>* d2_;
  const CellGrid& grid_;
  std::vector<LinkPair>& link_;
  std::vector<uint8_t> used_;
  std::vector<int32_t> members_;  // of the hatch being grown
  const double r2_, tiny2_, minCos_;
  const int maxLinks_;
};

}  // namespace

LinkStats linkHatches(const LinkSettings& s, const std::vector<Vec3f>& pos, const std::vector<Vec3f>& normal,
                      const std::vector<Vec3f>* d1, const std::vector<Vec3f>* d2, const CellGrid& grid,
                      const std::vector<uint32_t>& order, std::vector<LinkPair>& link) {
  HatchGrower grower(s, pos, normal, d1, d2, grid, link);
  for (uint32_t seed : order) grower.grow(seed);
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
  const double sigma = s.sigma;
  const StiffnessFloor floor(s.stiffnessFloor, sigma);
  const PairRepulsion rep = pairRepulsion(grid, pos, normal, i, sigma, s.sameSideOnly, floor, [&](double d) {
    return PairSlope{cotEnergyDerivative(d, sigma), cotEnergySecondDerivative(d, sigma)};
  });
  return rep.stiffness > 0.0 ? rep.v * (s.rate / rep.stiffness) : Vec3d(0.0);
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
      const Vec3d g = stepGradient(vol, p, Vec3d(normal[i]));
      const Vec3d move = tangentPart(linkRulesForce(s, grid, pos, normal, d1, d2, link, i), g);
      mc += moveOnSurface(vol, s, p, g, move, newPos[i], newNormal[i]);
    }
    motion[c] = mc;
  });
  DistributeLinksResult r;
  for (double m : motion) r.meanMotion += m;
  r.meanMotion = n ? r.meanMotion / double(n) : 0.0;
  return r;
}

}  // namespace vf::linking
