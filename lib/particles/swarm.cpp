#include "particles/swarm.h"

#include "core/error.h"

namespace vf {

namespace {
template <typename T>
void keepWhere(std::vector<T>& v, const std::vector<uint8_t>& keep) {
  if (v.size() != keep.size()) return;
  size_t o = 0;
  for (size_t i = 0; i < v.size(); ++i)
    if (keep[i]) v[o++] = v[i];
  v.resize(o);
}
}  // namespace

void Swarm::clear() {
  position.clear();
  normal.clear();
  random.clear();
  forEachField([](const char*, const char*, auto& f) {
    f.values.clear();
    f.on = false;
  });
}

void Swarm::reserve(size_t n) {
  position.reserve(n);
  normal.reserve(n);
  random.reserve(n);
  forEachField([n](const char*, const char*, auto& f) {
    if (f.filled()) f.values.reserve(n);
  });
}

void Swarm::add(const Vec3f& p, const Vec3f& n, float r) {
  position.push_back(p);
  normal.push_back(n);
  random.push_back(r);
#define VF_ADD_DEFAULT(T, member, name, by, def) \
  if (member.filled()) member.values.push_back(def);
  VF_SWARM_FIELDS(VF_ADD_DEFAULT)
#undef VF_ADD_DEFAULT
}

void Swarm::compact(const std::vector<uint8_t>& keep) {
  keepWhere(position, keep);
  keepWhere(normal, keep);
  keepWhere(random, keep);
  forEachField([&](const char*, const char*, auto& f) { keepWhere(f.values, keep); });
  link.values.clear();
  link.on = false;
}

void Swarm::require(const std::string& fieldName, const std::string& neededBy) const {
  bool known = false, filled = false;
  std::string by;
  forEachField([&](const char* n, const char* b, const auto& f) {
    if (fieldName != n) return;
    known = true;
    filled = f.filled() && f.values.size() == size();
    by = b;
  });
  if (!known) internalError("Swarm::require: no field named " + fieldName);
  if (!filled)
    badInput("swarm \"" + name + "\": " + neededBy + " needs " + fieldName + ", which " + by + " fills: add a " + by +
             " step before it in the swarm's script");
}

std::string Swarm::filledBy(const std::string& name) {
#define VF_FILLED_BY(T, member, fieldName, by, def) \
  if (name == fieldName) return by;
  VF_SWARM_FIELDS(VF_FILLED_BY)
#undef VF_FILLED_BY
  return "";
}

std::vector<std::string> Swarm::filledFields() const {
  std::vector<std::string> out;
  forEachField([&](const char* n, const char*, const auto& f) {
    if (f.filled()) out.push_back(n);
  });
  return out;
}

}  // namespace vf
