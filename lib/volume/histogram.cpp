// Histograms, multi-level Otsu, valley finding and the terminal rendering
// behind iso-value suggestions. Thresholds come back in raw units; Otsu works
// on bin indices, which gives the same optimum because the between-class
// variance only scales under an affine change of units.
#include "volume/histogram.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include "core/error.h"
#include "volume/volume.h"

namespace vf {

uint64_t Histogram::total() const {
  uint64_t t = 0;
  for (uint64_t c : counts) t += c;
  return t;
}

namespace {

// Bins n values get(i) over [lo, hi]; see makeHistogram.
template <class Get>
Histogram binned(size_t n, Get get, double lo, double hi, int bins) {
  if (bins < 1) badInput("histogram needs at least one bin, got " + std::to_string(bins));
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi))
    badInput("histogram range must satisfy lo < hi, got " + std::to_string(lo) + " .. " +
             std::to_string(hi));
  Histogram h;
  h.lo = lo;
  h.hi = hi;
  h.counts.assign(size_t(bins), 0);
  const double scale = double(bins) / (hi - lo);
  for (size_t i = 0; i < n; ++i) {
    const double v = get(i);
    if (std::isnan(v)) continue;
    const double t = (v - lo) * scale;
    const int b = t < 0.0 ? 0 : (t >= double(bins) ? bins - 1 : int(t));
    ++h.counts[size_t(b)];
  }
  return h;
}

// See histogramOf.
template <class Get>
Histogram overDataRange(size_t n, Get get, bool integer, int bins) {
  if (bins < 1) badInput("histogram needs at least one bin, got " + std::to_string(bins));
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (size_t i = 0; i < n; ++i) {
    const double v = get(i);
    if (!std::isnan(v)) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  if (!(hi >= lo)) return binned(n, get, 0.0, 1.0, bins);  // no values at all
  if (integer) {
    // Values are integers (a rescale may have made them otherwise; then the
    // alignment is merely cosmetic).
    const double levels = std::floor(hi) - std::floor(lo) + 1.0;
    const double width = std::ceil(levels / bins);
    const int used = int(std::min<double>(bins, std::ceil(levels / width)));
    const double start = std::floor(lo) - 0.5;
    return binned(n, get, start, start + used * width, used);
  }
  if (hi == lo) hi = lo + 1.0;
  return binned(n, get, lo, hi, bins);
}

}  // namespace

Histogram makeHistogram(const std::vector<float>& values, double lo, double hi, int bins) {
  return binned(values.size(), [&](size_t i) { return double(values[i]); }, lo, hi, bins);
}

Histogram histogramOf(const VoxelData& data, int bins) {
  return overDataRange(data.values.size(), [&](size_t i) { return double(data.values[i]); }, isInteger(data.type), bins);
}

Histogram histogramOf(const Volume& volume, int bins) {
  const std::vector<float>& values = volume.dense();
  const auto f = volume.formatRange();
  const double f0 = f[0], span = f[1] - f[0];
  if (!isInteger(volume.type()))
    return overDataRange(values.size(), [&](size_t i) { return f0 + double(values[i]) * span; }, false, bins);
  // The normalised floats carry rounding of about 1e-7 of the format's
  // range (0.004 for int16): snap back to the integers the file stored, or
  // a value would fall on the wrong side of a half-integer bin edge.
  const double snap = std::max(1e-6 * span, 1e-9);
  return overDataRange(values.size(), [&](size_t i) {
    const double v = f0 + double(values[i]) * span, r = std::round(v);
    return std::abs(v - r) <= snap ? r : v;
  }, true, bins);
}

// ---------------------------------------------------------------- Otsu

namespace {

// A threshold inside a run of empty bins scores the same anywhere in the run
// (the classes hold the same voxels), and the search returns its low end.
// The middle of the gap is the better iso-value, so move it there unless
// another threshold shares the gap. Returns a position in bins.
double centreInGap(const Histogram& h, const std::vector<int>& starts, size_t t) {
  const int edge = starts[t], n = h.bins();
  int a = edge, b = edge;  // the gap is bins [a, b)
  while (a > 0 && h.counts[size_t(a - 1)] == 0) --a;
  while (b < n && h.counts[size_t(b)] == 0) ++b;
  if (a == b || a == 0 || b == n) return edge;  // no gap, or it runs off the end
  for (size_t u = 0; u < starts.size(); ++u)
    if (u != t && starts[u] >= a && starts[u] <= b) return edge;
  return 0.5 * (a + b);
}

}  // namespace

std::vector<double> otsuThresholds(const Histogram& h, int count) {
  const int n = h.bins();
  if (count < 1 || count >= n)
    badInput("Otsu needs 1.." + std::to_string(n - 1) + " thresholds for " + std::to_string(n) +
             " bins, got " + std::to_string(count));
  // Prefix sums of weight and first moment, so any class [a, b) is O(1).
  std::vector<double> w(size_t(n) + 1, 0.0), m(size_t(n) + 1, 0.0);
  for (int i = 0; i < n; ++i) {
    w[i + 1] = w[i] + double(h.counts[i]);
    m[i + 1] = m[i] + double(h.counts[i]) * i;
  }
  // Maximising the between-class variance is maximising sum(M_k^2 / W_k).
  auto score = [&](int a, int b) {
    const double wk = w[b] - w[a];
    return wk > 0.0 ? (m[b] - m[a]) * (m[b] - m[a]) / wk : 0.0;
  };
  const int classes = count + 1;
  // best[c][j]: best score for bins [0, j) split into c+1 classes; from[c][j]
  // is where the last of them starts.
  const double none = -std::numeric_limits<double>::infinity();
  std::vector<std::vector<double>> best(classes, std::vector<double>(size_t(n) + 1, none));
  std::vector<std::vector<int>> from(classes, std::vector<int>(size_t(n) + 1, 0));
  for (int j = 1; j <= n; ++j) best[0][j] = score(0, j);
  for (int c = 1; c < classes; ++c)
    for (int j = c + 1; j <= n; ++j)
      for (int i = c; i < j; ++i) {
        const double s = best[c - 1][i] + score(i, j);
        if (s > best[c][j]) {
          best[c][j] = s;
          from[c][j] = i;
        }
      }
  std::vector<int> starts(static_cast<size_t>(count));
  for (int c = classes - 1, j = n; c > 0; --c) {
    j = from[c][j];
    starts[size_t(c - 1)] = j;
  }
  std::vector<double> thresholds;
  for (size_t t = 0; t < starts.size(); ++t)
    thresholds.push_back(h.lo + centreInGap(h, starts, t) * h.binWidth());
  return thresholds;
}

// ---------------------------------------------------------------- valleys

namespace {

// A bin far above everything within two bins of it is padding or a constant
// background, not a tissue: it is levelled to its neighbourhood. Looking two
// bins out keeps combs (data using every other value) intact.
std::vector<double> flattenSpikes(const Histogram& h) {
  const int n = h.bins();
  std::vector<double> c(h.counts.begin(), h.counts.end());
  std::vector<double> out = c;
  for (int i = 0; i < n; ++i) {
    double around = 0.0;
    for (int d = -2; d <= 2; ++d)
      if (d != 0 && i + d >= 0 && i + d < n) around = std::max(around, c[i + d]);
    if (c[i] > 4.0 * around + 4.0) out[i] = around;
  }
  return out;
}

// Log counts smoothed by repeated [1 2 1] passes (a Gaussian of sigma about
// bins/128, at least a bin), so Poisson noise makes no false peaks.
std::vector<double> smoothedLog(const std::vector<double>& counts) {
  const int n = int(counts.size());
  std::vector<double> v(counts.size()), tmp(counts.size());
  for (int i = 0; i < n; ++i) v[i] = std::log1p(counts[i]);
  const double sigma = std::max(1.0, n / 128.0);
  const int passes = int(std::ceil(2.0 * sigma * sigma));
  for (int p = 0; p < passes && n > 1; ++p) {
    for (int i = 0; i < n; ++i) {
      const double l = v[std::max(i - 1, 0)], r = v[std::min(i + 1, n - 1)];
      tmp[i] = 0.25 * l + 0.5 * v[i] + 0.25 * r;
    }
    v.swap(tmp);
  }
  return v;
}

// Height of a peak above the col that separates it from higher ground
// (topographic prominence). A side that runs to the end of the histogram
// without meeting higher ground sets no col; the highest peak is measured
// from the lowest point.
double prominence(const std::vector<double>& v, int peak) {
  const int n = int(v.size());
  double leftMin = v[peak], rightMin = v[peak];
  bool leftHigher = false, rightHigher = false;
  for (int i = peak - 1; i >= 0 && !leftHigher; --i) {
    leftHigher = v[i] > v[peak];
    leftMin = std::min(leftMin, v[i]);
  }
  for (int i = peak + 1; i < n && !rightHigher; ++i) {
    rightHigher = v[i] > v[peak];
    rightMin = std::min(rightMin, v[i]);
  }
  double base;
  if (leftHigher && rightHigher) base = std::max(leftMin, rightMin);
  else if (leftHigher) base = leftMin;
  else if (rightHigher) base = rightMin;
  else base = std::min(leftMin, rightMin);
  return v[peak] - base;
}

std::vector<int> significantPeaks(const std::vector<double>& v) {
  // Half a natural-log unit: the peak holds ~1.65x the voxels of its valley.
  constexpr double kMinProminence = 0.5;
  const int n = int(v.size());
  std::vector<int> peaks;
  for (int i = 0; i < n; ++i) {
    const bool upFromLeft = i == 0 || v[i] > v[i - 1];
    int j = i;
    while (j + 1 < n && v[j + 1] == v[i]) ++j;  // plateau i..j
    const bool downToRight = j == n - 1 || v[j + 1] < v[i];
    if (upFromLeft && downToRight && v[i] > 0.0 && prominence(v, (i + j) / 2) >= kMinProminence)
      peaks.push_back((i + j) / 2);
    i = j;
  }
  return peaks;
}

// The middle of the low ground between two peaks: the run of bins around
// the minimum that lie within a tenth of the valley's depth of it. Partial
// volume between two tissues makes a long flat floor whose exact minimum is
// noise; its middle is the stable choice (and the middle of an empty gap).
int valleyBetween(const std::vector<double>& v, int a, int b) {
  int low = a;
  for (int i = a; i <= b; ++i)
    if (v[i] < v[low]) low = i;
  const double limit = v[low] + 0.1 * (std::min(v[a], v[b]) - v[low]);
  int first = low, last = low;
  while (first > a && v[first - 1] <= limit) --first;
  while (last < b && v[last + 1] <= limit) ++last;
  return (first + last) / 2;
}

}  // namespace

namespace {

struct Valley {
  int bin, left, right;  // the valley and the peaks either side
  double depth;
};

std::vector<Valley> valleysOf(const Histogram& h, int maxCount) {
  if (maxCount < 1 || h.bins() < 3) return {};
  const std::vector<double> v = smoothedLog(flattenSpikes(h));
  const std::vector<int> peaks = significantPeaks(v);
  std::vector<Valley> valleys;
  for (size_t p = 1; p < peaks.size(); ++p) {
    const int bin = valleyBetween(v, peaks[p - 1], peaks[p]);
    valleys.push_back({bin, peaks[p - 1], peaks[p], std::min(v[peaks[p - 1]], v[peaks[p]]) - v[bin]});
  }
  std::stable_sort(valleys.begin(), valleys.end(),
                   [](const Valley& x, const Valley& y) { return x.depth > y.depth; });
  if (int(valleys.size()) > maxCount) valleys.resize(size_t(maxCount));
  std::sort(valleys.begin(), valleys.end(), [](const Valley& x, const Valley& y) { return x.bin < y.bin; });
  return valleys;
}

std::string number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", x);
  return buf;
}

}  // namespace

std::vector<double> histogramValleys(const Histogram& h, int maxCount) {
  std::vector<double> out;
  for (const Valley& x : valleysOf(h, maxCount)) out.push_back(h.binCentre(x.bin));
  return out;
}

double backgroundThreshold(const Histogram& h) {
  const int n = h.bins();
  const double none = std::numeric_limits<double>::quiet_NaN();
  if (n < 8 || h.total() == 0) return none;
  const double c0 = double(h.counts[0]);
  double around = 0;
  for (int d = 1; d <= 2; ++d) around = std::max(around, double(h.counts[size_t(d)]));
  if (!(c0 > 4.0 * around + 4.0) || c0 < 0.1 * double(h.total())) return none;
  // The first tissue peak: the lowest significant peak once the spike is
  // levelled. The valley is sought on the curve with the spike kept, so the
  // background's own slope bounds it from below.
  const std::vector<double> flat = smoothedLog(flattenSpikes(h));
  const std::vector<int> peaks = significantPeaks(flat);
  int first = -1;
  for (int p : peaks)
    if (p >= 2) { first = p; break; }
  if (first < 0) return none;
  std::vector<double> raw(h.counts.begin(), h.counts.end());
  const std::vector<double> v = smoothedLog(raw);
  return h.binCentre(valleyBetween(v, 0, first));
}

namespace {

// The mean of each class the thresholds t (raw units, ascending) cut the
// histogram into; a class with no voxels gets the middle of its range.
std::vector<double> classMeans(const Histogram& h, const std::vector<double>& t) {
  std::vector<double> edges{h.lo};
  edges.insert(edges.end(), t.begin(), t.end());
  edges.push_back(h.hi);
  std::vector<double> means;
  for (size_t c = 0; c + 1 < edges.size(); ++c) {
    double w = 0, m = 0;
    for (int b = 0; b < h.bins(); ++b)
      if (h.binCentre(b) >= edges[c] && h.binCentre(b) < edges[c + 1]) {
        w += double(h.counts[size_t(b)]);
        m += double(h.counts[size_t(b)]) * h.binCentre(b);
      }
    means.push_back(w > 0 ? m / w : 0.5 * (edges[c] + edges[c + 1]));
  }
  return means;
}

// The 4-class Otsu thresholds, each with the means of the classes it splits.
std::vector<IsoSuggestion> otsuSuggestions(const Histogram& h) {
  std::vector<IsoSuggestion> out;
  if (h.bins() < 2 || h.total() == 0) return out;
  const int count = std::min(3, h.bins() - 1);
  const std::vector<double> otsu = otsuThresholds(h, count);
  const std::vector<double> means = classMeans(h, otsu);
  for (size_t k = 0; k < otsu.size(); ++k)
    out.push_back({otsu[k], "Otsu: class " + std::to_string(k + 1) + " | " + std::to_string(k + 2) + " of " +
                                std::to_string(count + 1) + " (means " + number(means[k]) + " | " +
                                number(means[k + 1]) + ")"});
  return out;
}

}  // namespace

double paddingValue(const Histogram& h) {
  const double none = std::numeric_limits<double>::quiet_NaN();
  const int n = h.bins();
  if (n < 8 || h.total() == 0) return none;
  int first = 0;
  while (first < n && h.counts[size_t(first)] == 0) ++first;
  int next = first + 1;
  while (next < n && h.counts[size_t(next)] == 0) ++next;
  if (next >= n || double(h.counts[size_t(first)]) < 0.05 * double(h.total())) return none;
  if (double(next - first - 1) < 0.15 * double(n)) return none;
  return h.binCentre(first);
}

Histogram withoutPadding(const Histogram& h) {
  Histogram out = h;
  if (std::isfinite(paddingValue(h))) {
    size_t first = 0;
    while (out.counts[first] == 0) ++first;
    out.counts[first] = 0;
  }
  return out;
}

std::vector<IsoSuggestion> describeIsoSuggestions(const Histogram& histogram) {
  const Histogram h = withoutPadding(histogram);
  std::vector<IsoSuggestion> out;
  const double tolerance = 0.05 * (h.hi - h.lo);
  auto near = [&](double t) {
    for (const auto& s : out)
      if (std::abs(s.value - t) <= tolerance) return true;
    return false;
  };
  const double bg = backgroundThreshold(h);
  if (std::isfinite(bg))
    out.push_back({bg, "background (" + number(h.binCentre(0)) + ") | tissue: the outer (skin) surface"});
  for (const Valley& x : valleysOf(h, 6)) {
    const double t = h.binCentre(x.bin);
    if (!near(t))
      out.push_back({t, "valley between the peaks at " + number(h.binCentre(x.left)) + " and " + number(h.binCentre(x.right))});
  }
  for (const IsoSuggestion& o : otsuSuggestions(h))
    if (!near(o.value)) out.push_back(o);
  std::sort(out.begin(), out.end(), [](const IsoSuggestion& a, const IsoSuggestion& b) { return a.value < b.value; });
  return out;
}

NamedIsoValues nameIsoValues(const Histogram& h) {
  const Histogram u = withoutPadding(h);
  NamedIsoValues out{std::nullopt, otsuSuggestions(u), describeIsoSuggestions(h), paddingValue(h)};
  if (u.bins() < 2 || u.total() == 0) return out;
  // The background | first tissue boundary: the first Otsu threshold with
  // as many classes as the scan has. Asked for more classes than it has (a
  // CT of air, soft tissue and bone cut into four), Otsu splits its biggest
  // narrow mode in two, and the first two classes' means then lie within a
  // few percent of the range; so four, three, then two classes are tried,
  // and the first whose two lowest classes are 5% of the range apart wins
  // (the four-class one when none is).
  int first = 0, last = u.bins() - 1;
  while (first < last && u.counts[size_t(first)] == 0) ++first;
  while (last > first && u.counts[size_t(last)] == 0) --last;
  const double span = u.binCentre(last) - u.binCentre(first);
  const int most = std::min(4, u.bins());
  int classes = most;
  std::vector<double> t;
  for (int k = most; k >= 2; --k) {
    const std::vector<double> tk = otsuThresholds(u, k - 1);
    if (k == most) t = tk;  // when no class count has its classes apart
    const std::vector<double> mk = classMeans(u, tk);
    if (mk[1] - mk[0] >= 0.05 * span) {
      t = tk;
      classes = k;
      break;
    }
  }
  const std::vector<double> means = classMeans(u, t);
  out.outer = IsoSuggestion{t[0], "Otsu: background | first tissue, class 1 | 2 of " + std::to_string(classes) + " (means " +
                                      number(means[0]) + " | " + number(means[1]) + ")"};
  return out;
}

std::vector<double> suggestIsoValues(const Histogram& h) {
  std::vector<double> out;
  for (const auto& s : describeIsoSuggestions(h)) out.push_back(s.value);
  return out;
}

// ---------------------------------------------------------------- rendering

namespace {

// Fewest decimals (up to 4) that show x exactly, so integer-aligned bins read
// "15.5", not "15.500000".
std::string formatValue(double x) {
  char buf[64];
  for (int d = 0; d <= 4; ++d) {
    const double scale = std::pow(10.0, d);
    if (std::abs(std::round(x * scale) / scale - x) <= 1e-9 * std::max(1.0, std::abs(x))) {
      std::snprintf(buf, sizeof buf, "%.*f", d, x);
      if (std::string(buf) == "-0") return "0";
      if (std::strlen(buf) <= 10) return buf;
      break;
    }
  }
  std::snprintf(buf, sizeof buf, "%.4g", x);
  return buf;
}

std::string padLeft(const std::string& s, size_t width) {
  return s.size() >= width ? s : std::string(width - s.size(), ' ') + s;
}

}  // namespace

std::string renderHistogram(const Histogram& h, int width, int rows) {
  width = std::max(width, 40);
  const int n = h.bins();
  // Equal groups of bins per line, so a line's count is comparable with its
  // neighbours' (only the last line may hold fewer bins).
  const int perRow = (n + std::max(rows, 1) - 1) / std::max(rows, 1);
  rows = (n + perRow - 1) / perRow;
  std::vector<uint64_t> sums(static_cast<size_t>(rows), 0);
  for (int b = 0; b < n; ++b) sums[size_t(b / perRow)] += h.counts[size_t(b)];
  const uint64_t maxCount = *std::max_element(sums.begin(), sums.end());
  const size_t countWidth = std::to_string(maxCount).size();
  constexpr size_t kLabel = 10;
  const int barMax = std::max(1, width - int(kLabel + 2 + 1 + countWidth));
  // Bars span the top four decades: enough to show thin tissues next to a
  // background holding most of the voxels, without flattening the valleys.
  const double floor = std::max(1.0, double(maxCount) * 1e-4);
  const double span = std::log(std::max(double(maxCount), 1.0) / floor);

  std::string out = padLeft("value", kLabel) + "  voxels (log scale, 4 decades), " +
                    std::to_string(n) + " bins";
  out = out.substr(0, size_t(width)) + "\n";
  for (int r = 0; r < rows; ++r) {
    int bar = 0;
    if (sums[r] > 0) {
      const double f = span > 0.0 ? std::log(std::max(double(sums[r]), floor) / floor) / span : 1.0;
      bar = std::max(1, int(std::lround(barMax * f)));
    }
    const double start = h.lo + double(r) * perRow * h.binWidth();
    out += padLeft(formatValue(start), kLabel) + " |" + std::string(size_t(bar), '#') +
           std::string(size_t(barMax - bar), ' ') + " " +
           padLeft(std::to_string(sums[r]), countWidth) + "\n";
  }
  return out;
}

}  // namespace vf
