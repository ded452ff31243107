// What the Python module's files share (docs/python.md). The module is one
// binding over the library: every load, run and render goes through the
// same functions the command line calls, so the same inputs give the same
// bytes, and every BadInput the CLI reports with exit 2 arrives as a
// ValueError carrying the same one-line message.
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <pybind11/pybind11.h>
#include <toml++/toml.h>

#include "core/limits.h"
#include "core/session.h"
#include "volume/voxel_data.h"

namespace vf::python {

namespace py = pybind11;

// A volume held for Python: immutable, so scenes share it without copies.
struct PyVolume {
  std::shared_ptr<const VoxelData> data;
};

void bindVolume(py::module_& m);  // volume.cpp: Volume, load
void bindScene(py::module_& m);   // scene.cpp: Scene, iso_scene, demo_scene

// Limits from the keyword arguments: max_memory as bytes (an int) or a size
// ("8G", as --max-memory takes), max_particles as an int; None = default.
ResourceLimits limitsFrom(const py::object& maxMemory, const py::object& maxParticles);

// Runs `work` on a worker thread with the GIL released while this thread
// watches for Ctrl-C: a KeyboardInterrupt asks the session to stop at its
// next safe point and is raised once the work has unwound. `progress`
// (None or a callable taking step, fraction, summary) hears the session's
// progress reports; an exception it raises stops the run and is re-raised.
void runReleased(Session& session, const std::function<void()>& work, const py::object& progress = py::none());
// A ValueError unless `progress` is None or a callable.
void checkProgress(const py::object& progress);

// Arguments as C++ values (arguments.cpp): a wrong type is a one-line
// TypeError "what: expected EXPECTED, got TYPE", naming types, never values.
std::string typeName(const py::handle& o);  // "list", "numpy.ndarray"
[[noreturn]] void wrongType(const std::string& what, const std::string& expected, const py::handle& got);
std::string textArg(const py::handle& o, const std::string& what);
std::string pathArg(const py::handle& o, const std::string& what);  // str, bytes or os.PathLike
bool isInteger(const py::handle& o);                                // int or numpy integer, not bool
long long integerArg(const py::handle& o, const std::string& what);
double numberArg(const py::handle& o, const std::string& what);     // not bool, not str
bool flagArg(const py::handle& o, const std::string& what);         // bool or numpy.bool_

// The arguments of a function bound as (*args, **kwargs), in the order of
// `names`, None for those not given; the first `positional` may come by
// position, the first `required` must come. For the entry points that take
// big data: a call pybind matches to no signature would print the data.
std::vector<py::object> callArguments(const std::string& function, const py::args& args, const py::kwargs& kwargs,
                                      const std::vector<std::string>& names, size_t positional, size_t required);

// A Python dict (nested dicts, lists, str, int, float, bool) as a TOML
// table; ValueError naming `name` and the key path for anything else.
toml::table tomlFromPython(const py::handle& dict, const std::string& name);

}  // namespace vf::python
