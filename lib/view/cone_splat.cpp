#include "view/cone_splat.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>

#include "core/error.h"
#include "core/parallel.h"

namespace vf {

namespace {

constexpr int kMaxBuffer = 16384;
constexpr int kMaxTriangles = 64;
constexpr uint64_t kEmpty = ~uint64_t(0);

// The camera's projection straight to buffer pixels, in float. The formulas
// are Camera::project's, so an apex lands in the pixel holding
// cam.project(p) scaled to the buffer; repeating them here lets the compiler
// inline them for the nine-odd vertices of every cone.
struct Projector {
  Vec3f eye, right, up, fwd, toEye;
  float cx = 0, cy = 0, sx = 0, sy = 0, dist = 0;
  bool perspective = false;
  int width = 0, height = 0;

  Projector(const Camera& cam, int w, int h) : width(w), height(h) {
    eye = Vec3f(cam.eye());
    right = Vec3f(cam.right());
    up = Vec3f(cam.up());
    fwd = Vec3f(cam.forward());
    toEye = -fwd;
    perspective = cam.perspective();
    dist = float((cam.eye() - cam.target()).length());
    cx = 0.5f * float(w);
    cy = 0.5f * float(h);
    sx = float(cam.scale() * double(w) / cam.pageWidth());
    sy = float(cam.scale() * double(h) / cam.pageHeight());
  }
  Vec3f eyeDir(const Vec3f& p) const {
    if (!perspective) return toEye;
    Vec3f e = eye - p;
    const float len = e.length();
    return len > 0 ? e * (1.0f / len) : toEye;
  }
  // Camera coordinates (x right, y up, z = depth) of a point relative to the eye.
  void camera(const Vec3f& p, float& x, float& y, float& z) const {
    const Vec3f d = p - eye;
    x = d.dot(right);
    y = d.dot(up);
    z = d.dot(fwd);
  }
  void pixel(float x, float y, float z, float& px, float& py) const {
    const float q = perspective ? dist / z : 1.0f;
    px = cx + x * q * sx;
    py = cy - y * q * sy;
  }
};

struct SetGeometry {
  float r = 0, l = 0;
  // No cone vertex lies farther than this from its apex, and a perspective
  // particle nearer the eye than it (plus a hair) counts as behind the eye.
  float reach = 0, nearDepth = 0;
  int k = 0;
  std::array<float, kMaxTriangles + 1> sinT{}, cosT{};
};

// Any unit vector perpendicular to unit e; used when n ∥ e, where the disc
// faces the eye and every in-plane axis is as good as another.
template <typename V>
V perpendicular(const V& e) {
  const auto ax = std::abs(e[0]), ay = std::abs(e[1]), az = std::abs(e[2]);
  const V axis = (ax <= ay && ax <= az) ? V(1, 0, 0) : (ay <= az ? V(0, 1, 0) : V(0, 0, 1));
  V a = e.cross(axis);
  a.normalize();
  return a;
}

struct Vertex { float x, y, z; };

inline float edge(const Vertex& a, const Vertex& b, float px, float py) {
  return (b.x - a.x) * (py - a.y) - (b.y - a.y) * (px - a.x);
}

inline int clampedCeil(float v, int lo, int hi) {
  if (!(v > float(lo))) return lo;  // also NaN
  if (v > float(hi)) return hi + 1;
  return int(std::ceil(v));
}
inline int clampedFloor(float v, int lo, int hi) {
  if (!(v < float(hi))) return hi;
  if (v < float(lo)) return lo - 1;
  return int(std::floor(v));
}

// The part of the page's buffer any cone of a pass can touch: pixels outside
// it are never drawn, so it is all that is cleared, drawn and scanned (a
// subject filling a third of the page costs a third of the buffer).
struct Window {
  int x0 = 0, y0 = 0, width = 0, height = 0;
  size_t index(int x, int y) const { return size_t(y - y0) * size_t(width) + size_t(x - x0); }
  size_t size() const { return size_t(width) * size_t(height); }
};

// Writes into rows [row0, row1) of the window's buffer; the caller owns them.
class BandRaster {
 public:
  BandRaster(uint64_t* buf, const Window& win, int row0, int row1)
      : buf_(buf), win_(win), x0_(win.x0), x1_(win.x0 + win.width - 1), r0_(row0), r1_(row1) {}

  // Nonnegative floats order like their bit patterns, so (depth, id) packs
  // into one integer whose minimum is the nearest cone, ties to the smaller id.
  void plot(int x, int y, float z, uint32_t id) {
    const float zz = z > 0.0f ? z : 0.0f;
    uint32_t bits;
    std::memcpy(&bits, &zz, 4);
    const uint64_t key = (uint64_t(bits) << 32) | id;
    uint64_t& slot = buf_[win_.index(x, y)];
    if (key < slot) slot = key;
  }

  // v[0] apex, v[1..k] base, v[k+1] = v[1]. The apex pixel is always
  // claimed so a cone that covers no pixel centre still shows its particle.
  void cone(const Vertex* v, int k, int apexX, int apexY, uint32_t id) {
    if (apexY >= r0_ && apexY < r1_) plot(apexX, apexY, v[0].z, id);
    float minx = v[0].x, maxx = minx, miny = v[0].y, maxy = miny;
    for (int j = 1; j <= k; ++j) {
      minx = std::min(minx, v[j].x);
      maxx = std::max(maxx, v[j].x);
      miny = std::min(miny, v[j].y);
      maxy = std::max(maxy, v[j].y);
    }
    // Pixel centres x + 0.5 inside the box, clipped to the band.
    const int x0 = clampedCeil(minx - 0.5f, x0_, x1_), x1 = clampedFloor(maxx - 0.5f, x0_, x1_);
    const int y0 = clampedCeil(miny - 0.5f, r0_, r1_ - 1), y1 = clampedFloor(maxy - 0.5f, r0_, r1_ - 1);
    if (x0 > x1 || y0 > y1) return;
    for (int j = 1; j <= k; ++j) triangle(v[0], v[j], v[j + 1], x0, x1, y0, y1, id);
  }

 private:
  // Pixel-centre sampling with inclusive edges: a centre on an edge shared by
  // two fan triangles is drawn twice with the same id, and one on an edge
  // between cones goes to the nearer, so no fill rule is needed. Every
  // centre is tested from the vertices alone, never incrementally from the
  // band's first row, so the outcome does not depend on where bands split.
  void triangle(const Vertex& a, Vertex b, Vertex c, int cx0, int cx1, int cy0, int cy1, uint32_t id) {
    float area = edge(a, b, c.x, c.y);
    if (!(area != 0.0f)) return;
    if (area < 0.0f) {
      std::swap(b, c);
      area = -area;
    }
    const int x0 = std::max(cx0, clampedCeil(std::min({a.x, b.x, c.x}) - 0.5f, x0_, x1_));
    const int x1 = std::min(cx1, clampedFloor(std::max({a.x, b.x, c.x}) - 0.5f, x0_, x1_));
    const int y0 = std::max(cy0, clampedCeil(std::min({a.y, b.y, c.y}) - 0.5f, r0_, r1_ - 1));
    const int y1 = std::min(cy1, clampedFloor(std::max({a.y, b.y, c.y}) - 0.5f, r0_, r1_ - 1));
    if (x0 > x1 || y0 > y1) return;
    const float inv = 1.0f / area;
    // Near edge-on discs the fan's triangles are slivers whose barycentric
    // weights round badly; clamping keeps a sliver from claiming a pixel at
    // a depth in front of its own apex.
    const float zlo = std::min({a.z, b.z, c.z}), zhi = std::max({a.z, b.z, c.z});
    for (int y = y0; y <= y1; ++y) {
      const float py = float(y) + 0.5f;
      for (int x = x0; x <= x1; ++x) {
        const float px = float(x) + 0.5f;
        const float wa = edge(b, c, px, py), wb = edge(c, a, px, py), wc = edge(a, b, px, py);
        if (wa >= 0.0f && wb >= 0.0f && wc >= 0.0f)
          plot(x, y, std::clamp((wa * a.z + wb * b.z + wc * c.z) * inv, zlo, zhi), id);
      }
    }
  }

  uint64_t* buf_;
  Window win_;
  int x0_, x1_, r0_, r1_;
};

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

void validate(const std::vector<SplatSet>& sets, const SplatOptions& opt) {
  if (opt.width < 1 || opt.width > kMaxBuffer || opt.height < 1 || opt.height > kMaxBuffer)
    badInput("ID buffer size must be 1.." + std::to_string(kMaxBuffer) + " pixels a side, got " +
             std::to_string(opt.width) + "x" + std::to_string(opt.height));
  uint64_t total = 0;
  for (size_t s = 0; s < sets.size(); ++s) {
    const SplatSet& set = sets[s];
    const std::string which = "splat set " + std::to_string(s);
    if (!set.position || !set.normal) badInput(which + " has no positions or normals");
    if (set.position->size() != set.normal->size())
      badInput(which + " has " + std::to_string(set.position->size()) + " positions but " +
               std::to_string(set.normal->size()) + " normals");
    if (!(set.cone.radius > 0.0) || !std::isfinite(set.cone.radius))
      badInput(which + ": cone radius must be > 0, got " + fmt(set.cone.radius));
    if (!(set.cone.length >= 0.0) || !std::isfinite(set.cone.length))
      badInput(which + ": cone length must be >= 0, got " + fmt(set.cone.length));
    if (!(set.cone.slack >= 0.0) || !std::isfinite(set.cone.slack))
      badInput(which + ": cone depth slack must be >= 0, got " + fmt(set.cone.slack));
    if (set.cone.triangles < 3 || set.cone.triangles > kMaxTriangles)
      badInput(which + ": cone triangles must be 3.." + std::to_string(kMaxTriangles) + ", got " +
               std::to_string(set.cone.triangles));
    total += set.position->size();
  }
  if (total >= uint64_t(kNoId)) badInput("too many particles for one ID buffer: " + std::to_string(total));
}

// Per-particle results of the culling pass, indexed by global id.
struct Prepared {
  std::vector<SetGeometry> geom;
  std::vector<size_t> offset;          // first global id per set, then the total
  std::vector<uint8_t> drawable;       // front-facing, in front of the eye, apex on the buffer
  std::vector<std::array<uint16_t, 2>> rows;  // rows the cone may touch (drawable only)
  std::vector<std::array<uint16_t, 2>> cols;  // and columns
  std::vector<uint32_t> apexPixel;     // buffer index of the apex (drawable only)
  std::vector<float> apexDepth;
  std::vector<float> slack;            // per set
};

// The per-set constants of its cones: the fan's sines and cosines and how
// far a cone reaches from its apex.
SetGeometry setGeometry(const ConeShape& cone, double camDist) {
  SetGeometry g;
  g.r = float(cone.radius);
  g.l = float(cone.length);
  g.k = cone.triangles;
  g.reach = float(std::sqrt(cone.radius * cone.radius + cone.length * cone.length));
  g.nearDepth = float(1.001 * g.reach + 1e-6 * camDist);
  for (int j = 0; j <= g.k; ++j) {
    const double t = 2.0 * M_PI * double(j % g.k) / double(g.k);
    g.sinT[size_t(j)] = float(std::sin(t));
    g.cosT[size_t(j)] = float(std::cos(t));
  }
  return g;
}

// Culls set s into out (drawable, rows, apex); returns the smallest global
// id of its particles behind a perspective eye, or `total` when none is.
// Without `geometry` only `drawable` is filled: the candidates of a walk
// that draws no cones.
size_t cullSet(const SplatSet& set, size_t s, const Projector& P, int threads, size_t total, Prepared& out,
               bool geometry) {
  const auto& pos = *set.position;
  const auto& nor = *set.normal;
  const SetGeometry& g = out.geom[s];
  const size_t off = out.offset[s];
  const size_t n = pos.size();
  const float w = float(P.width), h = float(P.height);
  const int chunks = std::max(1, threads) * 4;
  std::vector<size_t> firstBehind(size_t(chunks), total);
  parallelChunks(n, threads, size_t(chunks), [&](size_t c, size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      const Vec3f& p = pos[i];
      float x, y, z;
      P.camera(p, x, y, z);
      if (!std::isfinite(z)) continue;
      if (!(z > g.nearDepth)) {
        if (P.perspective && firstBehind[c] == total) firstBehind[c] = off + i;
        continue;
      }
      const Vec3f e = P.eyeDir(p);
      if (!(nor[i].dot(e) > 0.0f)) continue;
      float px, py;
      P.pixel(x, y, z, px, py);
      if (!(px >= 0.0f && px < w && py >= 0.0f && py < h)) continue;
      out.drawable[off + i] = 1;
      if (!geometry) continue;
      // Rows the cone can reach. Under perspective an offset o from the
      // apex moves the image row by at most s·d·|o|·(1 + |y/z|) / (z − |o|).
      float reach = g.reach * P.sy, across = g.reach * P.sx;
      if (P.perspective) {
        reach *= P.dist * (1.0f + std::abs(y / z)) / (z - g.reach);
        across *= P.dist * (1.0f + std::abs(x / z)) / (z - g.reach);
      }
      const float lo = std::max(0.0f, py - reach - 1.0f), hi = std::min(h - 1.0f, py + reach + 1.0f);
      out.rows[off + i] = {uint16_t(lo), uint16_t(hi)};
      out.cols[off + i] = {uint16_t(std::max(0.0f, px - across - 1.0f)), uint16_t(std::min(w - 1.0f, px + across + 1.0f))};
      out.apexPixel[off + i] = uint32_t(int(py)) * uint32_t(P.width) + uint32_t(int(px));
      out.apexDepth[off + i] = z;
    }
  });
  size_t behind = total;
  for (size_t f : firstBehind) behind = std::min(behind, f);
  return behind;
}

// The error for a perspective eye inside the data, naming the first
// particle behind it and the camera distance that would put all in front.
[[noreturn]] void eyeInsideData(const std::vector<SplatSet>& sets, const Camera& cam, const Prepared& pr,
                                size_t behind, double camDist) {
  size_t s = 0;
  while (pr.offset[s + 1] <= behind) ++s;
  const Vec3f p = (*sets[s].position)[behind - pr.offset[s]];
  // The eye sits `distance` from the window centre along −forward; every
  // particle is in front once distance exceeds its near depth minus its
  // depth relative to the centre.
  double need = 0.0;
  for (size_t t = 0; t < sets.size(); ++t)
    for (const auto& q : *sets[t].position) {
      const double rel = (Vec3d(q) - cam.target()).dot(cam.forward());
      if (std::isfinite(rel)) need = std::max(need, double(pr.geom[t].nearDepth) - rel);
    }
  badInput("the eye is inside the data: particle at (" + fmt(p[0]) + ", " + fmt(p[1]) + ", " + fmt(p[2]) +
           ") lies behind the eye; move the camera farther (distance > " + fmt(need) + ", now " + fmt(camDist) +
           ")");
}

Prepared prepare(const std::vector<SplatSet>& sets, const Camera& cam, const Projector& P, int threads,
                 bool geometry = true) {
  Prepared out;
  out.offset.push_back(0);
  for (const auto& s : sets) out.offset.push_back(out.offset.back() + s.position->size());
  const size_t total = out.offset.back();
  out.drawable.assign(total, 0);
  if (geometry) {
    out.rows.resize(total);
    out.cols.resize(total);
    out.apexPixel.resize(total);
    out.apexDepth.resize(total);
  }
  const double camDist = (cam.eye() - cam.target()).length();
  for (const auto& s : sets) {
    out.geom.push_back(setGeometry(s.cone, camDist));
    out.slack.push_back(float(s.cone.slack));
  }
  size_t behind = total;  // smallest global id behind a perspective eye
  for (size_t s = 0; s < sets.size(); ++s)
    behind = std::min(behind, cullSet(sets[s], s, P, threads, total, out, geometry));
  if (behind < total) eyeInsideData(sets, cam, out, behind, camDist);
  return out;
}

// The window the cones of particles with mask[g] == want can touch; empty
// (0 × 0) when there are none.
Window passWindow(const Prepared& pr, const uint8_t* mask, uint8_t want) {
  int x0 = std::numeric_limits<int>::max(), y0 = x0, x1 = -1, y1 = -1;
  for (size_t g = 0; g < pr.drawable.size(); ++g)
    if (mask[g] == want) {
      x0 = std::min(x0, int(pr.cols[g][0]));
      x1 = std::max(x1, int(pr.cols[g][1]));
      y0 = std::min(y0, int(pr.rows[g][0]));
      y1 = std::max(y1, int(pr.rows[g][1]));
    }
  if (x1 < 0) return {};
  return {x0, y0, x1 - x0 + 1, y1 - y0 + 1};
}

// Splits the window's rows into one band per thread holding about equal
// numbers of active cones, so the threads finish together.
std::vector<int> bandEdges(const Prepared& pr, const uint8_t* mask, uint8_t want, const Window& win, int threads) {
  std::vector<int> edges{win.y0};
  const int end = win.y0 + win.height;
  if (threads > 1) {
    std::vector<size_t> perRow(size_t(win.height), 0);
    size_t active = 0;
    for (size_t g = 0; g < pr.drawable.size(); ++g)
      if (mask[g] == want) {
        ++perRow[(size_t(pr.rows[g][0]) + pr.rows[g][1]) / 2 - size_t(win.y0)];
        ++active;
      }
    size_t seen = 0;
    int band = 1;
    for (int y = 0; y < win.height && band < threads; ++y) {
      seen += perRow[size_t(y)];
      while (band < threads && seen * size_t(threads) >= active * size_t(band)) {
        edges.push_back(win.y0 + y + 1);
        ++band;
      }
    }
    while (int(edges.size()) < threads) edges.push_back(end);
  }
  edges.push_back(end);
  return edges;
}

// Draws the cones of particles with mask[g] == want into the pass's window
// of buf. Each band clears its own rows first, so the clearing (and a new
// buffer's first touch) is spread over the threads too.
void drawPass(const std::vector<SplatSet>& sets, const Prepared& pr, const Projector& P, const uint8_t* mask,
              uint8_t want, int threads, SplatScratch& buf, Window& win, std::vector<int>& edges) {
  win = passWindow(pr, mask, want);
  uint64_t* data = buf.reserve(win.size());
  edges = bandEdges(pr, mask, want, win, threads);
  const size_t bands = edges.size() - 1;
  parallelChunks(bands, threads, bands, [&](size_t band, size_t, size_t) {
    const int r0 = edges[band], r1 = edges[band + 1];
    if (r0 >= r1) return;
    std::fill(data + win.index(win.x0, r0), data + win.index(win.x0, r1), kEmpty);
    BandRaster raster(data, win, r0, r1);
    Vertex v[kMaxTriangles + 2];
    for (size_t s = 0; s < sets.size(); ++s) {
      const auto& pos = *sets[s].position;
      const auto& nor = *sets[s].normal;
      const SetGeometry& g = pr.geom[s];
      const size_t off = pr.offset[s], n = pos.size();
      for (size_t i = 0; i < n; ++i) {
        const size_t id = off + i;
        if (mask[id] != want) continue;
        const auto& rows = pr.rows[id];
        if (int(rows[1]) < r0 || int(rows[0]) >= r1) continue;
        const Vec3f p = pos[i], nn = nor[i];
        const Vec3f e = P.eyeDir(p);
        const float c = std::min(nn.dot(e), 1.0f);
        // Eqs 5.1–5.3: unit axes of the disc's projected ellipse, with
        // semi-axes r along n×e and r·(n·e) along e×(n×e).
        Vec3f a = nn.cross(e);
        const float al = a.length();
        a = al > 1e-6f ? a * (1.0f / al) : perpendicular(e);
        const Vec3f b = e.cross(a);
        const Vec3f ra = a * g.r, rb = b * (g.r * c), le = e * (-g.l);
        float ax, ay, az;
        P.camera(p, ax, ay, az);
        const float rax = ra.dot(P.right), ray = ra.dot(P.up), raz = ra.dot(P.fwd);
        const float rbx = rb.dot(P.right), rby = rb.dot(P.up), rbz = rb.dot(P.fwd);
        const float lx = le.dot(P.right) + ax, ly = le.dot(P.up) + ay, lz = le.dot(P.fwd) + az;
        P.pixel(ax, ay, az, v[0].x, v[0].y);
        v[0].z = az;
        // Eq. 5.4 in camera coordinates: c(θ) = p + sinθ·r_i + cosθ·r'_i − l·e.
        for (int j = 0; j < g.k; ++j) {
          const float sn = g.sinT[size_t(j)], cs = g.cosT[size_t(j)];
          const float x = lx + sn * rax + cs * rbx, y = ly + sn * ray + cs * rby, z = lz + sn * raz + cs * rbz;
          Vertex& out = v[j + 1];
          P.pixel(x, y, z, out.x, out.y);
          out.z = z;
        }
        v[g.k + 1] = v[1];
        raster.cone(v, g.k, int(v[0].x), int(v[0].y), uint32_t(id));
      }
    }
  });
}

}  // namespace

void coneBase(const Vec3d& p, const Vec3d& n, const Vec3d& e, const ConeShape& c, std::vector<Vec3d>& out) {
  out.clear();
  const int k = std::clamp(c.triangles, 3, kMaxTriangles);
  Vec3d a = n.cross(e);
  const double al = a.length();
  a = al > 1e-12 ? a / al : perpendicular(e);
  const Vec3d ri = a * c.radius;                  // eq. 5.1
  Vec3d b = e.cross(ri);
  b.normalize();
  const Vec3d rpi = b * (c.radius * n.dot(e));    // eqs 5.2, 5.3
  for (int j = 0; j < k; ++j) {
    const double t = 2.0 * M_PI * double(j) / double(k);
    out.push_back(p + ri * std::sin(t) + rpi * std::cos(t) - e * c.length);  // eq. 5.4
  }
}

namespace {

void copyDepths(const uint64_t* data, const Window& win, int width, int height, IdBuffer& out) {
  out.width = width;
  out.height = height;
  out.id.clear();
  out.depth.assign(size_t(width) * size_t(height), std::numeric_limits<float>::infinity());
  for (int y = win.y0; y < win.y0 + win.height; ++y)
    for (int x = win.x0; x < win.x0 + win.width; ++x) {
      const uint64_t key = data[win.index(x, y)];
      if (key == kEmpty) continue;
      const uint32_t bits = uint32_t(key >> 32);
      std::memcpy(&out.depth[size_t(y) * size_t(width) + size_t(x)], &bits, 4);
    }
}

}  // namespace

std::vector<std::vector<uint8_t>> splatVisibility(const std::vector<SplatSet>& sets, const Camera& cam,
                                                  const SplatOptions& opt) {
  validate(sets, opt);
  if (opt.layers < 1 || opt.layers > 254)
    badInput("peeling layers must be 1..254, got " + std::to_string(opt.layers));
  const int threads = resolveThreads(opt.threads);
  const Projector P(cam, opt.width, opt.height);
  const Prepared pr = prepare(sets, cam, P, threads);

  // Drawable particles wait as kOccludedDeeper until a pass finds them.
  std::vector<uint8_t> label(pr.drawable.size(), kNotDrawn);
  size_t waiting = 0;
  for (size_t g = 0; g < label.size(); ++g)
    if (pr.drawable[g]) {
      label[g] = kOccludedDeeper;
      ++waiting;
    }
  SplatScratch own;
  SplatScratch& buf = opt.scratch ? *opt.scratch : own;
  Window win;
  std::vector<int> edges;
  std::vector<std::atomic<uint8_t>> seen(label.size());
  for (int pass = 1; pass <= opt.layers && waiting > 0; ++pass) {
    drawPass(sets, pr, P, label.data(), kOccludedDeeper, threads, buf, win, edges);
    const uint64_t* data = buf.data();
    if (pass == 1 && opt.firstPass) copyDepths(data, win, opt.width, opt.height, *opt.firstPass);
    for (auto& s : seen) s.store(0, std::memory_order_relaxed);
    // Bands scan their own rows; a fly seen in two bands is marked twice
    // with the same value, so relaxed stores suffice.
    const size_t bands = edges.size() - 1;
    parallelChunks(bands, threads, bands, [&](size_t band, size_t, size_t) {
      const uint64_t* b = data + win.index(win.x0, edges[band]);
      const uint64_t* e = data + win.index(win.x0, edges[band + 1]);
      for (; b < e; ++b)
        if (*b != kEmpty) seen[size_t(uint32_t(*b))].store(1, std::memory_order_relaxed);
    });
    for (size_t set = 0; set < sets.size(); ++set) {
      const float slack = pr.slack[set];
      for (size_t g = pr.offset[set]; g < pr.offset[set + 1]; ++g) {
        if (label[g] != kOccludedDeeper) continue;
        bool visible = seen[g].load(std::memory_order_relaxed) != 0;
        if (!visible && slack > 0.0f) {
          // Every waiting fly's apex lies in the pass's window.
          const int px = int(pr.apexPixel[g] % uint32_t(P.width)), py = int(pr.apexPixel[g] / uint32_t(P.width));
          const uint32_t bits = uint32_t(data[win.index(px, py)] >> 32);
          float nearest;
          std::memcpy(&nearest, &bits, 4);
          visible = pr.apexDepth[g] <= nearest + slack;
        }
        if (visible) {
          label[g] = uint8_t(pass);
          --waiting;
        }
      }
    }
  }
  std::vector<std::vector<uint8_t>> out(sets.size());
  for (size_t s = 0; s < sets.size(); ++s)
    out[s].assign(label.begin() + long(pr.offset[s]), label.begin() + long(pr.offset[s + 1]));
  return out;
}

std::vector<std::vector<uint8_t>> facingFlies(const std::vector<SplatSet>& sets, const Camera& cam,
                                              const SplatOptions& opt) {
  validate(sets, opt);
  const Projector P(cam, opt.width, opt.height);
  const Prepared pr = prepare(sets, cam, P, resolveThreads(opt.threads), false);
  std::vector<std::vector<uint8_t>> out(sets.size());
  for (size_t s = 0; s < sets.size(); ++s)
    out[s].assign(pr.drawable.begin() + long(pr.offset[s]), pr.drawable.begin() + long(pr.offset[s + 1]));
  return out;
}

IdBuffer rasteriseCones(const std::vector<SplatSet>& sets, const std::vector<std::vector<uint8_t>>* include,
                        const Camera& cam, const SplatOptions& opt) {
  validate(sets, opt);
  if (include) {
    if (include->size() != sets.size())
      badInput("include has " + std::to_string(include->size()) + " sets, expected " + std::to_string(sets.size()));
    for (size_t s = 0; s < sets.size(); ++s)
      if ((*include)[s].size() != sets[s].position->size())
        badInput("include for splat set " + std::to_string(s) + " has " + std::to_string((*include)[s].size()) +
                 " entries, expected " + std::to_string(sets[s].position->size()));
  }
  const int threads = resolveThreads(opt.threads);
  const Projector P(cam, opt.width, opt.height);
  const Prepared pr = prepare(sets, cam, P, threads);
  std::vector<uint8_t> mask = pr.drawable;
  if (include)
    for (size_t s = 0; s < sets.size(); ++s)
      for (size_t i = 0; i < (*include)[s].size(); ++i)
        if (!(*include)[s][i]) mask[pr.offset[s] + i] = 0;
  SplatScratch buf;
  Window win;
  std::vector<int> edges;
  drawPass(sets, pr, P, mask.data(), 1, threads, buf, win, edges);

  IdBuffer out;
  out.width = opt.width;
  out.height = opt.height;
  out.id.assign(size_t(opt.width) * size_t(opt.height), kNoId);
  out.depth.assign(out.id.size(), std::numeric_limits<float>::infinity());
  for (int y = win.y0; y < win.y0 + win.height; ++y)
    for (int x = win.x0; x < win.x0 + win.width; ++x) {
      const uint64_t key = buf.data()[win.index(x, y)];
      if (key == kEmpty) continue;
      const size_t i = size_t(y) * size_t(opt.width) + size_t(x);
      out.id[i] = uint32_t(key);
      const uint32_t bits = uint32_t(key >> 32);
      std::memcpy(&out.depth[i], &bits, 4);
    }
  return out;
}

}  // namespace vf
