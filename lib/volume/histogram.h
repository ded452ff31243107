// Value histograms of a volume and the iso-values they suggest: multi-level
// Otsu thresholds, valleys between tissue peaks, and a terminal rendering so
// a user can pick iso-values for an unfamiliar scan. All values are raw file
// units (before normalisation).
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "volume/voxel_data.h"

namespace vf {

struct Histogram {
  std::vector<uint64_t> counts;  // bin i covers [lo + i*w, lo + (i+1)*w), w = binWidth()
  double lo = 0.0, hi = 1.0;

  int bins() const { return int(counts.size()); }
  double binWidth() const { return (hi - lo) / double(counts.size()); }
  double binCentre(int i) const { return lo + (i + 0.5) * binWidth(); }
  // Upper edge of bin i: the threshold separating bins i and i+1.
  double binEdge(int i) const { return lo + (i + 1) * binWidth(); }
  uint64_t total() const;
};

// Histogram of values over [lo, hi] with `bins` equal bins. Values outside the
// range are counted in the end bins so every voxel is represented; NaNs are
// skipped. BadInput when bins < 1 or hi <= lo.
Histogram makeHistogram(const std::vector<float>& values, double lo, double hi, int bins);
// Histogram over the data range. For integer types the bins are centred on
// integer values and an integral number of values wide, so no bin collects
// more distinct values than its neighbours (which would fake peaks) and every
// bin edge falls half-way between two representable values.
Histogram histogramOf(const VoxelData& data, int bins = 256);
// The same for a loaded volume, in raw units: its normalised samples mapped
// back through Volume::toRaw, so a scene finds the values `info` printed.
class Volume;
Histogram histogramOf(const Volume& volume, int bins = 256);

// Multi-level Otsu: the `count` thresholds (1 <= count < bins) that maximise
// the between-class variance, as bin edges in raw units, ascending. Exact
// global optimum by dynamic programming, O(count * bins^2). A threshold that
// falls in a run of empty bins (any position there scores the same) is put
// in the middle of the run.
std::vector<double> otsuThresholds(const Histogram& h, int count);

// Up to maxCount minima of the (log-scaled, smoothed) histogram that separate
// significant peaks, deepest first when there are more, returned ascending in
// raw units. Single-bin spikes (padding, a constant background) are flattened
// first so they neither count as peaks nor smear into their neighbours.
std::vector<double> histogramValleys(const Histogram& h, int maxCount);

// For a volume whose lowest value is a constant background (MRI's exact 0,
// scanner padding): a spike in the lowest bin holding at least a tenth of the
// voxels. Then the first valley above it, between the background and the
// first tissue peak, is the threshold that gives the outer (skin) surface:
// everything that is not background lies inside it. NaN when there is no
// such background.
double backgroundThreshold(const Histogram& h);

// An iso-value suggestion and what lies on either side of it, e.g.
// "background | tissue (skin surface)", "valley between the peaks at 40
// and 110", "Otsu: class 1 | 2 of 4 (means 12 | 96)".
struct IsoSuggestion {
  double value;
  std::string separates;
};

// Scanner padding: the lowest values of a CT's outside-the-field-of-view
// voxels (-3024, -2048, ...): one bin holding at least 5% of the voxels,
// then empty bins over at least 15% of the range before the next value (the
// scanner writes it, so no partial volume joins it to the air). Its value,
// or NaN. An MRI's zero background is no padding: the partial volume at the
// head's edge fills the bins above it.
double paddingValue(const Histogram& h);
// The histogram with the padding bin emptied: the suggestions and the Otsu
// classes below are found without it, so the first boundary is the air's
// with the skin, not the padding's with the air (the field-of-view cylinder).
Histogram withoutPadding(const Histogram& h);

// The background threshold, the valleys and the three-level Otsu
// thresholds (all without scanner padding), sorted; a threshold within 5% of the range of an earlier kind
// (background, then valleys) is dropped in its favour: a valley sits where
// the fewest voxels are and so gives the cleanest surface.
std::vector<IsoSuggestion> describeIsoSuggestions(const Histogram& h);
// Their values.
std::vector<double> suggestIsoValues(const Histogram& h);

// What a scene may name instead of a number (IsoValue's "otsu", "otsu:K"
// and "suggested:N"), in raw units: the outer surface's threshold, the three
// 4-class Otsu thresholds (none for a constant volume) with what each
// splits, and describeIsoSuggestions(); all without scanner padding.
struct NamedIsoValues {
  // "otsu": the background | first tissue boundary, the outer surface of a
  // CT, an MRI or a specimen alike; the first Otsu threshold with as many
  // classes (4, 3 or 2) as the scan has. Empty for a constant volume.
  std::optional<IsoSuggestion> outer;
  std::vector<IsoSuggestion> otsu;
  std::vector<IsoSuggestion> suggested;
  double padding = 0.0;  // paddingValue(): left out of both; NaN when none
};
NamedIsoValues nameIsoValues(const Histogram& h);

// Text rendering: a header line, then at most `rows` lines, each an equal
// group of bins with its lower value, a bar of '#' log-scaled to the count
// (over the top four decades) and the count. No line is longer than `width`
// (clamped to at least 40).
std::string renderHistogram(const Histogram& h, int width = 80, int rows = 24);

}  // namespace vf
