// Tests of the OpenCL runtime: device choice, running a kernel through
// DeviceBuffer, build errors mapped to source lines, the backend rule.
// Tests that need a device skip (naming what was found) when none opens.
#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "core/session.h"
#include "compute/embedded_kernels.h"
#include "compute/opencl.h"
#include "test_support.h"

namespace {

using vf::ComputeDevice;

#define VF_REQUIRE_DEVICE(var)                                      \
  std::string var##WhyNot;                                          \
  auto var = ComputeDevice::open("", &var##WhyNot);                 \
  if (!var) GTEST_SKIP() << "no OpenCL device: " << var##WhyNot

const char* kAddSource =
    "__kernel void add(__global float* a, float b) { a[get_global_id(0)] += b; }\n";

// Runs fn, expecting a one-line Internal error containing every fragment.
void expectInternal(const std::function<void()>& fn, const std::vector<std::string>& fragments) {
  try {
    fn();
    ADD_FAILURE() << "expected an Internal error";
  } catch (const vf::Error& e) {
    EXPECT_EQ(e.kind(), vf::ErrorKind::Internal) << e.what();
    std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "message is not one line: " << msg;
    for (const auto& f : fragments)
      EXPECT_NE(msg.find(f), std::string::npos) << "message lacks \"" << f << "\": " << msg;
  }
}

using KernelPtr = std::unique_ptr<std::remove_pointer_t<cl_kernel>, decltype(&clReleaseKernel)>;

// kAddSource's kernel, built on dev.
KernelPtr addKernel(vf::ComputeDevice& dev) {
  cl_program program = dev.programFromSource("add.cl", kAddSource);
  cl_int err = CL_SUCCESS;
  KernelPtr add(clCreateKernel(program, "add", &err), &clReleaseKernel);
  vf::checkCl(err, "clCreateKernel");
  return add;
}

std::vector<std::string> kernelNames(cl_program program) {
  size_t size = 0;
  clGetProgramInfo(program, CL_PROGRAM_KERNEL_NAMES, 0, nullptr, &size);
  std::string names(size, '\0');
  clGetProgramInfo(program, CL_PROGRAM_KERNEL_NAMES, size, names.data(), nullptr);
  std::vector<std::string> out;
  std::string current;
  for (char c : std::string(names.c_str()) + ";") {
    if (c != ';') {
      current += c;
    } else if (!current.empty()) {
      out.push_back(current);
      current.clear();
    }
  }
  return out;
}

TEST(OpenCL, OpensDefaultDevice) {
  VF_REQUIRE_DEVICE(dev);
  EXPECT_NE(dev->description().find(" / "), std::string::npos) << dev->description();
  EXPECT_GE(dev->computeUnits(), 1u);
  EXPECT_NE(dev->context(), nullptr);
  EXPECT_NE(dev->queue(), nullptr);
  EXPECT_NE(dev->device(), nullptr);
}

TEST(OpenCL, IndexSpecOpensTheListedDevice) {
  VF_REQUIRE_DEVICE(dev);
  std::string why;
  EXPECT_NE(ComputeDevice::open("0:0", &why), nullptr) << why;
  EXPECT_EQ(ComputeDevice::open("99:0", &why), nullptr);
  EXPECT_NE(why.find("99:0"), std::string::npos) << why;
}

TEST(OpenCL, KernelAddsThroughDeviceBuffer) {
  VF_REQUIRE_DEVICE(dev);
  const KernelPtr add = addKernel(*dev);

  std::vector<float> values(1000);
  for (size_t i = 0; i < values.size(); ++i) values[i] = static_cast<float>(i);
  auto buffer = vf::DeviceBuffer::copyOf(*dev, values);
  EXPECT_EQ(buffer.size(), values.size() * sizeof(float));
  vf::setKernelArgs(add.get(), buffer, 0.5f);
  dev->run(add.get(), values.size());
  std::vector<float> out(values.size());
  buffer.read(out);
  for (size_t i = 0; i < out.size(); ++i) ASSERT_EQ(out[i], static_cast<float>(i) + 0.5f) << i;

  // write() then a second run must see the new contents (in-order queue).
  buffer.write(std::vector<float>(values.size(), 1.0f));
  dev->run(add.get(), values.size());
  buffer.read(out);
  EXPECT_EQ(out.front(), 1.5f);
  EXPECT_EQ(out.back(), 1.5f);
}

TEST(OpenCL, ProgramsAndKernelsAreCached) {
  VF_REQUIRE_DEVICE(dev);
  cl_program a = dev->programFromSource("add.cl", kAddSource);
  EXPECT_EQ(dev->programFromSource("add.cl", kAddSource), a);
  EXPECT_NE(dev->programFromSource("add.cl", kAddSource, "-DUNUSED=1"), a);
}

// Embedded files without a __kernel are helper libraries that kernel files
// are compiled after ("volume_sampling.cl+random_walk.cl").
bool isLibrary(const vf::EmbeddedKernel& k) {
  return std::string(k.source).find("__kernel") == std::string::npos;
}

// k after every library, in file-name order: how the test builds it alone.
std::string withLibraries(const vf::EmbeddedKernel& k) {
  std::string spec;
  for (const auto& lib : vf::embeddedKernels())
    if (isLibrary(lib) && std::string(lib.file) != k.file) spec += std::string(lib.file) + "+";
  return spec + k.file;
}

// Kernels must build without extra options (defaults for any -D values), so
// this catches a broken kernels/*.cl before a behaviour runs it.
TEST(OpenCL, EveryEmbeddedKernelBuilds) {
  VF_REQUIRE_DEVICE(dev);
  for (const auto& k : vf::embeddedKernels()) {
    std::string spec = isLibrary(k) ? std::string(k.file) : withLibraries(k);
    SCOPED_TRACE(spec);
    cl_program program = dev->program(spec);
    EXPECT_EQ(dev->program(spec), program);
    auto names = kernelNames(program);
    if (names.empty()) continue;
    cl_kernel kernel = dev->kernel(spec, names.front());
    EXPECT_EQ(dev->kernel(spec, names.front()), kernel);
  }
}

TEST(OpenCL, UnknownProgramOrKernelIsInternalError) {
  VF_REQUIRE_DEVICE(dev);
  expectInternal([&] { dev->program("nosuch.cl"); }, {"kernels/nosuch.cl", "embedded"});
  for (const auto& k : vf::embeddedKernels()) {
    if (isLibrary(k)) continue;
    expectInternal([&] { dev->kernel(withLibraries(k), "no_such_kernel"); },
                   {"no_such_kernel", k.file, "CL_INVALID_KERNEL_NAME"});
    break;
  }
}

TEST(OpenCL, JoinedSourcesReportLinesPerPart) {
  VF_REQUIRE_DEVICE(dev);
  vf::KernelSource lib{"lib.cl", "// helpers\nfloat twice(float x) { return 2.0f * x; }\n"};
  vf::KernelSource use{"use.cl", "__kernel void f(__global float* a) { a[0] = twice(a[0]); }"};
  EXPECT_NE(dev->programFromSources({lib, use}), nullptr);

  vf::KernelSource badUse{"use.cl",
                          "// 1\n__kernel void f(__global float* a) {\n  a[0] = twice(nope);\n}\n"};
  expectInternal([&] { dev->programFromSources({lib, badUse}); }, {"use.cl:3"});
  vf::KernelSource badLib{"lib.cl", "// helpers\nfloat twice(float x) { return 2.0f * y; }"};
  expectInternal([&] { dev->programFromSources({badLib, use}); }, {"lib.cl:2"});
}

TEST(OpenCL, BuildErrorNamesSourceLine) {
  VF_REQUIRE_DEVICE(dev);
  const char* bad =
      "// line 1\n"
      "__kernel void f(__global float* a) {\n"
      "  a[0] = undeclared_thing + ;\n"
      "}\n";
  expectInternal([&] { dev->programFromSource("bad.cl", bad); }, {"bad.cl:3", "OpenCL build"});
}

TEST(OpenCL, WrongArgumentSizeNamesTheArgument) {
  VF_REQUIRE_DEVICE(dev);
  const KernelPtr add = addKernel(*dev);
  vf::DeviceBuffer buffer(*dev, 16);
  expectInternal([&] { vf::setKernelArgs(add.get(), buffer, 0.5); },  // double, not float
                 {"clSetKernelArg(1)", "CL_INVALID_ARG_SIZE"});
}

TEST(OpenCL, UnknownSpecSaysWhatWasFound) {
  std::string why;
  EXPECT_EQ(ComputeDevice::open("nosuchdevice", &why), nullptr);
  EXPECT_NE(why.find("nosuchdevice"), std::string::npos) << why;
  bool listsSomething = why.find("found") != std::string::npos ||
                        why.find("no OpenCL platform") != std::string::npos;
  EXPECT_TRUE(listsSomething) << why;
  EXPECT_EQ(why.find('\n'), std::string::npos) << why;
}

TEST(OpenCL, DeviceBufferChecksRangesAndAllowsEmpty) {
  VF_REQUIRE_DEVICE(dev);
  vf::DeviceBuffer empty(*dev, 0, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, nullptr);
  EXPECT_EQ(empty.size(), 0u);
  EXPECT_NE(empty.get(), nullptr);
  empty.write(std::vector<float>{});

  vf::DeviceBuffer buffer(*dev, 8);
  float four[4] = {};
  expectInternal([&] { buffer.read(four, sizeof four); }, {"16 bytes", "8-byte buffer"});
  expectInternal([&] { buffer.write(four, 4, 6); }, {"overrun"});

  vf::DeviceBuffer moved = std::move(buffer);
  EXPECT_EQ(moved.size(), 8u);
  EXPECT_EQ(buffer.get(), nullptr);  // NOLINT(bugprone-use-after-move): the point
  expectInternal([&] { buffer.read(four, 4); }, {"empty DeviceBuffer"});
}

TEST(OpenCL, CheckClNamesTheError) {
  vf::checkCl(CL_SUCCESS, "nothing");
  EXPECT_STREQ(vf::clErrorName(CL_INVALID_KERNEL_NAME), "CL_INVALID_KERNEL_NAME");
  EXPECT_STREQ(vf::clErrorName(-9999), "unknown OpenCL error");
  try {
    vf::checkCl(CL_OUT_OF_RESOURCES, "clEnqueueNDRangeKernel");
    ADD_FAILURE() << "expected an error";
  } catch (const vf::Error& e) {
    EXPECT_EQ(e.kind(), vf::ErrorKind::Internal);
    EXPECT_STREQ(e.what(), "OpenCL clEnqueueNDRangeKernel: CL_OUT_OF_RESOURCES (-5)");
  }
}

TEST(OpenCL, ParseBackend) {
  EXPECT_EQ(vf::parseBackend("auto"), vf::Backend::Auto);
  EXPECT_EQ(vf::parseBackend("opencl"), vf::Backend::OpenCL);
  EXPECT_EQ(vf::parseBackend("OpenCL"), vf::Backend::OpenCL);
  EXPECT_EQ(vf::parseBackend("reference"), vf::Backend::Reference);
  EXPECT_STREQ(vf::backendName(vf::Backend::Reference), "reference");
  vf::test::expectBadInput([] { vf::parseBackend("cuda"); },
                           {"\"cuda\"", "auto, opencl, reference"});
  vf::test::expectBadInput([] { vf::parseBackend(""); }, {"backend"});
}

TEST(OpenCL, ReferenceBackendNeverOpensADevice) {
  vf::Session session;
  EXPECT_EQ(vf::acquireDevice(session, vf::Backend::Reference), nullptr);
  EXPECT_EQ(vf::acquireDevice(session, vf::Backend::Reference, "nosuchdevice"), nullptr);
  EXPECT_EQ(session.resourceCount(), 0u);
}

TEST(OpenCL, AskingForAMissingDeviceIsBadInput) {
  vf::Session session;
  vf::test::expectBadInput([&] { vf::acquireDevice(session, vf::Backend::OpenCL, "nosuchdevice"); },
                           {"OpenCL", "nosuchdevice"});
  // A named device is explicit even under auto: a typo must not fall back.
  vf::test::expectBadInput([&] { vf::acquireDevice(session, vf::Backend::Auto, "nosuchdevice"); },
                           {"nosuchdevice"});
}

TEST(OpenCL, AcquiredDeviceIsSharedWithinASessionOnly) {
  VF_REQUIRE_DEVICE(dev);  // else auto falls back, or refuses a VF_OPENCL_DEVICE
  vf::Session session, other;
  vf::ComputeDevice* a = vf::acquireDevice(session, vf::Backend::Auto);
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(vf::acquireDevice(session, vf::Backend::Auto, "auto"), a);
  EXPECT_EQ(vf::acquireDevice(session, vf::Backend::OpenCL), a);
  EXPECT_EQ(a->description(), dev->description());
  vf::ComputeDevice* b = vf::acquireDevice(other, vf::Backend::Auto);
  ASSERT_NE(b, nullptr);
  EXPECT_NE(b, a) << "each session opens its own device";
  session.release();
  EXPECT_EQ(session.resourceCount(), 0u);
  EXPECT_NE(vf::acquireDevice(session, vf::Backend::Auto), nullptr) << "a released session opens a device again";
}

}  // namespace
