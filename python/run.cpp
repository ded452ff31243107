#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>

#include "bindings.h"
#include "core/error.h"

namespace vf::python {

ResourceLimits limitsFrom(const py::object& maxMemory, const py::object& maxParticles) {
  ResourceLimits l;
  if (!maxMemory.is_none()) {
    if (py::isinstance<py::str>(maxMemory)) {
      l.maxMemory = parseByteSize(maxMemory.cast<std::string>(), "max_memory");
    } else {
      if (!isInteger(maxMemory))
        wrongType("max_memory", "a number of bytes (int) or a size such as \"8G\"", maxMemory);
      const long long v = integerArg(maxMemory, "max_memory");
      if (v <= 0) badInput("max_memory: must be a positive number of bytes or a size such as \"8G\"");
      l.maxMemory = uint64_t(v);
    }
  }
  if (!maxParticles.is_none()) {
    const long long v = integerArg(maxParticles, "max_particles");
    if (v < 1 || v > (1ll << 40)) badInput("max_particles: must be between 1 and 2^40");
    l.maxParticles = uint64_t(v);
  }
  return l.resolved();
}

void checkProgress(const py::object& progress) {
  if (!progress.is_none() && !PyCallable_Check(progress.ptr()))
    badInput("progress: must be a callable (step, fraction, summary) or None");
}

void runReleased(Session& session, const std::function<void()>& work, const py::object& progress) {
  std::exception_ptr failure, callbackFailure;
  std::atomic<bool> callbackFailed{false};
  checkProgress(progress);
  if (!progress.is_none()) {
    session.progress().setListener([&](const Progress::Report& r) {
      if (callbackFailed) return;
      py::gil_scoped_acquire gil;
      try {
        progress(r.label, r.fraction, r.done ? py::object(py::str(r.summary)) : py::object(py::none()));
      } catch (...) {
        callbackFailure = std::current_exception();
        callbackFailed = true;
        session.interrupt();
      }
    });
  }
  session.clearInterrupt();
  std::optional<py::error_already_set> keyboard;
  {
    py::gil_scoped_release nogil;
    std::mutex m;
    std::condition_variable cv;
    bool done = false;
    std::thread worker([&] {
      try {
        work();
      } catch (...) {
        failure = std::current_exception();
      }
      std::lock_guard<std::mutex> lock(m);
      done = true;
      cv.notify_all();
    });
    // Python runs signal handlers only on the main thread between byte
    // codes, so this thread asks for them every 50 ms while it waits.
    std::unique_lock<std::mutex> lock(m);
    while (!done) {
      if (cv.wait_for(lock, std::chrono::milliseconds(50), [&] { return done; })) break;
      if (keyboard) continue;
      lock.unlock();
      {
        py::gil_scoped_acquire gil;
        if (PyErr_CheckSignals() != 0) {
          keyboard.emplace();  // takes the KeyboardInterrupt (or whatever the handler raised)
          session.interrupt();
        }
      }
      lock.lock();
    }
    lock.unlock();
    worker.join();
  }
  session.progress().setListener(nullptr);
  session.clearInterrupt();
  if (keyboard) throw *keyboard;
  if (callbackFailure) std::rethrow_exception(callbackFailure);
  if (failure) std::rethrow_exception(failure);
}

}  // namespace vf::python
