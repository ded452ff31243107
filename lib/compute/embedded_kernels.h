// OpenCL sources from kernels/*.cl, compiled into the binary by
// cmake/EmbedFiles.cmake so the tool does not depend on where it runs.
#pragma once
#include <string>
#include <vector>

namespace vf {

struct EmbeddedKernel {
  const char* file;    // e.g. "redistribute.cl"
  const char* source;
};

const std::vector<EmbeddedKernel>& embeddedKernels();

}  // namespace vf
