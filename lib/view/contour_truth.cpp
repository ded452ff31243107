#include "view/contour_truth.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"

namespace vf {

ContourGrid contourGrid(const Camera& cam, int across) {
  if (across < 16 || across > 16384)
    badInput("contour raster: " + std::to_string(across) + " pixels across; give 16..16384");
  const double w = cam.pageWidth(), h = cam.pageHeight();
  if (!(w > 0) || !(h > 0)) badInput("contour raster: the page has no printable area");
  ContourGrid g;
  g.pixel = std::max(w, h) / double(across);
  g.width = std::max(1, int(std::ceil(w / g.pixel - 1e-9)));
  g.height = std::max(1, int(std::ceil(h / g.pixel - 1e-9)));
  return g;
}

std::vector<uint8_t> coarsenContours(const std::vector<uint8_t>& fine, const ContourGrid& f, const ContourGrid& c) {
  if (fine.size() != f.size()) internalError("contour truth: a fine raster of the wrong size");
  std::vector<uint8_t> out(c.size(), 0);
  const double ratio = f.pixel / c.pixel;
  for (int y = 0; y < f.height; ++y) {
    const int cy = std::min(c.height - 1, int((double(y) + 0.5) * ratio));
    for (int x = 0; x < f.width; ++x)
      if (fine[size_t(y) * size_t(f.width) + size_t(x)]) {
        const int cx = std::min(c.width - 1, int((double(x) + 0.5) * ratio));
        out[size_t(cy) * size_t(c.width) + size_t(cx)] = 1;
      }
  }
  return out;
}

double contourJumpThreshold(const Camera& cam, const ContourGrid& g, double depth, double voxel) {
  // A pixel's footprint on the surface across the view direction, window
  // units: page points / scale, and for perspective grown with the depth
  // as Camera::project shrinks it.
  double footprint = g.pixel / cam.scale();
  if (cam.perspective()) footprint *= std::max(depth, 0.0) / (cam.eye() - cam.target()).length();
  const double c = kContourGrazing;
  return std::max(footprint * std::sqrt(1.0 - c * c) / c, kContourMinJumpVoxels * voxel);
}

std::vector<uint8_t> truthContours(const std::vector<IsoSurfaceTruth::PrimaryHit>& hits, const ContourGrid& g,
                                   const Camera& cam, double voxel) {
  if (hits.size() != g.size())
    internalError("contour truth: " + std::to_string(hits.size()) + " hits for a " + std::to_string(g.width) + "x" +
                  std::to_string(g.height) + " raster");
  std::vector<uint8_t> out(g.size(), 0);
  // Marks the nearer of pixels a and b when the surface is interrupted
  // between them (a miss counts as infinitely far).
  auto pair = [&](size_t a, size_t b) {
    const auto &ha = hits[a], &hb = hits[b];
    const bool ia = std::isfinite(ha.depth), ib = std::isfinite(hb.depth);
    if (!ia && !ib) return;
    const size_t nearI = !ib || (ia && ha.depth <= hb.depth) ? a : b;
    const auto& hn = hits[nearI];
    const auto& hf = nearI == a ? hb : ha;
    const double thr = contourJumpThreshold(cam, g, double(hn.depth), voxel);
    if (std::isfinite(hf.depth) && double(hf.depth) - double(hn.depth) <= thr) return;
    // The far side's ray met the same sheet, refused outside the domain:
    // the cut's edge, not a fold.
    if (std::isfinite(hf.refusedDepth) && std::abs(double(hf.refusedDepth) - double(hn.depth)) <= thr) return;
    out[nearI] = 1;
  };
  const size_t w = size_t(g.width), h = size_t(g.height);
  for (size_t v = 0; v < h; ++v)
    for (size_t u = 0; u < w; ++u) {
      const size_t i = v * w + u;
      if (u + 1 < w) pair(i, i + 1);
      if (v + 1 < h) pair(i, i + w);
    }
  return out;
}

std::vector<uint8_t> rasterisePolylines(const std::vector<ContourPolyline>& lines, const ContourGrid& g) {
  std::vector<uint8_t> out(g.size(), 0);
  // Pixel of a page point; far-off points are clamped well outside the
  // raster so Bresenham's integers cannot overflow, and only the pixels
  // inside are set.
  auto pixelOf = [&](float x) {
    const double p = std::floor(double(x) / g.pixel);
    return long(std::clamp(p, -1e7, 1e7));
  };
  auto set = [&](long u, long v) {
    if (u >= 0 && v >= 0 && u < g.width && v < g.height) out[size_t(v) * size_t(g.width) + size_t(u)] = 1;
  };
  for (const auto& line : lines) {
    if (line.empty()) continue;
    long u0 = pixelOf(line[0][0]), v0 = pixelOf(line[0][1]);
    set(u0, v0);
    for (size_t k = 1; k < line.size(); ++k) {
      const long u1 = pixelOf(line[k][0]), v1 = pixelOf(line[k][1]);
      // Bresenham: 8-connected, one pixel per step along the major axis.
      const long du = std::labs(u1 - u0), dv = -std::labs(v1 - v0);
      const long su = u0 < u1 ? 1 : -1, sv = v0 < v1 ? 1 : -1;
      long err = du + dv, u = u0, v = v0;
      // Segments wholly off the raster by a lot are skipped rather than walked.
      const bool off = (std::max(u0, u1) < 0 || std::min(u0, u1) >= g.width || std::max(v0, v1) < 0 ||
                        std::min(v0, v1) >= g.height);
      while (!off) {
        set(u, v);
        if (u == u1 && v == v1) break;
        const long e2 = 2 * err;
        if (e2 >= dv) {
          err += dv;
          u += su;
        }
        if (e2 <= du) {
          err += du;
          v += sv;
        }
      }
      u0 = u1;
      v0 = v1;
    }
  }
  return out;
}

namespace {

// One row of the squared distance transform (Felzenszwalb & Huttenlocher
// 2012): f sampled at n points, out[q] = min_p (q - p)^2 + f[p].
void edt1d(const double* f, size_t n, double* out, std::vector<int>& vIdx, std::vector<double>& z) {
  const double inf = std::numeric_limits<double>::infinity();
  vIdx.assign(n, 0);
  z.assign(n + 1, 0.0);
  int k = -1;
  for (size_t q = 0; q < n; ++q) {
    if (!std::isfinite(f[q])) continue;
    if (k < 0) {
      k = 0;
      vIdx[0] = int(q);
      z[0] = -inf;
      z[1] = inf;
      continue;
    }
    // The lower envelope's parabolas that the new one hides are dropped;
    // z[0] = -inf stops the loop at the first.
    auto meet = [&](int p) {
      return ((f[q] + double(q) * double(q)) - (f[p] + double(p) * double(p))) / (2.0 * double(q) - 2.0 * double(p));
    };
    double s = meet(vIdx[size_t(k)]);
    while (s <= z[size_t(k)]) {
      --k;
      s = meet(vIdx[size_t(k)]);
    }
    ++k;
    vIdx[size_t(k)] = int(q);
    z[size_t(k)] = s;
    z[size_t(k) + 1] = inf;
  }
  if (k < 0) {
    std::fill(out, out + n, inf);
    return;
  }
  int j = 0;
  for (size_t q = 0; q < n; ++q) {
    while (z[size_t(j) + 1] < double(q)) ++j;
    const double d = double(q) - double(vIdx[size_t(j)]);
    out[q] = d * d + f[vIdx[size_t(j)]];
  }
}

}  // namespace

std::vector<float> distanceTransform(const std::vector<uint8_t>& on, const ContourGrid& g) {
  const size_t w = size_t(g.width), h = size_t(g.height);
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> sq(g.size());
  for (size_t i = 0; i < sq.size(); ++i) sq[i] = on[i] ? 0.0 : inf;
  std::vector<int> vIdx;
  std::vector<double> z, col(h), colOut(h), row(w);
  for (size_t u = 0; u < w; ++u) {
    for (size_t v = 0; v < h; ++v) col[v] = sq[v * w + u];
    edt1d(col.data(), h, colOut.data(), vIdx, z);
    for (size_t v = 0; v < h; ++v) sq[v * w + u] = colOut[v];
  }
  for (size_t v = 0; v < h; ++v) {
    edt1d(sq.data() + v * w, w, row.data(), vIdx, z);
    std::copy(row.begin(), row.end(), sq.begin() + long(v * w));
  }
  std::vector<float> out(g.size());
  for (size_t i = 0; i < out.size(); ++i) out[i] = float(std::sqrt(sq[i]));
  return out;
}

namespace {

// Both rasters' distance transforms and which pixels are near the other.
struct Nearness {
  std::vector<float> toTruth, toDrawn;
};
Nearness nearness(const std::vector<uint8_t>& drawn, const std::vector<uint8_t>& truth, const ContourGrid& g) {
  if (drawn.size() != g.size() || truth.size() != g.size())
    internalError("contour agreement: rasters of different sizes");
  return {distanceTransform(truth, g), distanceTransform(drawn, g)};
}

}  // namespace

ContourAgreement compareContours(const std::vector<uint8_t>& drawn, const std::vector<uint8_t>& truth,
                                 const ContourGrid& g, double tolerance) {
  const Nearness n = nearness(drawn, truth, g);
  ContourAgreement a;
  for (size_t i = 0; i < g.size(); ++i) {
    if (drawn[i]) {
      ++a.drawn;
      a.drawnNearTruth += double(n.toTruth[i]) <= tolerance;
    }
    if (truth[i]) {
      ++a.truth;
      a.truthNearDrawn += double(n.toDrawn[i]) <= tolerance;
    }
  }
  return a;
}

std::vector<uint8_t> disagreementImage(const std::vector<uint8_t>& drawn, const std::vector<uint8_t>& truth,
                                       const ContourGrid& g, double tolerance) {
  const Nearness n = nearness(drawn, truth, g);
  std::vector<uint8_t> rgb(3 * g.size(), 255);
  auto paint = [&](size_t i, uint8_t r, uint8_t gr, uint8_t b) {
    rgb[3 * i] = r;
    rgb[3 * i + 1] = gr;
    rgb[3 * i + 2] = b;
  };
  for (size_t i = 0; i < g.size(); ++i) {
    if (drawn[i]) {
      if (double(n.toTruth[i]) <= tolerance) paint(i, 0, 0, 0);
      else paint(i, 220, 30, 30);
    } else if (truth[i] && !(double(n.toDrawn[i]) <= tolerance)) {
      paint(i, 30, 80, 240);
    }
  }
  return rgb;
}

PathLengths pathLengths(const std::vector<ContourPolyline>& lines) {
  PathLengths out;
  std::vector<double> mm;
  for (const auto& line : lines) {
    double len = 0.0;
    for (size_t k = 1; k < line.size(); ++k)
      len += std::hypot(double(line[k][0]) - double(line[k - 1][0]), double(line[k][1]) - double(line[k - 1][1]));
    mm.push_back(len * 25.4 / 72.0);
    out.totalMm += mm.back();
  }
  out.paths = mm.size();
  if (!mm.empty()) {
    std::sort(mm.begin(), mm.end());
    const size_t m = mm.size() / 2;
    out.medianMm = mm.size() % 2 ? mm[m] : 0.5 * (mm[m - 1] + mm[m]);
  }
  return out;
}

}  // namespace vf
