// The `volumeflies` module's entry: the error translation and the bindings.
#include "bindings.h"

#include <new>

#include "core/error.h"

PYBIND11_MODULE(volumeflies, m) {
  namespace py = pybind11;
  m.doc() = "VolumeFlies: pen-and-ink illustrations (stipples, hatches, contours) of volume scans, "
            "from particles on their iso-surfaces. See docs/python.md.";
  m.attr("__version__") = VF_VERSION;
  // BadInput is the CLI's exit 2: a ValueError with the same message.
  // Interrupted is Ctrl-C: the KeyboardInterrupt Python users expect.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const vf::Error& e) {
      if (e.kind() == vf::ErrorKind::BadInput) PyErr_SetString(PyExc_ValueError, e.what());
      else if (e.kind() == vf::ErrorKind::Interrupted) PyErr_SetString(PyExc_KeyboardInterrupt, e.what());
      else PyErr_SetString(PyExc_RuntimeError, e.what());
    }
  });
  vf::python::bindVolume(m);
  vf::python::bindScene(m);
}
