// OpenCL runtime: device choice, program building and caching with build
// logs mapped to kernel source lines (buffers: device_buffer.cpp; the
// backend rule and the session's devices: backend.cpp).
#include "compute/opencl.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <sstream>

#include "compute/embedded_kernels.h"
#include "core/error.h"
#include "core/text.h"

namespace vf {

// ---------------------------------------------------------------- errors

const char* clErrorName(cl_int err) {
#define VF_CL_ERROR(e) \
  case e:              \
    return #e;
  switch (err) {
    VF_CL_ERROR(CL_SUCCESS)
    VF_CL_ERROR(CL_DEVICE_NOT_FOUND)
    VF_CL_ERROR(CL_DEVICE_NOT_AVAILABLE)
    VF_CL_ERROR(CL_COMPILER_NOT_AVAILABLE)
    VF_CL_ERROR(CL_MEM_OBJECT_ALLOCATION_FAILURE)
    VF_CL_ERROR(CL_OUT_OF_RESOURCES)
    VF_CL_ERROR(CL_OUT_OF_HOST_MEMORY)
    VF_CL_ERROR(CL_PROFILING_INFO_NOT_AVAILABLE)
    VF_CL_ERROR(CL_MEM_COPY_OVERLAP)
    VF_CL_ERROR(CL_IMAGE_FORMAT_MISMATCH)
    VF_CL_ERROR(CL_IMAGE_FORMAT_NOT_SUPPORTED)
    VF_CL_ERROR(CL_BUILD_PROGRAM_FAILURE)
    VF_CL_ERROR(CL_MAP_FAILURE)
    VF_CL_ERROR(CL_MISALIGNED_SUB_BUFFER_OFFSET)
    VF_CL_ERROR(CL_EXEC_STATUS_ERROR_FOR_EVENTS_IN_WAIT_LIST)
    VF_CL_ERROR(CL_COMPILE_PROGRAM_FAILURE)
    VF_CL_ERROR(CL_LINKER_NOT_AVAILABLE)
    VF_CL_ERROR(CL_LINK_PROGRAM_FAILURE)
    VF_CL_ERROR(CL_DEVICE_PARTITION_FAILED)
    VF_CL_ERROR(CL_KERNEL_ARG_INFO_NOT_AVAILABLE)
    VF_CL_ERROR(CL_INVALID_VALUE)
    VF_CL_ERROR(CL_INVALID_DEVICE_TYPE)
    VF_CL_ERROR(CL_INVALID_PLATFORM)
    VF_CL_ERROR(CL_INVALID_DEVICE)
    VF_CL_ERROR(CL_INVALID_CONTEXT)
    VF_CL_ERROR(CL_INVALID_QUEUE_PROPERTIES)
    VF_CL_ERROR(CL_INVALID_COMMAND_QUEUE)
    VF_CL_ERROR(CL_INVALID_HOST_PTR)
    VF_CL_ERROR(CL_INVALID_MEM_OBJECT)
    VF_CL_ERROR(CL_INVALID_IMAGE_FORMAT_DESCRIPTOR)
    VF_CL_ERROR(CL_INVALID_IMAGE_SIZE)
    VF_CL_ERROR(CL_INVALID_SAMPLER)
    VF_CL_ERROR(CL_INVALID_BINARY)
    VF_CL_ERROR(CL_INVALID_BUILD_OPTIONS)
    VF_CL_ERROR(CL_INVALID_PROGRAM)
    VF_CL_ERROR(CL_INVALID_PROGRAM_EXECUTABLE)
    VF_CL_ERROR(CL_INVALID_KERNEL_NAME)
    VF_CL_ERROR(CL_INVALID_KERNEL_DEFINITION)
    VF_CL_ERROR(CL_INVALID_KERNEL)
    VF_CL_ERROR(CL_INVALID_ARG_INDEX)
    VF_CL_ERROR(CL_INVALID_ARG_VALUE)
    VF_CL_ERROR(CL_INVALID_ARG_SIZE)
    VF_CL_ERROR(CL_INVALID_KERNEL_ARGS)
    VF_CL_ERROR(CL_INVALID_WORK_DIMENSION)
    VF_CL_ERROR(CL_INVALID_WORK_GROUP_SIZE)
    VF_CL_ERROR(CL_INVALID_WORK_ITEM_SIZE)
    VF_CL_ERROR(CL_INVALID_GLOBAL_OFFSET)
    VF_CL_ERROR(CL_INVALID_EVENT_WAIT_LIST)
    VF_CL_ERROR(CL_INVALID_EVENT)
    VF_CL_ERROR(CL_INVALID_OPERATION)
    VF_CL_ERROR(CL_INVALID_GL_OBJECT)
    VF_CL_ERROR(CL_INVALID_BUFFER_SIZE)
    VF_CL_ERROR(CL_INVALID_MIP_LEVEL)
    VF_CL_ERROR(CL_INVALID_GLOBAL_WORK_SIZE)
    VF_CL_ERROR(CL_INVALID_PROPERTY)
    VF_CL_ERROR(CL_INVALID_IMAGE_DESCRIPTOR)
    VF_CL_ERROR(CL_INVALID_COMPILER_OPTIONS)
    VF_CL_ERROR(CL_INVALID_LINKER_OPTIONS)
    VF_CL_ERROR(CL_INVALID_DEVICE_PARTITION_COUNT)
    case -1001:  // CL_PLATFORM_NOT_FOUND_KHR: the ICD loader found no platform
      return "CL_PLATFORM_NOT_FOUND_KHR";
    default:
      return "unknown OpenCL error";
  }
#undef VF_CL_ERROR
}

namespace {
std::string clError(cl_int err) {
  return std::string(clErrorName(err)) + " (" + std::to_string(err) + ")";
}
}  // namespace

void checkCl(cl_int err, const char* what) {
  if (err != CL_SUCCESS) internalError(std::string("OpenCL ") + what + ": " + clError(err));
}

namespace detail {
void checkArg(cl_int err, cl_uint index) {
  if (err != CL_SUCCESS) checkCl(err, ("clSetKernelArg(" + std::to_string(index) + ")").c_str());
}
}  // namespace detail

void ensurePoclCacheDir() {
  if (std::getenv("POCL_CACHE_DIR")) return;
  // The folder tools/main.cpp uses, so either way compiled kernels are reused.
  std::error_code ec;
  auto dir = std::filesystem::temp_directory_path(ec) / "volumeflies-pocl-cache";
  if (ec) return;
  std::filesystem::create_directories(dir, ec);
  if (!ec) setenv("POCL_CACHE_DIR", dir.c_str(), 0);
}

// ------------------------------------------------------ finding devices

namespace {

// Info strings come NUL-terminated and some drivers pad them with spaces.
std::string platformString(cl_platform_id p, cl_platform_info what) {
  size_t size = 0;
  if (clGetPlatformInfo(p, what, 0, nullptr, &size) != CL_SUCCESS || size == 0) return "?";
  std::string s(size, '\0');
  clGetPlatformInfo(p, what, size, s.data(), nullptr);
  return trim(s.c_str());
}
std::string deviceString(cl_device_id d, cl_device_info what) {
  size_t size = 0;
  if (clGetDeviceInfo(d, what, 0, nullptr, &size) != CL_SUCCESS || size == 0) return "?";
  std::string s(size, '\0');
  clGetDeviceInfo(d, what, size, s.data(), nullptr);
  return trim(s.c_str());
}

struct FoundDevice {
  cl_uint platformIndex, deviceIndex;
  cl_platform_id platform;
  cl_device_id device;
  std::string platformName, deviceName;
  cl_device_type type;
  std::string description() const { return platformName + " / " + deviceName; }
  bool isPocl() const {
    return platformName.find("Portable Computing Language") != std::string::npos;
  }
};

struct Inventory {
  std::vector<FoundDevice> devices;
  std::vector<std::string> emptyPlatforms;  // platforms that listed no device
  std::string failure;                      // set when enumeration itself failed
};

std::vector<cl_platform_id> platformIds(std::string* failure) {
  cl_uint count = 0;
  cl_int err = clGetPlatformIDs(0, nullptr, &count);
  if (err == -1001 || (err == CL_SUCCESS && count == 0)) return {};
  if (err != CL_SUCCESS) {
    *failure = "clGetPlatformIDs failed: " + clError(err);
    return {};
  }
  std::vector<cl_platform_id> ids(count);
  clGetPlatformIDs(count, ids.data(), nullptr);
  return ids;
}

void addPlatformDevices(cl_uint pi, cl_platform_id p, Inventory* inv) {
  std::string name = platformString(p, CL_PLATFORM_NAME);
  cl_uint count = 0;
  if (clGetDeviceIDs(p, CL_DEVICE_TYPE_ALL, 0, nullptr, &count) != CL_SUCCESS || count == 0) {
    inv->emptyPlatforms.push_back(name);
    return;
  }
  std::vector<cl_device_id> ids(count);
  clGetDeviceIDs(p, CL_DEVICE_TYPE_ALL, count, ids.data(), nullptr);
  for (cl_uint di = 0; di < count; ++di) {
    cl_device_type type = 0;
    clGetDeviceInfo(ids[di], CL_DEVICE_TYPE, sizeof type, &type, nullptr);
    inv->devices.push_back({pi, di, p, ids[di], name, deviceString(ids[di], CL_DEVICE_NAME), type});
  }
}

Inventory takeInventory() {
  Inventory inv;
  auto platforms = platformIds(&inv.failure);
  for (cl_uint pi = 0; pi < platforms.size(); ++pi) addPlatformDevices(pi, platforms[pi], &inv);
  return inv;
}

const char* typeName(cl_device_type t) {
  if (t & CL_DEVICE_TYPE_CPU) return "cpu";
  if (t & CL_DEVICE_TYPE_GPU) return "gpu";
  if (t & CL_DEVICE_TYPE_ACCELERATOR) return "accelerator";
  return "other";
}

// One line: what a user needs to pick another spec or fix the setup.
std::string describeInventory(const Inventory& inv) {
  if (!inv.failure.empty()) return inv.failure;
  std::ostringstream out;
  if (inv.devices.empty() && inv.emptyPlatforms.empty())
    return "no OpenCL platform found (is an ICD such as pocl-opencl-icd installed?)";
  out << "found ";
  if (inv.devices.empty()) out << "no device";
  for (size_t i = 0; i < inv.devices.size(); ++i) {
    const auto& d = inv.devices[i];
    out << (i ? "; " : "") << d.platformIndex << ":" << d.deviceIndex << " " << d.description()
        << " (" << typeName(d.type) << ")";
  }
  for (const auto& name : inv.emptyPlatforms) {
    out << "; platform " << name << " lists no device";
    // The usual cause with PoCL, which is otherwise silent about it.
    if (name.find("Portable Computing Language") != std::string::npos) {
      const char* cache = std::getenv("POCL_CACHE_DIR");
      out << " (PoCL needs a writable POCL_CACHE_DIR, now " << (cache ? cache : "unset") << ")";
    }
  }
  return out.str();
}

bool isAutoSpec(const std::string& spec) { return spec.empty() || spec == "auto"; }

}  // namespace

std::string effectiveDeviceSpec(const std::string& spec, bool* fromEnv) {
  std::string s = lower(trim(spec));
  *fromEnv = false;
  if (isAutoSpec(s)) {
    const char* env = std::getenv("VF_OPENCL_DEVICE");
    if (env && !trim(env).empty()) {
      s = lower(trim(env));
      *fromEnv = true;
    }
  }
  return isAutoSpec(s) ? "auto" : s;
}

namespace {

const FoundDevice* firstWhere(const Inventory& inv, bool (*pred)(const FoundDevice&)) {
  for (const auto& d : inv.devices)
    if (pred(d)) return &d;
  return nullptr;
}

const FoundDevice* chooseAuto(const Inventory& inv) {
  if (auto* d = firstWhere(inv, [](const FoundDevice& d) {
        return d.isPocl() && (d.type & CL_DEVICE_TYPE_CPU) != 0;
      }))
    return d;
  if (auto* d = firstWhere(inv, [](const FoundDevice& d) {
        return (d.type & CL_DEVICE_TYPE_CPU) != 0;
      }))
    return d;
  return inv.devices.empty() ? nullptr : &inv.devices.front();
}

// "P:D" with both parts decimal; false for anything else.
bool parseIndices(const std::string& spec, cl_uint* p, cl_uint* d) {
  static const std::regex pattern(R"(^(\d{1,6}):(\d{1,6})$)");
  std::smatch m;
  if (!std::regex_match(spec, m, pattern)) return false;
  *p = static_cast<cl_uint>(std::stoul(m[1]));
  *d = static_cast<cl_uint>(std::stoul(m[2]));
  return true;
}

const FoundDevice* choose(const Inventory& inv, const std::string& spec) {
  if (spec == "auto") return chooseAuto(inv);
  if (spec == "any") return inv.devices.empty() ? nullptr : &inv.devices.front();
  if (spec == "cpu" || spec == "gpu") {
    cl_device_type want = spec == "cpu" ? CL_DEVICE_TYPE_CPU : CL_DEVICE_TYPE_GPU;
    for (const auto& d : inv.devices)
      if (d.type & want) return &d;
    return nullptr;
  }
  cl_uint p = 0, di = 0;
  if (parseIndices(spec, &p, &di)) {
    for (const auto& d : inv.devices)
      if (d.platformIndex == p && d.deviceIndex == di) return &d;
    return nullptr;
  }
  for (const auto& d : inv.devices)
    if (lower(d.description()).find(spec) != std::string::npos) return &d;
  return nullptr;
}

void setWhy(std::string* whyNot, const std::string& text) {
  if (whyNot) *whyNot = text;
}

}  // namespace

// ------------------------------------------------------------ the device

ComputeDevice::ComputeDevice(cl_device_id device, cl_context context, cl_command_queue queue,
                             std::string description)
    : device_(device), context_(context), queue_(queue), description_(std::move(description)) {
  cl_uint units = 0;
  if (clGetDeviceInfo(device_, CL_DEVICE_MAX_COMPUTE_UNITS, sizeof units, &units, nullptr) ==
          CL_SUCCESS &&
      units > 0)
    computeUnits_ = units;
}

ComputeDevice::~ComputeDevice() {
  // Pending work may still use our kernels; buffers hold their own references.
  clFinish(queue_);
  resources_.clear();
  for (auto& [key, k] : kernels_) clReleaseKernel(k);
  for (auto& [key, p] : programs_) clReleaseProgram(p);
  clReleaseCommandQueue(queue_);
  clReleaseContext(context_);
}

std::unique_ptr<ComputeDevice> ComputeDevice::open(const std::string& spec, std::string* whyNot) {
  ensurePoclCacheDir();  // before the ICD loader initialises PoCL
  bool fromEnv = false;
  std::string want = effectiveDeviceSpec(spec, &fromEnv);
  Inventory inv = takeInventory();
  const FoundDevice* found = choose(inv, want);
  if (!found) {
    std::string asked = fromEnv ? "VF_OPENCL_DEVICE=\"" + want + "\"" : "\"" + want + "\"";
    setWhy(whyNot, "no OpenCL device matches " + asked + "; " + describeInventory(inv));
    return nullptr;
  }
  cl_context_properties props[] = {
      CL_CONTEXT_PLATFORM, reinterpret_cast<cl_context_properties>(found->platform), 0};
  cl_int err = CL_SUCCESS;
  cl_context ctx = clCreateContext(props, 1, &found->device, nullptr, nullptr, &err);
  if (err != CL_SUCCESS) {
    setWhy(whyNot, "cannot create an OpenCL context on " + found->description() + ": " +
                       clError(err));
    return nullptr;
  }
  // In-order and without profiling: kernels of a step depend on each other,
  // and blocking reads then see every earlier write.
  cl_command_queue queue = clCreateCommandQueue(ctx, found->device, 0, &err);
  if (err != CL_SUCCESS) {
    clReleaseContext(ctx);
    setWhy(whyNot, "cannot create an OpenCL queue on " + found->description() + ": " +
                       clError(err));
    return nullptr;
  }
  return std::unique_ptr<ComputeDevice>(
      new ComputeDevice(found->device, ctx, queue, found->description()));
}

// ------------------------------------------------------------- programs

namespace {

std::string buildLog(cl_program program, cl_device_id device) {
  size_t size = 0;
  clGetProgramBuildInfo(program, device, CL_PROGRAM_BUILD_LOG, 0, nullptr, &size);
  std::string log(size, '\0');
  if (size) clGetProgramBuildInfo(program, device, CL_PROGRAM_BUILD_LOG, size, log.data(), nullptr);
  return log.c_str();
}

// The parts joined into one source, remembering where each starts so that
// compiler line numbers can be told back per part.
struct JoinedSource {
  std::string text;
  std::vector<size_t> firstLine;  // 1-based line of each part in text

  explicit JoinedSource(const std::vector<KernelSource>& parts) {
    for (const auto& part : parts) {
      firstLine.push_back(1 + static_cast<size_t>(std::count(text.begin(), text.end(), '\n')));
      text += part.source;
      if (!text.empty() && text.back() != '\n') text += '\n';
    }
  }

  // "kernels/x.cl:LINE" for a line of text: the last part starting at or
  // before it (empty parts take no lines).
  std::string where(const std::vector<KernelSource>& parts, size_t line) const {
    size_t i = firstLine.size() - 1;
    while (i > 0 && firstLine[i] > line) --i;
    size_t local = line >= firstLine[i] ? line - firstLine[i] + 1 : line;
    return parts[i].name + ":" + std::to_string(local);
  }
};

// Compilers name the source after a temp file, so only the line number and
// message are kept. PoCL 3 writes "error: FILE:L:C: MSG"; clang (and other
// drivers) "FILE:L:C: error: MSG".
bool parseErrorLine(const std::string& line, size_t* lineNo, std::string* message) {
  static const std::regex poclStyle(R"(^(?:fatal )?error: .*?:(\d+):\d+: (.*)$)");
  static const std::regex clangStyle(R"(^.*?:(\d+):\d+: (?:fatal )?error: (.*)$)");
  std::smatch m;
  if (!std::regex_match(line, m, poclStyle) && !std::regex_match(line, m, clangStyle))
    return false;
  *lineNo = std::stoul(m[1]);
  *message = trim(m[2].str());
  return true;
}

// The first few errors of a build log as one line of "NAME:LINE: MESSAGE".
std::string summariseLog(const std::vector<KernelSource>& parts, const JoinedSource& joined,
                         const std::string& log) {
  const size_t keep = 3;
  std::istringstream in(log);
  std::string line, message, out, firstOther;
  size_t lineNo = 0, errors = 0;
  while (std::getline(in, line)) {
    line = trim(line);
    if (parseErrorLine(line, &lineNo, &message)) {
      if (errors++ < keep)
        out += (out.empty() ? "" : "; ") + joined.where(parts, lineNo) + ": " + message;
    } else if (firstOther.empty() && !line.empty()) {
      firstOther = line;
    }
  }
  if (errors > keep) out += " (+" + std::to_string(errors - keep) + " more errors)";
  if (!out.empty()) return out;
  return parts.back().name + ": " +
         (firstOther.empty() ? "build failed, empty build log" : firstOther);
}

std::string joinNames(const std::vector<KernelSource>& parts) {
  std::string names;
  for (const auto& p : parts) names += (names.empty() ? "" : "+") + p.name;
  return names;
}

}  // namespace

cl_program ComputeDevice::build(const std::vector<KernelSource>& parts,
                                const std::string& options) {
  if (parts.empty()) internalError("OpenCL build of an empty program");
  JoinedSource joined(parts);
  std::string names = joinNames(parts);
  std::lock_guard<std::mutex> lock(mutex_);
  auto key = std::make_tuple(names, options, joined.text);
  if (auto it = programs_.find(key); it != programs_.end()) return it->second;

  const char* text = joined.text.c_str();
  cl_int err = CL_SUCCESS;
  cl_program program = clCreateProgramWithSource(context_, 1, &text, nullptr, &err);
  checkCl(err, ("clCreateProgramWithSource(" + names + ")").c_str());
  std::string flags = "-cl-std=CL1.2" + (options.empty() ? "" : " " + options);
  err = clBuildProgram(program, 1, &device_, flags.c_str(), nullptr, nullptr);
  if (err != CL_SUCCESS) {
    std::string detail = err == CL_BUILD_PROGRAM_FAILURE
                             ? summariseLog(parts, joined, buildLog(program, device_))
                             : names + ": " + clError(err) + " with options \"" + flags + "\"";
    clReleaseProgram(program);
    internalError("OpenCL build failed: " + detail);
  }
  programs_.emplace(key, program);
  return program;
}

namespace {
const EmbeddedKernel* findEmbedded(const std::string& file) {
  for (const auto& k : embeddedKernels())
    if (file == k.file) return &k;
  return nullptr;
}

[[noreturn]] void noSuchEmbedded(const std::string& file) {
  std::string known;
  for (const auto& k : embeddedKernels())
    known += (known.empty() ? "" : ", ") + std::string(k.file);
  internalError("no embedded OpenCL program kernels/" + file + " (embedded: " +
                (known.empty() ? "none" : known) + ")");
}
}  // namespace

cl_program ComputeDevice::program(const std::string& file, const std::string& options) {
  std::vector<KernelSource> parts;
  std::istringstream in(file);
  std::string one;
  while (std::getline(in, one, '+')) {
    const EmbeddedKernel* k = findEmbedded(trim(one));
    if (!k) noSuchEmbedded(trim(one));
    parts.push_back({"kernels/" + std::string(k->file), k->source});
  }
  if (parts.empty()) noSuchEmbedded(file);
  return build(parts, options);
}

cl_program ComputeDevice::programFromSource(const std::string& name, const std::string& source,
                                            const std::string& options) {
  return build({{name, source}}, options);
}

cl_program ComputeDevice::programFromSources(const std::vector<KernelSource>& parts,
                                             const std::string& options) {
  return build(parts, options);
}

cl_kernel ComputeDevice::kernel(const std::string& file, const std::string& name,
                                const std::string& options) {
  cl_program prog = program(file, options);  // locks on its own
  std::lock_guard<std::mutex> lock(mutex_);
  auto key = std::make_tuple(file, options, name);
  if (auto it = kernels_.find(key); it != kernels_.end()) return it->second;
  cl_int err = CL_SUCCESS;
  cl_kernel k = clCreateKernel(prog, name.c_str(), &err);
  checkCl(err, ("clCreateKernel(" + name + " in kernels/" + file + ")").c_str());
  kernels_.emplace(key, k);
  return k;
}

void ComputeDevice::run(cl_kernel k, size_t globalSize, size_t localSize) {
  if (globalSize == 0) return;
  checkCl(clEnqueueNDRangeKernel(queue_, k, 1, nullptr, &globalSize,
                                 localSize ? &localSize : nullptr, 0, nullptr, nullptr),
          "clEnqueueNDRangeKernel");
}

void ComputeDevice::finish() { checkCl(clFinish(queue_), "clFinish"); }

}  // namespace vf
