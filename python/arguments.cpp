// Python arguments as C++ values. pybind's own refusal of an argument of
// the wrong type lists the repr of every argument of the call, a megabyte
// for a long list, over several lines: the entry points take objects and
// convert them here, so a wrong type is one line naming the type expected
// and the type given, never the value.
#include "bindings.h"
#include "core/error.h"

namespace vf::python {

std::string typeName(const py::handle& o) {
  const py::handle type = py::type::handle_of(o);
  const std::string module = py::str(type.attr("__module__")).cast<std::string>();
  const std::string name = py::str(type.attr("__qualname__")).cast<std::string>();
  return module == "builtins" ? name : module + "." + name;
}

void wrongType(const std::string& what, const std::string& expected, const py::handle& got) {
  throw py::type_error(what + ": expected " + expected + ", got " + typeName(got));
}

std::string textArg(const py::handle& o, const std::string& what) {
  if (!py::isinstance<py::str>(o)) wrongType(what, "a str", o);
  return o.cast<std::string>();
}

std::string pathArg(const py::handle& o, const std::string& what) {
  if (!py::isinstance<py::str>(o) && !py::isinstance<py::bytes>(o) && !py::hasattr(o, "__fspath__"))
    wrongType(what, "a path (str or os.PathLike)", o);
  return py::module_::import("os").attr("fsdecode")(o).cast<std::string>();
}

namespace {

// True or False, or a numpy.bool_: what pybind's bool caster takes without
// converting (converting, it takes 0, 1 and anything else with __bool__).
bool isFlag(const py::handle& o) { return py::detail::make_caster<bool>().load(o, false); }

}  // namespace

// bool is an int in Python, but seed=True is a slip, not a number.
bool isInteger(const py::handle& o) {
  return !isFlag(o) && (py::isinstance<py::int_>(o) || py::hasattr(o, "__index__"));
}

long long integerArg(const py::handle& o, const std::string& what) {
  if (!isInteger(o)) wrongType(what, "an int", o);
  const py::int_ i(py::reinterpret_borrow<py::object>(o));
  try {
    return i.cast<long long>();
  } catch (const py::cast_error&) {
    badInput(what + ": " + py::repr(i).cast<std::string>() + " does not fit a 64-bit integer");
  }
}

double numberArg(const py::handle& o, const std::string& what) {
  if (isFlag(o) || py::isinstance<py::str>(o) || !py::hasattr(o, "__float__"))
    wrongType(what, "a number", o);
  return py::float_(py::reinterpret_borrow<py::object>(o)).cast<double>();
}

bool flagArg(const py::handle& o, const std::string& what) {
  if (!isFlag(o)) wrongType(what, "True or False", o);
  return o.cast<bool>();
}

std::vector<py::object> callArguments(const std::string& function, const py::args& args, const py::kwargs& kwargs,
                                      const std::vector<std::string>& names, size_t positional, size_t required) {
  if (args.size() > positional)
    throw py::type_error(function + "() takes at most " + std::to_string(positional) + " positional arguments (" +
                         std::to_string(args.size()) + " given)");
  std::vector<py::object> out(names.size());
  for (size_t i = 0; i < args.size(); ++i) out[i] = py::reinterpret_borrow<py::object>(args[i]);
  for (auto item : kwargs) {
    const std::string key = py::str(item.first).cast<std::string>();
    size_t i = 0;
    while (i < names.size() && names[i] != key) ++i;
    if (i == names.size()) throw py::type_error(function + "() got an unexpected keyword argument '" + key + "'");
    if (out[i]) throw py::type_error(function + "() got multiple values for argument '" + key + "'");
    out[i] = py::reinterpret_borrow<py::object>(item.second);
  }
  for (size_t i = 0; i < required; ++i)
    if (!out[i]) throw py::type_error(function + "() missing required argument '" + names[i] + "'");
  for (auto& o : out)
    if (!o) o = py::none();
  return out;
}

}  // namespace vf::python
