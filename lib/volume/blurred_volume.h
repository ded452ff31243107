// Gaussian-blurred copies of a Volume (thesis 5.3.1: curvature is measured
// on the data blurred with a Gaussian; B.1.1: blurred values are computed
// once per dataset / scale and cached).
//
// The blur is a separable Gaussian over the volume's dense x-fastest array,
// with the Volume's border rule: samples outside the grid take the edge
// value (the edge is replicated). The kernel is sampled at integer offsets
// out to ceil(3σ) and normalised to sum 1 (the same support as Teem's
// gauss:σ,3). σ is given in voxels of the finest axis and the blur is
// isotropic in physical space: along axis a it is σ · min(spacing) /
// spacing[a] voxels, so a scan with thick slices is not blurred more across
// them. σ = 0 means no blur: the "blurred" copy then views the Volume's own
// values. docs/curvature.md measures this against OpenVDB's tools::Filter.
//
// Cache: blurredVolume() keeps one copy per (volume, σ) in the Session,
// computed by the first caller (concurrent callers for the same key wait for
// it; different keys blur in parallel). An entry lives until the Volume it
// was made from is destroyed — entries whose volume has gone are dropped at
// the next cache call — or until the session is released. The returned
// shared_ptr keeps a σ > 0 copy alive by itself; a σ = 0 copy views the
// Volume's values and is valid only while that Volume lives.
#pragma once
#include <array>
#include <cstddef>
#include <memory>
#include <vector>

#include "core/session.h"
#include "volume/volume.h"

namespace vf {

class BlurredVolume {
 public:
  // Blurs `volume` now (no cache); threads 0 = all cores. The result does not
  // depend on the thread count.
  BlurredVolume(const Volume& volume, double sigmaVoxels, int threads = 0);

  double sigma() const { return sigma_; }                         // as asked, voxels of the finest axis
  const std::array<double, 3>& axisSigma() const { return axisSigma_; }  // voxels along each axis
  const std::array<size_t, 3>& dims() const { return dims_; }
  // x-fastest values, dims()[0] * dims()[1] * dims()[2] of them.
  const float* data() const { return data_; }
  float at(size_t i, size_t j, size_t k) const { return data_[i + dims_[0] * (j + dims_[1] * k)]; }
  double seconds() const { return seconds_; }  // time the blur took

 private:
  double sigma_ = 0.0, seconds_ = 0.0;
  std::array<double, 3> axisSigma_{};
  std::array<size_t, 3> dims_{};
  std::vector<float> owned_;
  const float* data_ = nullptr;
};

// The Gaussian taps for σ voxels: weights[0] is the centre, weights[t] the
// weight at ±t, radius ceil(3σ); they sum to 1. σ = 0 gives {1}.
std::vector<float> gaussianTaps(double sigmaVoxels);

// Blurs an x-fastest dense array of `dims` with per-axis σ (voxels), edge
// values replicated outside. Deterministic for any thread count.
std::vector<float> gaussianBlurDense(const float* values, const std::array<size_t, 3>& dims,
                                     const std::array<double, 3>& sigmaVoxels, int threads = 0);

// The cached blurred copy of `volume` at σ voxels (see the cache notes
// above). `computed`, when given, is set to true when this call did the
// blur and false when it found the copy cached (or waited for another
// caller computing it). BadInput when σ is negative or not finite.
std::shared_ptr<const BlurredVolume> blurredVolume(Session& session, const Volume& volume, double sigmaVoxels,
                                                   int threads = 0, bool* computed = nullptr);
// Number of the session's cached copies (after dropping those of destroyed
// volumes). Releasing the session drops them all (held shared_ptrs stay valid).
size_t blurCacheSize(Session& session);
// Drops the session's blurred copies (held shared_ptrs stay valid): for
// benchmarks that time the blur itself.
void clearBlurCache(Session& session);

}  // namespace vf
