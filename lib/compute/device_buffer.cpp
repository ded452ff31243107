// DeviceBuffer: RAII OpenCL buffers with checked, blocking transfers.
#include <string>
#include <utility>

#include "compute/opencl.h"
#include "core/error.h"

namespace vf {

DeviceBuffer::DeviceBuffer(ComputeDevice& device, size_t bytes, cl_mem_flags flags, void* host)
    : queue_(device.queue()), size_(bytes) {
  size_t allocate = bytes;
  if (bytes == 0) {
    // There is nothing to copy or alias, and OpenCL rejects empty buffers.
    flags &= ~static_cast<cl_mem_flags>(CL_MEM_USE_HOST_PTR | CL_MEM_COPY_HOST_PTR);
    host = nullptr;
    allocate = 16;
  }
  cl_int err = CL_SUCCESS;
  mem_ = clCreateBuffer(device.context(), flags, allocate, host, &err);
  checkCl(err, ("clCreateBuffer(" + std::to_string(bytes) + " bytes)").c_str());
  clRetainCommandQueue(queue_);
}

DeviceBuffer::~DeviceBuffer() { release(); }

DeviceBuffer::DeviceBuffer(DeviceBuffer&& other) noexcept
    : queue_(other.queue_), mem_(other.mem_), size_(other.size_) {
  other.queue_ = nullptr;
  other.mem_ = nullptr;
  other.size_ = 0;
}

DeviceBuffer& DeviceBuffer::operator=(DeviceBuffer&& other) noexcept {
  if (this != &other) {
    release();
    std::swap(queue_, other.queue_);
    std::swap(mem_, other.mem_);
    std::swap(size_, other.size_);
  }
  return *this;
}

void DeviceBuffer::release() {
  if (mem_) clReleaseMemObject(mem_);
  if (queue_) clReleaseCommandQueue(queue_);
  mem_ = nullptr;
  queue_ = nullptr;
  size_ = 0;
}

void DeviceBuffer::checkRange(size_t bytes, size_t offset, const char* what) const {
  if (!mem_) internalError(std::string("OpenCL ") + what + ": empty DeviceBuffer");
  if (offset > size_ || bytes > size_ - offset)
    internalError(std::string("OpenCL ") + what + ": " + std::to_string(bytes) + " bytes at " +
                  std::to_string(offset) + " overrun a " + std::to_string(size_) + "-byte buffer");
}

void DeviceBuffer::write(const void* data, size_t bytes, size_t offset) {
  checkRange(bytes, offset, "clEnqueueWriteBuffer");
  if (bytes == 0) return;  // OpenCL rejects empty transfers
  checkCl(clEnqueueWriteBuffer(queue_, mem_, CL_TRUE, offset, bytes, data, 0, nullptr, nullptr),
          "clEnqueueWriteBuffer");
}

void DeviceBuffer::read(void* data, size_t bytes, size_t offset) const {
  checkRange(bytes, offset, "clEnqueueReadBuffer");
  if (bytes == 0) return;
  checkCl(clEnqueueReadBuffer(queue_, mem_, CL_TRUE, offset, bytes, data, 0, nullptr, nullptr),
          "clEnqueueReadBuffer");
}

}  // namespace vf
