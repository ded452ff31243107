// Scenes given as Python dicts become the TOML table a scene file parses to,
// so the parser checks them as it checks files (without line numbers: a
// dict has none, so messages name the key path instead).
#include <cmath>

#include "bindings.h"
#include "core/error.h"

namespace vf::python {

namespace {

// bool before int: bool is an int in Python. Other number types convert
// through __index__ and __float__.
std::unique_ptr<toml::node> value(const py::handle& v, const std::string& key, const std::string& name, int depth);

toml::table table(const py::handle& d, const std::string& key, const std::string& name, int depth) {
  toml::table t;
  for (auto item : py::reinterpret_borrow<py::dict>(d)) {
    if (!py::isinstance<py::str>(item.first))
      badInput(name + ": " + (key.empty() ? "" : key + ": ") + "keys must be strings, not " + typeName(item.first));
    const std::string k = item.first.cast<std::string>();
    const std::string path = key.empty() ? k : key + "." + k;
    if (item.second.is_none()) continue;  // None: the key is left out, so its default holds
    t.insert_or_assign(k, std::move(*value(item.second, path, name, depth + 1)));
  }
  return t;
}

std::unique_ptr<toml::node> value(const py::handle& v, const std::string& key, const std::string& name, int depth) {
  if (depth > 32) badInput(name + ": " + key + ": nested more than 32 deep");
  if (py::isinstance<py::bool_>(v)) return std::make_unique<toml::value<bool>>(v.cast<bool>());
  if (py::isinstance<py::str>(v)) return std::make_unique<toml::value<std::string>>(v.cast<std::string>());
  if (py::isinstance<py::dict>(v)) return std::make_unique<toml::table>(table(v, key, name, depth));
  if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
    auto a = std::make_unique<toml::array>();
    size_t i = 0;
    for (auto e : v) {
      if (e.is_none()) badInput(name + ": " + key + "[" + std::to_string(i) + "]: None cannot stand in a list");
      a->push_back(std::move(*value(e, key + "[" + std::to_string(i) + "]", name, depth + 1)));
      ++i;
    }
    return a;
  }
  // numpy scalars and arrays: as the Python numbers and lists they hold.
  if (py::hasattr(v, "tolist") && py::hasattr(v, "dtype")) return value(v.attr("tolist")(), key, name, depth + 1);
  if (py::isinstance<py::int_>(v) || py::hasattr(v, "__index__")) {
    try {
      return std::make_unique<toml::value<int64_t>>(py::int_(py::reinterpret_borrow<py::object>(v)).cast<int64_t>());
    } catch (const py::cast_error&) {
      badInput(name + ": " + key + ": " + py::str(v).cast<std::string>() + " does not fit a 64-bit integer");
    }
  }
  if (py::isinstance<py::float_>(v) || py::hasattr(v, "__float__")) {
    const double x = py::float_(py::reinterpret_borrow<py::object>(v)).cast<double>();
    if (!std::isfinite(x)) badInput(name + ": " + key + ": " + py::str(v).cast<std::string>() + " is not a finite number");
    return std::make_unique<toml::value<double>>(x);
  }
  badInput(name + ": " + key + ": a scene holds tables, lists, strings, numbers and booleans, not " + typeName(v));
}

}  // namespace

toml::table tomlFromPython(const py::handle& dict, const std::string& name) {
  if (!py::isinstance<py::dict>(dict)) badInput(name + ": expected a dict");
  return table(dict, "", name, 0);
}

}  // namespace vf::python
