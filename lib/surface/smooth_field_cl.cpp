// SmoothFieldDevice: runs kernels/smooth_field.cl. The flies do not move while
// their field is smoothed, so everything but the field is fixed: the host
// builds once, in the grid's sorted order, each fly's neighbour list and per
// pair the rotation of eqs. 5.12–5.13 between the two flies' tangent frames
// (see the kernel's header comment), and uploads it. The field lives on the
// device as frame coordinates, double-buffered; each step reads the new field
// back and turns it into 3-D directions in fly order.
//
// Memory on the device: 12 bytes per (fly, neighbour) pair, padded to the
// longest list of each slice of eight flies, plus 40 per fly (about 150 MB at
// 690k flies with 13 neighbours each).
#include <algorithm>
#include <cmath>
#include <mutex>

#include "compute/opencl.h"
#include "core/error.h"
#include "core/parallel.h"
#include "surface/smooth_field.h"

namespace vf {

namespace {
// The kernel handle is shared per device: arguments and enqueueing must not race.
struct KernelLock {
  std::mutex mutex;
};

// One (fly, neighbour) entry while the lists are built: the neighbour's
// sorted slot and the rotation (a, b) of its e1 into the fly's frame.
struct FramePair {
  uint32_t slot;
  float a, b;
};

// The lists in the kernel's layout: slice g's entries start at start[g], 8
// lanes wide (one per fly of the slice) and len[g] deep, padded with the
// dummy slot.
struct SliceLayout {
  std::vector<uint32_t> count;  // neighbours per sorted slot (lanes past the last fly: 0)
  std::vector<uint32_t> len, start;
  std::vector<uint32_t> neighbour;
  std::vector<float> alpha, beta;
};

}  // namespace

struct SmoothFieldDevice::Impl {
  ComputeDevice* dev = nullptr;
  size_t n = 0, slices = 0;
  int threads = 1;
  std::vector<uint32_t> order;  // sorted slot -> fly
  std::vector<Vec3f> e1, e2;    // tangent frames, fly order
  size_t pairs = 0;
  DeviceBuffer sliceStart, sliceLen, neighbour, alpha, beta, field[2], outFigure;
  int current = 0;
  bool haveField = false;
  std::vector<cl_float4> host;
  std::vector<cl_float2> figure;

  void tangentFrames(const std::vector<Vec3f>& normal, int threads);
  void neighbourLists(const SmoothFieldSettings& s, const CellGrid& grid, const std::vector<Vec3f>& position,
                      const std::vector<Vec3f>& normal, int threads, size_t chunks,
                      std::vector<std::vector<FramePair>>& lists, SliceLayout& lay) const;
  void layOutSlices(int threads, size_t chunks, std::vector<std::vector<FramePair>>& lists, SliceLayout& lay) const;
  void upload(const SliceLayout& lay, const std::vector<float>& rho);
};

// The fixed tangent frame of every fly (fly order): e1 from the axis least
// aligned with the normal, e2 = n × e1.
void SmoothFieldDevice::Impl::tangentFrames(const std::vector<Vec3f>& normal, int threads) {
  e1.resize(n);
  e2.resize(n);
  parallelFor(n, threads, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      const Vec3d ni(normal[i]), t = crossfield::fixedTangent(ni);
      e1[i] = Vec3f(t);
      e2[i] = Vec3f(ni.cross(t));
    }
  });
}

// Neighbour lists in sorted order, chunk by chunk (the same lists for any
// thread count), with exactly the reference's tests; chunks are whole
// slices so each can lay out its own slices afterwards. Fills lay.count and
// lay.len; lists[c] gets chunk c's entries, slot after slot.
void SmoothFieldDevice::Impl::neighbourLists(const SmoothFieldSettings& s, const CellGrid& grid,
                                             const std::vector<Vec3f>& position, const std::vector<Vec3f>& normal,
                                             int threads, size_t chunks, std::vector<std::vector<FramePair>>& lists,
                                             SliceLayout& lay) const {
  std::vector<uint32_t> slotOf(n);
  for (size_t t = 0; t < n; ++t) slotOf[order[t]] = uint32_t(t);
  const double r2 = s.radius * s.radius;
  lay.count.assign(slices * 8, 0);
  lay.len.assign(slices, 0);
  parallelChunks(slices, threads, chunks, [&](size_t c, size_t gb, size_t ge) {
    for (size_t t = gb * 8; t < std::min(n, ge * 8); ++t) {
      const uint32_t i = order[t];
      const Vec3f pi = position[i];
      const Vec3d ni(normal[i]), e1i(e1[i]), e2i(e2[i]);
      uint32_t k = 0;
      grid.forEachNear(pi, [&](uint32_t j, const Vec3f& q) {
        if (j == i || double((q - pi).lengthSqr()) >= r2) return;
        const Vec3d nj(normal[j]);
        if (ni.dot(nj) <= 0.0) return;
        const Vec3d r = crossfield::rotateIntoPlane(Vec3d(e1[j]), nj, ni);
        lists[c].push_back({slotOf[j], float(r.dot(e1i)), float(r.dot(e2i))});
        ++k;
      });
      lay.count[t] = k;
    }
    for (size_t g = gb; g < ge; ++g)
      for (size_t l = 0; l < 8; ++l) lay.len[g] = std::max(lay.len[g], lay.count[g * 8 + l]);
  });
}

// Scatters each chunk's entries into its slices, lane-major, freeing the
// chunk's list as it goes. The chunks split the slices as neighbourLists'.
void SmoothFieldDevice::Impl::layOutSlices(int threads, size_t chunks, std::vector<std::vector<FramePair>>& lists,
                                           SliceLayout& lay) const {
  lay.start.assign(slices + 1, 0);
  for (size_t g = 0; g < slices; ++g) lay.start[g + 1] = lay.start[g] + 8 * lay.len[g];
  const size_t entries = lay.start[slices];
  const uint32_t dummy = uint32_t(slices * 8);  // ρ = 0, never written
  lay.neighbour.assign(entries, dummy);
  lay.alpha.assign(entries, 0.0f);
  lay.beta.assign(entries, 0.0f);
  parallelChunks(slices, threads, chunks, [&](size_t c, size_t gb, size_t ge) {
    size_t p = 0;
    for (size_t g = gb; g < ge; ++g)
      for (size_t l = 0; l < 8; ++l)
        for (uint32_t k = 0; k < lay.count[g * 8 + l]; ++k, ++p) {
          const size_t at = lay.start[g] + 8 * size_t(k) + l;
          lay.neighbour[at] = lists[c][p].slot;
          lay.alpha[at] = lists[c][p].a;
          lay.beta[at] = lists[c][p].b;
        }
    std::vector<FramePair>().swap(lists[c]);
  });
}

void SmoothFieldDevice::Impl::upload(const SliceLayout& lay, const std::vector<float>& rho) {
  sliceStart = DeviceBuffer::copyOf(*dev, lay.start, CL_MEM_READ_ONLY);
  sliceLen = DeviceBuffer::copyOf(*dev, lay.len, CL_MEM_READ_ONLY);
  neighbour = DeviceBuffer::copyOf(*dev, lay.neighbour, CL_MEM_READ_ONLY);
  alpha = DeviceBuffer::copyOf(*dev, lay.alpha, CL_MEM_READ_ONLY);
  beta = DeviceBuffer::copyOf(*dev, lay.beta, CL_MEM_READ_ONLY);
  // ρ rides in the field's third component, which the kernel copies through;
  // the lanes past the last fly and the dummy have ρ = 0.
  host.assign(slices * 8 + 8, cl_float4{{0.0f, 0.0f, 0.0f, 0.0f}});
  for (size_t t = 0; t < n; ++t) host[t].s[0] = 1.0f, host[t].s[2] = rho[order[t]];
  for (auto& f : field) f = DeviceBuffer::copyOf(*dev, host);
  outFigure = DeviceBuffer(*dev, slices * sizeof(cl_float2), CL_MEM_WRITE_ONLY);
  figure.resize(slices);
}

SmoothFieldDevice::SmoothFieldDevice(ComputeDevice& dev, const SmoothFieldSettings& s, const CellGrid& grid,
                                     const std::vector<Vec3f>& position, const std::vector<Vec3f>& normal,
                                     const std::vector<float>& rho, int threads)
    : impl_(new Impl) {
  Impl& m = *impl_;
  m.dev = &dev;
  m.threads = std::max(1, threads);
  m.order = grid.sortedIndex();
  m.n = m.order.size();
  if (position.size() != m.n || normal.size() != m.n || rho.size() != m.n)
    internalError("SmoothFieldDevice: grid and fields differ in size");
  m.slices = (m.n + 7) / 8;
  m.tangentFrames(normal, threads);
  const size_t chunks = std::min<size_t>(64, std::max<size_t>(1, m.slices));
  std::vector<std::vector<FramePair>> lists(chunks);
  SliceLayout lay;
  m.neighbourLists(s, grid, position, normal, threads, chunks, lists, lay);
  m.layOutSlices(threads, chunks, lists, lay);
  for (uint32_t c : lay.count) m.pairs += c;
  m.upload(lay, rho);
}

SmoothFieldDevice::~SmoothFieldDevice() = default;

size_t SmoothFieldDevice::pairs() const { return impl_->pairs; }

void SmoothFieldDevice::setField(const std::vector<Vec3f>& d1) {
  Impl& m = *impl_;
  if (d1.size() != m.n) internalError("SmoothFieldDevice::setField: wrong field size");
  parallelFor(m.n, m.threads, [&](size_t b, size_t e) {
    for (size_t t = b; t < e; ++t) {
      const uint32_t i = m.order[t];
      double u = d1[i].dot(m.e1[i]), v = d1[i].dot(m.e2[i]);
      const double l = std::sqrt(u * u + v * v);
      if (l > 1e-12) u /= l, v /= l;
      else u = 1.0, v = 0.0;
      m.host[t].s[0] = float(u);
      m.host[t].s[1] = float(v);
    }
  });
  m.field[m.current].write(m.host);
  m.haveField = true;
}

SmoothFieldStepResult SmoothFieldDevice::step(std::vector<Vec3f>& newD1, std::vector<Vec3f>* newD2, bool update) {
  Impl& m = *impl_;
  if (!m.haveField) internalError("SmoothFieldDevice::step before setField");
  SmoothFieldStepResult r;
  if (update) {
    newD1.resize(m.n);
    if (newD2) newD2->resize(m.n);
  }
  if (m.n == 0) return r;
  const int from = m.current, to = 1 - m.current;
  {
    std::lock_guard<std::mutex> lock(m.dev->resource<KernelLock>().mutex);
    cl_kernel k = m.dev->kernel("smooth_field.cl", "smooth_field_step");
    setKernelArgs(k, m.sliceStart, m.sliceLen, m.neighbour, m.alpha, m.beta, m.field[from], cl_int(update ? 1 : 0),
                  m.field[to], m.outFigure, cl_uint(m.slices));
    m.dev->run(k, m.slices);
  }
  m.outFigure.read(m.figure);
  if (update) {
    m.current = to;
    m.field[to].read(m.host);
    // d1 = u e1 + v e2 and d2 = n × d1 = u e2 − v e1, in fly order.
    parallelFor(m.n, m.threads, [&](size_t b, size_t e) {
      for (size_t t = b; t < e; ++t) {
        const uint32_t i = m.order[t];
        const float u = m.host[t].s[0], v = m.host[t].s[1];
        newD1[i] = m.e1[i] * u + m.e2[i] * v;
        if (newD2) (*newD2)[i] = m.e2[i] * u - m.e1[i] * v;
      }
    });
  }
  // Host-side sums in slice order: the same total for any device.
  for (const cl_float2& f : m.figure) {
    r.smoothness += double(f.s[0]);
    r.weight += double(f.s[1]);
  }
  r.smoothness = r.weight > 0 ? r.smoothness / r.weight * (180.0 / M_PI) : 0.0;
  r.pairs = m.pairs;
  return r;
}

}  // namespace vf
