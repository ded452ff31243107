#include "preview/marks_binary.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace vf {

namespace {

template <typename T>
void put(std::string& out, size_t& at, T v) {
  std::memcpy(&out[at], &v, sizeof v);
  at += sizeof v;
}

uint32_t rgba(const Colour& c) {
  auto byte = [](double v) { return uint32_t(std::lround(std::clamp(v, 0.0, 1.0) * 255.0)); };
  return byte(c.r) | byte(c.g) << 8 | byte(c.b) << 16 | byte(c.a) << 24;
}

}  // namespace

std::string marksBinary(const Drawing& d, const View& view, const Vec3d& centre) {
  static_assert(sizeof(float) == 4 && sizeof(double) == 8, "the format's floats");
  const MarkList& ml = d.marks;
  const size_t m = ml.marks.size();
  size_t points = 0;
  for (const Mark& k : ml.marks) points += k.count;
  std::string out(kMarksHeaderBytes + m * 16 + points * 8, '\0');
  size_t at = 0;
  std::memcpy(&out[0], "VFMK", 4);
  at = 4;
  const Camera& cam = view.camera;
  const CameraSettings& s = cam.settings();
  put<uint32_t>(out, at, 1);
  put<uint32_t>(out, at, uint32_t(m));
  put<uint32_t>(out, at, uint32_t(points));
  put<uint32_t>(out, at, cam.perspective() ? 1u : 0u);
  put<uint32_t>(out, at, 0);
  for (double v : {d.width, d.height, d.clip.x, d.clip.y, d.clip.width, d.clip.height}) put(out, at, v);
  put(out, at, cam.scale());
  put(out, at, (cam.target() - cam.eye()).dot(cam.forward()));
  // Marks are in drawing coordinates: the camera's page moved to the printable box.
  const Camera::Projected pivot = cam.project(centre);
  for (double v : {pivot.x + d.clip.x, pivot.y + d.clip.y, pivot.depth}) put(out, at, v);
  for (double v : {s.azimuthDeg, s.elevationDeg, s.rollDeg, s.zoom}) put(out, at, v);
  for (double v : {d.background.r, d.background.g, d.background.b, d.background.a}) put(out, at, v);
  for (const Mark& k : ml.marks) put(out, at, k.size);
  for (const Mark& k : ml.marks) put(out, at, k.depth);
  for (const Mark& k : ml.marks) put(out, at, rgba(k.colour));
  for (const Mark& k : ml.marks) put(out, at, uint32_t(k.kind) | k.count << 2);
  for (const Mark& k : ml.marks)
    for (uint32_t i = 0; i < k.count; ++i) {
      const PagePoint& p = ml.point(k, i);
      put(out, at, p[0]);
      put(out, at, p[1]);
    }
  return out;
}

}  // namespace vf
