// Histograms: binning, integer alignment, multi-level Otsu (checked against
// brute force), valleys, iso-value suggestions on the head phantom, and that
// the terminal rendering fits 80 columns.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "test_support.h"
#include "volume/histogram.h"
#include "volume/phantom.h"

namespace vf {
namespace {

// A histogram over 0..256 (one bin per unit) with Gaussian modes
// {centre, sigma, voxels} plus an optional flat floor.
Histogram modes(const std::vector<std::array<double, 3>>& peaks, double floor = 0.0) {
  Histogram h;
  h.lo = 0.0;
  h.hi = 256.0;
  h.counts.assign(256, 0);
  for (int i = 0; i < 256; ++i) {
    double c = floor;
    for (const auto& p : peaks)
      c += p[2] / (p[1] * 2.5066282746) * std::exp(-0.5 * std::pow((i + 0.5 - p[0]) / p[1], 2));
    h.counts[i] = uint64_t(std::llround(c));
  }
  return h;
}

bool anyIn(const std::vector<double>& xs, double lo, double hi) {
  for (double x : xs)
    if (x > lo && x < hi) return true;
  return false;
}

std::string join(const std::vector<double>& xs) {
  std::ostringstream s;
  for (double x : xs) s << x << " ";
  return s.str();
}

TEST(Histogram, CountsValuesAndClampsOutliers) {
  const float nan = std::nanf("");
  const Histogram h = makeHistogram({0.0f, 0.5f, 1.0f, 9.99f, 10.0f, -5.0f, 20.0f, nan}, 0, 10, 10);
  ASSERT_EQ(h.bins(), 10);
  EXPECT_EQ(h.counts[0], 3u);
  EXPECT_EQ(h.counts[1], 1u);
  EXPECT_EQ(h.counts[9], 3u);
  EXPECT_EQ(h.total(), 7u) << "NaN is skipped";
  EXPECT_DOUBLE_EQ(h.binWidth(), 1.0);
  EXPECT_DOUBLE_EQ(h.binCentre(3), 3.5);
  EXPECT_DOUBLE_EQ(h.binEdge(3), 4.0);
}

TEST(Histogram, RejectsBadArguments) {
  test::expectBadInput([] { makeHistogram({1.0f}, 0, 1, 0); }, {"bin"});
  test::expectBadInput([] { makeHistogram({1.0f}, 2, 1, 8); }, {"lo < hi"});
  const Histogram h = modes({{100, 10, 1000}});
  test::expectBadInput([&] { otsuThresholds(h, 0); }, {"Otsu"});
  test::expectBadInput([&] { otsuThresholds(h, 256); }, {"Otsu"});
}

TEST(Histogram, IntegerDataGetsBinsCentredOnValues) {
  VoxelData v;
  v.type = ScalarType::UInt8;
  for (int i = 0; i < 256; ++i) v.values.push_back(float(i));
  Histogram h = histogramOf(v);
  EXPECT_EQ(h.bins(), 256);
  EXPECT_DOUBLE_EQ(h.lo, -0.5);
  EXPECT_DOUBLE_EQ(h.hi, 255.5);
  for (uint64_t c : h.counts) EXPECT_EQ(c, 1u);

  // 1001 levels into at most 256 bins: 4 values per bin, 251 bins.
  v.type = ScalarType::UInt16;
  v.values.clear();
  for (int i = 0; i <= 1000; ++i) v.values.push_back(float(i));
  h = histogramOf(v);
  EXPECT_EQ(h.bins(), 251);
  EXPECT_DOUBLE_EQ(h.binWidth(), 4.0);
  for (int b = 0; b < 250; ++b) EXPECT_EQ(h.counts[b], 4u);
  EXPECT_EQ(h.counts[250], 1u);

  v.type = ScalarType::Float32;
  v.values = {0.25f, 0.75f};
  h = histogramOf(v, 2);
  EXPECT_DOUBLE_EQ(h.lo, 0.25);
  EXPECT_DOUBLE_EQ(h.hi, 0.75);
  EXPECT_EQ(h.counts[0], 1u);
  EXPECT_EQ(h.counts[1], 1u);
}

TEST(Histogram, OtsuSplitsBimodalBetweenTheModes) {
  const Histogram h = modes({{60, 8, 50000}, {180, 12, 20000}});
  const std::vector<double> t = otsuThresholds(h, 1);
  ASSERT_EQ(t.size(), 1u);
  EXPECT_GT(t[0], 90.0);
  EXPECT_LT(t[0], 150.0);
}

TEST(Histogram, OtsuFindsSeveralThresholds) {
  const Histogram h = modes({{30, 6, 40000}, {100, 8, 30000}, {170, 8, 20000}, {230, 5, 10000}});
  const std::vector<double> t3 = otsuThresholds(h, 3);
  ASSERT_EQ(t3.size(), 3u);
  EXPECT_GT(t3[0], 45);  EXPECT_LT(t3[0], 85);
  EXPECT_GT(t3[1], 120); EXPECT_LT(t3[1], 150);
  EXPECT_GT(t3[2], 185); EXPECT_LT(t3[2], 220);
  // Equal, well separated modes: the thresholds fall mid-way, in the empty gaps.
  const Histogram equal = modes({{40, 8, 1000}, {128, 8, 1000}, {210, 8, 1000}});
  const std::vector<double> t2 = otsuThresholds(equal, 2);
  ASSERT_EQ(t2.size(), 2u);
  EXPECT_NEAR(t2[0], 84, 10);
  EXPECT_NEAR(t2[1], 169, 10);
}

TEST(Histogram, OtsuMatchesBruteForce) {
  // An irregular histogram, so the optimum is unique and not obvious.
  Histogram h;
  h.lo = 0;
  h.hi = 64;
  uint64_t state = 12345;
  for (int i = 0; i < 64; ++i) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    h.counts.push_back((state >> 40) % 1000 + (i > 20 && i < 30 ? 3000 : 0));
  }
  auto between = [&](int a, int b) {  // between-class variance with classes [0,a) [a,b) [b,64)
    double total = 0, mean = 0;
    for (int i = 0; i < 64; ++i) { total += h.counts[i]; mean += h.counts[i] * double(i); }
    mean /= total;
    double s = 0;
    const int edges[4] = {0, a, b, 64};
    for (int c = 0; c < 3; ++c) {
      double w = 0, m = 0;
      for (int i = edges[c]; i < edges[c + 1]; ++i) {
        w += h.counts[i];
        m += h.counts[i] * double(i);
      }
      if (w > 0) s += w / total * std::pow(m / w - mean, 2);
    }
    return s;
  };
  int bestA = 0, bestB = 0;
  double best = -1;
  for (int a = 1; a < 64; ++a)
    for (int b = a + 1; b < 64; ++b)
      if (between(a, b) > best) { best = between(a, b); bestA = a; bestB = b; }
  const std::vector<double> t = otsuThresholds(h, 2);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_NEAR(between(int(t[0]), int(t[1])), best, 1e-9 * best);
  EXPECT_EQ(t[0], double(bestA));
  EXPECT_EQ(t[1], double(bestB));
}

TEST(Histogram, ValleysLieBetweenPeaks) {
  const Histogram h = modes({{40, 6, 60000}, {120, 8, 30000}, {200, 6, 10000}}, 20.0);
  const std::vector<double> v = histogramValleys(h, 5);
  ASSERT_EQ(v.size(), 2u) << join(v);
  EXPECT_GT(v[0], 60); EXPECT_LT(v[0], 100);
  EXPECT_GT(v[1], 140); EXPECT_LT(v[1], 180);
  // Asked for one: the deeper valley (the one between the bigger peaks).
  const std::vector<double> one = histogramValleys(h, 1);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0], v[0]);
}

TEST(Histogram, ValleysIgnoreABackgroundSpike) {
  Histogram h = modes({{100, 8, 30000}, {180, 8, 30000}}, 5.0);
  h.counts[0] = 5000000;  // padding value: one enormous bin
  const std::vector<double> v = histogramValleys(h, 5);
  ASSERT_EQ(v.size(), 1u) << join(v);
  EXPECT_GT(v[0], 120);
  EXPECT_LT(v[0], 160);
}

TEST(Histogram, SuggestsHeadIsoValuesAtTissueBoundaries) {
  const VoxelData head = makePhantom(PhantomShape::Head, 128);
  const Histogram h = histogramOf(head);
  const std::vector<double> iso = suggestIsoValues(h);
  // Air ~4 | skin ~80 | brain ~104-114 | vessels ~170 | bone ~222.
  EXPECT_TRUE(anyIn(iso, 15, 65)) << "air/skin: " << join(iso);
  EXPECT_TRUE(anyIn(iso, 125, 205)) << "brain/skull: " << join(iso);
  EXPECT_TRUE(std::is_sorted(iso.begin(), iso.end()));
  for (size_t i = 1; i < iso.size(); ++i) EXPECT_GT(iso[i] - iso[i - 1], 5.0) << join(iso);
}

// A T1-like MRI head: background exactly 0, then a bright scalp (fat),
// dark skull and fluid, and the brain; partial volume at every boundary
// and noise inside the head only (scanners mask the air to 0).
VoxelData mriHead(int n) {
  VoxelData v;
  v.dims = {size_t(n), size_t(n), size_t(n)};
  v.type = ScalarType::UInt8;
  v.values.resize(v.voxelCount());
  const double c = 0.5 * (n - 1), R = 0.45 * n;
  // Shells from the outside in: (outer radius, value).
  const std::vector<std::pair<double, double>> shells = {{R, 170}, {R - 3, 25}, {R - 6, 40}, {R - 8, 110}};
  uint64_t state = 12345;
  auto noise = [&] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double((state >> 11) & 0xffff) / 65535.0 - 0.5) * 12.0;
  };
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const double r = std::sqrt((x - c) * (x - c) + (y - c) * (y - c) + (z - c) * (z - c));
        double value = 0;
        // Each shell's value blended over one voxel at its outer edge.
        for (const auto& [outer, inside] : shells) {
          const double w = std::clamp(outer - r + 0.5, 0.0, 1.0);
          value = value * (1 - w) + inside * w;
        }
        if (value > 0.5) value = std::clamp(value + noise(), 1.0, 255.0);
        v.values[(size_t(z) * n + y) * n + x] = float(std::round(value));
      }
  return v;
}

TEST(Histogram, SuggestsTheSkinOfAnMriHeadWithAnExactZeroBackground) {
  const VoxelData head = mriHead(96);
  const Histogram h = histogramOf(head);
  const double bg = backgroundThreshold(h);
  // Below the darkest tissue (skull ~25, fluid ~40), above the background.
  ASSERT_TRUE(std::isfinite(bg));
  EXPECT_GT(bg, 0.5);
  EXPECT_LT(bg, 19.0);
  // It gives the scalp: every voxel of the head (skull and fluid too) lies
  // above it, every background voxel below, so its surface is the outer one.
  const int n = 96;
  const double c = 0.5 * (n - 1), R = 0.45 * n;
  size_t wrong = 0;
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const double r = std::sqrt((x - c) * (x - c) + (y - c) * (y - c) + (z - c) * (z - c));
        const float value = head.values[(size_t(z) * n + y) * n + x];
        if ((r < R - 1 && value <= bg) || (r > R + 1 && value > bg)) ++wrong;
      }
  EXPECT_EQ(wrong, 0u);
  const std::vector<IsoSuggestion> iso = describeIsoSuggestions(h);
  ASSERT_FALSE(iso.empty());
  EXPECT_EQ(iso.front().value, bg);
  EXPECT_NE(iso.front().separates.find("background"), std::string::npos) << iso.front().separates;
  for (const auto& s : iso) EXPECT_FALSE(s.separates.empty()) << s.value;
  // The other suggestions say which tissues they split.
  bool valleyOrOtsu = false;
  for (size_t i = 1; i < iso.size(); ++i)
    valleyOrOtsu = valleyOrOtsu || iso[i].separates.find("valley") == 0 || iso[i].separates.find("Otsu") == 0;
  EXPECT_TRUE(valleyOrOtsu);
}

TEST(Histogram, NoBackgroundThresholdWithoutAConstantBackground) {
  // The CT head phantom's air is noisy, not one value.
  EXPECT_FALSE(std::isfinite(backgroundThreshold(histogramOf(makePhantom(PhantomShape::Head, 64)))));
  EXPECT_FALSE(std::isfinite(backgroundThreshold(modes({{40, 6, 60000}, {120, 8, 30000}}, 20.0))));
}

// Every line fits `width`; returns the number of lines.
size_t expectFits(const std::string& text, int width) {
  std::istringstream in(text);
  std::string line;
  size_t count = 0;
  while (std::getline(in, line)) {
    EXPECT_LE(int(line.size()), width) << "\"" << line << "\"";
    ++count;
  }
  return count;
}

TEST(Histogram, RenderingFitsAnEightyColumnTerminal) {
  const VoxelData head = makePhantom(PhantomShape::Head, 48);
  const Histogram h = histogramOf(head);
  const std::string text = renderHistogram(h, 80, 24);
  const size_t lines = expectFits(text, 80);
  EXPECT_GE(lines, 13u);
  EXPECT_LE(lines, 25u);
  EXPECT_NE(text.find("##########"), std::string::npos);
  EXPECT_NE(text.find("-0.5 |"), std::string::npos) << text;
  // Narrow widths are clamped to 40; more rows than bins gives one per bin.
  EXPECT_EQ(expectFits(renderHistogram(h, 10, 500), 40), size_t(h.bins()) + 1);
  Histogram huge = makeHistogram({1.0f}, 0, 4, 4);
  huge.counts[2] = 123456789012ull;
  EXPECT_EQ(expectFits(renderHistogram(huge, 40, 4), 40), 5u);
}

TEST(Histogram, RenderingScalesBarsByLogCount) {
  Histogram h;
  h.lo = 0;
  h.hi = 4;
  h.counts = {0, 100, 1000, 10000};
  const std::string text = renderHistogram(h, 60, 4);
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);  // header
  std::vector<size_t> bars;
  while (std::getline(in, line)) bars.push_back(size_t(std::count(line.begin(), line.end(), '#')));
  ASSERT_EQ(bars.size(), 4u);
  EXPECT_EQ(bars[0], 0u);
  EXPECT_LT(bars[1], bars[2]);
  EXPECT_LT(bars[2], bars[3]);
  // Log scale: 100 -> 1000 -> 10000 are equal steps.
  EXPECT_NEAR(double(bars[2] - bars[1]), double(bars[3] - bars[2]), 1.5);
  EXPECT_NE(text.find("   2 |"), std::string::npos) << text;
}

}  // namespace
}  // namespace vf
