// The OpenCL paths of population control: uploads the shared neighbour grid
// as built on the host and runs kernels/population.cl. Buffers persist
// between rounds and only grow.
#include <mutex>

#include "compute/opencl.h"
#include "particles/population.h"
#include "particles/device_volume.h"

namespace vf {

namespace {

struct Workspace {
  DeviceBuffer sorted, sortedIndex, blockStart, normal, density, push, decision;
  std::vector<cl_float4> hostNormal, hostPush;
  // Rounds on one device share these buffers and the kernel handles.
  std::mutex mutex;
};

template <class T>
void upload(DeviceBuffer& buf, ComputeDevice& dev, const std::vector<T>& v) {
  reserveBuffer(buf, dev, std::max<size_t>(1, v.size()) * sizeof(T), CL_MEM_READ_ONLY);
  if (!v.empty()) buf.write(v);
}

void uploadGrid(Workspace& ws, ComputeDevice& dev, const CellGrid& grid) {
  static_assert(sizeof(std::array<float, 4>) == sizeof(cl_float4), "sorted positions are read as float4");
  upload(ws.sorted, dev, grid.sortedPosition());
  upload(ws.sortedIndex, dev, grid.sortedIndex());
  upload(ws.blockStart, dev, grid.blockStart());
}

}  // namespace

void surveyOpenCL(ComputeDevice& dev, const PopulationSettings& s, const CellGrid& grid, const std::vector<Vec3f>& pos,
                  const std::vector<Vec3f>& normal, PopulationSurvey& out) {
  Workspace& ws = dev.resource<Workspace>();
  std::lock_guard<std::mutex> lock(ws.mutex);
  const size_t n = pos.size();
  out.density.assign(n, 0.0f);
  out.push.assign(n, Vec3f(0.0f));
  if (n == 0) return;
  uploadGrid(ws, dev, grid);
  ws.hostNormal.resize(n);
  for (size_t i = 0; i < n; ++i) ws.hostNormal[i] = cl_float4{{normal[i][0], normal[i][1], normal[i][2], 0.0f}};
  upload(ws.normal, dev, ws.hostNormal);
  reserveBuffer(ws.density, dev, n * sizeof(float), CL_MEM_READ_WRITE);
  reserveBuffer(ws.push, dev, n * sizeof(cl_float4), CL_MEM_WRITE_ONLY);
  const cl_int4 gdims{{grid.dims()[0], grid.dims()[1], grid.dims()[2], 0}};
  const cl_float4 gorigin{{grid.origin()[0], grid.origin()[1], grid.origin()[2], 0.0f}};
  cl_kernel k = dev.kernel("random.cl+population.cl", "population_survey");
  setKernelArgs(k, ws.sorted, ws.sortedIndex, ws.blockStart, cl_int(grid.blocksPerRow()), cl_int(CellGrid::kBlock),
                gdims, gorigin, cl_float(grid.cell()), ws.normal, cl_float(s.spacing), ws.density, ws.push, cl_uint(n));
  dev.run(k, n);
  ws.density.read(out.density);
  ws.hostPush.resize(n);
  ws.push.read(ws.hostPush);
  for (size_t i = 0; i < n; ++i) out.push[i] = Vec3f(ws.hostPush[i].s[0], ws.hostPush[i].s[1], ws.hostPush[i].s[2]);
}

void decideOpenCL(ComputeDevice& dev, const PopulationSettings& s, const CellGrid& grid, const std::vector<Vec3f>& pos,
                  const std::vector<float>& density, uint64_t round, std::vector<uint8_t>& decision) {
  Workspace& ws = dev.resource<Workspace>();
  std::lock_guard<std::mutex> lock(ws.mutex);
  const size_t n = pos.size();
  decision.assign(n, kKeep);
  if (n == 0) return;
  uploadGrid(ws, dev, grid);
  reserveBuffer(ws.density, dev, n * sizeof(float), CL_MEM_READ_WRITE);
  ws.density.write(density);
  reserveBuffer(ws.decision, dev, n, CL_MEM_WRITE_ONLY);
  const cl_int4 gdims{{grid.dims()[0], grid.dims()[1], grid.dims()[2], 0}};
  const cl_float4 gorigin{{grid.origin()[0], grid.origin()[1], grid.origin()[2], 0.0f}};
  cl_kernel k = dev.kernel("random.cl+population.cl", "population_decide");
  setKernelArgs(k, ws.sorted, ws.sortedIndex, ws.blockStart, cl_int(grid.blocksPerRow()), cl_int(CellGrid::kBlock),
                gdims, gorigin, cl_float(grid.cell()), ws.density, cl_float(s.spacing),
                cl_float(s.removeAbove * kHexDensity), cl_float(s.addBelow * kHexDensity), cl_ulong(s.seed),
                cl_ulong(s.stream), cl_ulong(round), ws.decision, cl_uint(n));
  dev.run(k, n);
  ws.decision.read(decision);
}

}  // namespace vf
