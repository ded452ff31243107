// One registry template for every kind of plugin (behaviours, visualisers):
// plugins register by name with a one-line description from their own file
// (Mitsuba 3's habit), and are built from their scene-file table the pbrt-v4
// way — the factory reads what it needs through Params, and any key nobody
// read is an error with file:line. A second registration under a name is a
// programming error and is refused loudly rather than silently replacing the
// first, so two plugins can never fight over one scene name.
#pragma once
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/params.h"

namespace vf {

// What a plugin is built with. Plugins are built when the scene is parsed,
// before any volume is loaded; what depends on the volume (iso-values against
// its range) is checked in the plugin's prepare(). `documenting` is set when
// the registry only lists parameters (volumeflies list): required keys are
// then absent and must not be reported.
struct BuildContext {
  bool documenting = false;
};

template <typename Base>
class Registry {
 public:
  using Factory = std::function<std::unique_ptr<Base>(Params&, const BuildContext&)>;
  struct Entry {
    std::string name, description;
    Factory create;
  };

  // `kind` names the plugins in messages ("behaviour", "visualiser").
  explicit Registry(std::string kind) : kind_(std::move(kind)) {}

  // Throws Internal when the name is taken.
  bool add(const std::string& name, const std::string& description, Factory f) {
    if (entries_.count(name))
      internalError("two " + kind_ + "s are registered under the name '" + name + "'");
    entries_[name] = {name, description, std::move(f)};
    return true;
  }
  const Entry* find(const std::string& name) const {
    auto it = entries_.find(name);
    return it == entries_.end() ? nullptr : &it->second;
  }
  std::vector<std::string> names() const {
    std::vector<std::string> n;
    for (const auto& kv : entries_) n.push_back(kv.first);
    return n;
  }
  const std::map<std::string, Entry>& entries() const { return entries_; }

  // Builds the named plugin from its table and checks no key went unread.
  // An unknown name is a BadInput at the table's 'type' key listing the
  // known names.
  std::unique_ptr<Base> make(const std::string& type, Params& p, const BuildContext& c = {}) const {
    const Entry* e = find(type);
    if (!e) {
      std::string known;
      for (const auto& n : names()) known += (known.empty() ? "" : ", ") + n;
      p.fail("type", "unknown " + kind_ + " '" + type + "' (known: " + known + ")");
    }
    auto plugin = e->create(p, c);
    p.checkAllUsed();
    return plugin;
  }

  // The parameters a plugin reads, with defaults and help, for `list`.
  std::vector<ParamInfo> parameters(const std::string& type) const {
    Params p(nullptr, "", type);
    if (const Entry* e = find(type)) e->create(p, BuildContext{true});
    return p.queried();
  }

 private:
  std::string kind_;
  std::map<std::string, Entry> entries_;
};

}  // namespace vf

#define VF_CONCAT_INNER(a, b) a##b
#define VF_CONCAT(a, b) VF_CONCAT_INNER(a, b)
