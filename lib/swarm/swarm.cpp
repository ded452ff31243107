#include "swarm/swarm.h"

namespace vf {

void Swarm::clear() {
  position.clear(); normal.clear(); random.clear();
  direction.clear(); curvature.clear(); link.clear();
}

void Swarm::reserve(size_t n) {
  position.reserve(n); normal.reserve(n); random.reserve(n);
}

void Swarm::add(const Vec3f& p, const Vec3f& n, float r) {
  position.push_back(p);
  normal.push_back(n);
  random.push_back(r);
  if (!direction.empty()) direction.push_back(Vec3f(0.0f));
  if (!curvature.empty()) curvature.push_back({0.0f, 0.0f});
  if (!link.empty()) link.push_back({-1, -1});
}

namespace {
template <typename T>
void keepWhere(std::vector<T>& v, const std::vector<uint8_t>& keep) {
  if (v.empty()) return;
  size_t o = 0;
  for (size_t i = 0; i < v.size(); ++i)
    if (keep[i]) v[o++] = v[i];
  v.resize(o);
}
}  // namespace

void Swarm::compact(const std::vector<uint8_t>& keep) {
  keepWhere(position, keep); keepWhere(normal, keep); keepWhere(random, keep);
  keepWhere(direction, keep); keepWhere(curvature, keep);
  // Links index flies, so removing flies invalidates them.
  link.clear();
}

}  // namespace vf
