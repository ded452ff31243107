// The small OpenCL 1.2 runtime the behaviours use: choosing and opening a
// device, building the embedded kernels (with build errors mapped back to
// kernels/<file>:<line>), RAII buffers, and the auto/opencl/reference backend
// rule. See docs/opencl.md for device selection and the environment variables.
#pragma once
#include <CL/cl.h>

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <tuple>
#include <type_traits>
#include <vector>

#include "core/resource_store.h"

namespace vf {

class Session;

// "CL_OUT_OF_RESOURCES" for -5; "unknown OpenCL error" for codes not in 1.2.
const char* clErrorName(cl_int err);

// Throws internalError("OpenCL <what>: CL_OUT_OF_RESOURCES (-5)") unless err
// is CL_SUCCESS: a failing OpenCL call after the device opened is our bug.
void checkCl(cl_int err, const char* what);

// PoCL lists no device without a writable kernel cache, so this points
// POCL_CACHE_DIR at a temp folder when it is unset. Must run before the
// first OpenCL call of the process; open() calls it.
void ensurePoclCacheDir();

// One piece of program text and the name its build errors are shown under.
struct KernelSource {
  std::string name;  // "kernels/redistribute.cl"
  std::string source;
};

class ComputeDevice {
 public:
  // spec: "" or "auto" = the first CPU device of PoCL, else any CPU device,
  // else any device; "cpu" / "gpu" / "any" = the first device of that type;
  // "P:D" = platform and device indices; otherwise a case-insensitive
  // substring of "platform name / device name". VF_OPENCL_DEVICE, when set,
  // replaces an empty or "auto" spec. Returns nullptr and sets *whyNot (one
  // line naming what was found) when nothing matches or the device fails.
  static std::unique_ptr<ComputeDevice> open(const std::string& spec, std::string* whyNot);

  ~ComputeDevice();
  ComputeDevice(const ComputeDevice&) = delete;
  ComputeDevice& operator=(const ComputeDevice&) = delete;

  std::string description() const { return description_; }  // "platform / device"
  size_t computeUnits() const { return computeUnits_; }
  cl_context context() const { return context_; }
  cl_command_queue queue() const { return queue_; }  // in-order
  cl_device_id device() const { return device_; }

  // The embedded program kernels/<file>, built once per (file, options) with
  // -cl-std=CL1.2. `file` may join several embedded files with '+', compiled
  // as one source in that order, for kernels that need helpers from another
  // file: "volume_sampling.cl+random_walk.cl". A build failure throws
  // internalError with the first few compiler errors as
  // "kernels/<file>:<line>: <message>", lines counted within each file.
  cl_program program(const std::string& file, const std::string& options = "");
  // Same for source text outside the embedded set; errors name `name`.
  cl_program programFromSource(const std::string& name, const std::string& source,
                               const std::string& options = "");
  // Same for several named parts compiled as one source, in order.
  cl_program programFromSources(const std::vector<KernelSource>& parts,
                                const std::string& options = "");
  // Kernel `name` of program(file, options), created once. The handle is
  // shared: setting its arguments and enqueueing must not race across threads.
  cl_kernel kernel(const std::string& file, const std::string& name,
                   const std::string& options = "");

  // Enqueues a 1D range (no-op for globalSize 0, which OpenCL rejects);
  // localSize 0 lets the runtime choose the work-group size.
  void run(cl_kernel k, size_t globalSize, size_t localSize = 0);
  void finish();  // waits for everything enqueued so far

  // What a kernel's host code keeps on this device between calls (its
  // buffers, the uploaded volumes, the lock on its shared kernel handle):
  // one T per device, made on first use and released before the device.
  template <class T>
  T& resource() { return resources_.get<T>(); }

 private:
  ComputeDevice(cl_device_id device, cl_context context, cl_command_queue queue,
                std::string description);
  cl_program build(const std::vector<KernelSource>& parts, const std::string& options);

  cl_device_id device_;
  cl_context context_;
  cl_command_queue queue_;
  std::string description_;
  size_t computeUnits_ = 1;
  std::mutex mutex_;  // guards the caches, not the queue
  // (names, options, sources) -> program; (file, options, kernel) -> kernel.
  std::map<std::tuple<std::string, std::string, std::string>, cl_program> programs_;
  std::map<std::tuple<std::string, std::string, std::string>, cl_kernel> kernels_;
  ResourceStore resources_;  // last member: cleared first by the destructor
};

// The device spec after VF_OPENCL_DEVICE (which replaces an empty or "auto"
// spec), trimmed and lower-cased; "auto" for none. *fromEnv tells whether the
// variable chose it.
std::string effectiveDeviceSpec(const std::string& spec, bool* fromEnv);

// How a behaviour runs, from the user's setting.
enum class Backend { Auto, OpenCL, Reference };
Backend parseBackend(const std::string& value);  // badInput on unknown values
const char* backendName(Backend b);              // "auto", "opencl", "reference"

// The session's device for `spec` (opened on first use and kept, with its
// built programs, until the session is released), or nullptr for the C++
// reference path: always for Reference; for Auto when no device opens (with
// one note on stderr per session). badInput when OpenCL was asked for, by
// Backend::OpenCL or by an explicit spec / VF_OPENCL_DEVICE, and no device
// matches.
ComputeDevice* acquireDevice(Session& session, Backend b, const std::string& spec = "");

// A device buffer that releases itself. Reads and writes block, so host
// memory may be reused at once; failures throw internalError. A zero-sized
// buffer is allowed (OpenCL forbids them) so empty inputs need no special
// case: it holds a small placeholder and size() is 0. It retains its queue,
// so it stays valid even if the ComputeDevice goes first.
class DeviceBuffer {
 public:
  DeviceBuffer() = default;
  DeviceBuffer(ComputeDevice& device, size_t bytes, cl_mem_flags flags = CL_MEM_READ_WRITE,
               void* host = nullptr);
  // A buffer holding a copy of v.
  template <class T>
  static DeviceBuffer copyOf(ComputeDevice& device, const std::vector<T>& v,
                             cl_mem_flags flags = CL_MEM_READ_WRITE) {
    return DeviceBuffer(device, v.size() * sizeof(T), flags | CL_MEM_COPY_HOST_PTR,
                        const_cast<T*>(v.data()));  // COPY_HOST_PTR only reads
  }
  ~DeviceBuffer();
  DeviceBuffer(DeviceBuffer&& other) noexcept;
  DeviceBuffer& operator=(DeviceBuffer&& other) noexcept;
  DeviceBuffer(const DeviceBuffer&) = delete;
  DeviceBuffer& operator=(const DeviceBuffer&) = delete;

  cl_mem get() const { return mem_; }
  size_t size() const { return size_; }  // bytes

  void write(const void* data, size_t bytes, size_t offset = 0);
  void read(void* data, size_t bytes, size_t offset = 0) const;
  template <class T>
  void write(const std::vector<T>& v, size_t offset = 0) {
    write(v.data(), v.size() * sizeof(T), offset);
  }
  // Fills all of v (its current size) from the buffer.
  template <class T>
  void read(std::vector<T>& v, size_t offset = 0) const {
    read(v.data(), v.size() * sizeof(T), offset);
  }

 private:
  void release();
  void checkRange(size_t bytes, size_t offset, const char* what) const;

  cl_command_queue queue_ = nullptr;
  cl_mem mem_ = nullptr;
  size_t size_ = 0;
};

namespace detail {
void checkArg(cl_int err, cl_uint index);
inline void setArg(cl_kernel k, cl_uint index, const DeviceBuffer& b) {
  cl_mem m = b.get();
  checkArg(clSetKernelArg(k, index, sizeof m, &m), index);
}
template <class T>
void setArg(cl_kernel k, cl_uint index, const T& value) {
  static_assert(std::is_trivially_copyable_v<T>, "kernel arguments are copied bytewise");
  checkArg(clSetKernelArg(k, index, sizeof(T), &value), index);
}
}  // namespace detail

// Sets arguments 0, 1, ... of k. Scalar types must match the kernel's exactly
// (e.g. cl_uint, not size_t), else CL_INVALID_ARG_SIZE names the argument.
template <class... Args>
void setKernelArgs(cl_kernel k, const Args&... args) {
  cl_uint index = 0;
  (detail::setArg(k, index++, args), ...);
}

}  // namespace vf
