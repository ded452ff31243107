#include "core/params.h"

#include <algorithm>
#include <sstream>

#include "core/error.h"

namespace vf {

Params::Params(const toml::table* table, std::string file, std::string where)
    : table_(table), file_(std::move(file)), where_(std::move(where)) {}

std::string Params::location(const std::string& key) const {
  if (!table_) return file_;
  const toml::source_region* src = &table_->source();
  if (const toml::node* n = table_->get(key)) src = &n->source();
  if (src->begin.line == 0) return file_;
  return file_ + ":" + std::to_string(src->begin.line);
}

void Params::fail(const std::string& key, const std::string& message) const {
  std::string loc = location(key);
  badInput((loc.empty() ? "" : loc + ": ") + where_ + ": " + message);
}

bool Params::has(const std::string& key) const { return table_ && table_->contains(key); }

const toml::node* Params::node(const std::string& key, const std::string& type,
                               const std::string& def, const std::string& help) {
  auto it = std::find_if(queried_.begin(), queried_.end(), [&](const ParamInfo& p) { return p.key == key; });
  if (it == queried_.end()) queried_.push_back({key, type, def, help, ""});
  return table_ ? table_->get(key) : nullptr;
}

void Params::declare(const std::string& key, const std::string& type, const std::string& help) {
  node(key, type, "", help);
}

namespace {
std::string describeType(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::array: return "an array";
    case toml::node_type::table: return "a table";
    default: return "a date/time";
  }
}
std::string fmt(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}
}  // namespace

double Params::getDouble(const std::string& key, double def, const std::string& help) {
  const toml::node* n = node(key, "number", fmt(def), help);
  if (!n) return def;
  if (auto v = n->value<double>()) return *v;
  fail(key, "'" + key + "' must be a number, got " + describeType(*n));
}

int64_t Params::getInt(const std::string& key, int64_t def, const std::string& help) {
  const toml::node* n = node(key, "integer", std::to_string(def), help);
  if (!n) return def;
  if (n->is_integer()) return *n->value<int64_t>();
  fail(key, "'" + key + "' must be an integer, got " + describeType(*n));
}

int64_t Params::getInt(const std::string& key, int64_t def, int64_t min, int64_t max, const std::string& help) {
  const int64_t v = getInt(key, def, help);
  const std::string range = std::to_string(min) + ".." + std::to_string(max);
  for (auto& q : queried_)
    if (q.key == key) q.range = range;
  if (v < min && min == 1) fail(key, "'" + key + "' must be positive (" + range + "), got " + std::to_string(v));
  if (v < min || v > max) fail(key, "'" + key + "' must be " + range + ", got " + std::to_string(v));
  return v;
}

double Params::getDouble(const std::string& key, double def, double min, double max, const std::string& help) {
  const double v = getDouble(key, def, help);
  const std::string range = fmt(min) + ".." + fmt(max);
  for (auto& q : queried_)
    if (q.key == key) q.range = range;
  if (!(v >= min && v <= max)) fail(key, "'" + key + "' must be " + range + ", got " + fmt(v));
  return v;
}

bool Params::getBool(const std::string& key, bool def, const std::string& help) {
  const toml::node* n = node(key, "boolean", def ? "true" : "false", help);
  if (!n) return def;
  if (n->is_boolean()) return *n->value<bool>();
  fail(key, "'" + key + "' must be true or false, got " + describeType(*n));
}

std::string Params::getString(const std::string& key, const std::string& def, const std::string& help) {
  const toml::node* n = node(key, "string", "\"" + def + "\"", help);
  if (!n) return def;
  if (n->is_string()) return *n->value<std::string>();
  fail(key, "'" + key + "' must be a string, got " + describeType(*n));
}

std::string Params::getIsoText(const std::string& key, const std::string& def, const std::string& help) {
  const toml::node* n = node(key, "iso-value", def.empty() ? "-" : def, help);
  if (!n) return def;
  if (n->is_string()) return *n->value<std::string>();
  if (n->is_number()) return fmt(*n->value<double>());
  fail(key, "'" + key + "' must be a number (raw units) or a string such as \"20%\" or "
            "\"0.2 normalised\", got " + describeType(*n));
}

std::string Params::getNumberOrText(const std::string& key, const std::string& def, const std::string& type,
                                    const std::string& help) {
  const toml::node* n = node(key, type, def, help);
  if (!n) return def;
  if (n->is_string()) return *n->value<std::string>();
  if (n->is_number()) return fmt(*n->value<double>());
  fail(key, "'" + key + "' must be a number or a string with a unit, got " + describeType(*n));
}

std::string Params::getTextOrNumbers(const std::string& key, const std::string& def, size_t size,
                                     std::vector<double>& numbers, const std::string& type, const std::string& help) {
  numbers.clear();
  const toml::node* n = node(key, type, "\"" + def + "\"", help);
  if (!n) return def;
  if (n->is_string()) return *n->value<std::string>();
  if (const toml::array* a = n->as_array(); a && a->size() == size) {
    for (const auto& e : *a) {
      if (!e.is_number()) fail(key, "'" + key + "' must hold numbers, got " + describeType(e));
      numbers.push_back(*e.value<double>());
    }
    return "";
  }
  fail(key, "'" + key + "' must be a string or an array of " + std::to_string(size) + " numbers, got " + describeType(*n));
}

void Params::checkAllUsed() const {
  if (!table_) return;
  for (const auto& [k, v] : *table_) {
    std::string key(k.str());
    bool known = std::any_of(queried_.begin(), queried_.end(), [&](const ParamInfo& p) { return p.key == key; });
    if (known) continue;
    std::string list;
    for (const auto& p : queried_) list += (list.empty() ? "" : ", ") + p.key;
    fail(key, "unknown key '" + key + "' (known keys: " + (list.empty() ? "none" : list) + ")");
  }
}

}  // namespace vf
