#include "writers/ply_writer.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <type_traits>

#include "core/error.h"
#include "core/file_io.h"
#include "writers/output_file.h"
#include "view/view.h"
#include "volume/volume.h"

namespace vf {

namespace {

enum class Conversion { Unknown, Direction, InverseLength, Unitless, FlyIndex };

// The one table of what each optional field means in world units.
Conversion conversionOf(const std::string& field) {
  if (field == "k1" || field == "k2" || field == "d1" || field == "d2") return Conversion::Direction;
  if (field == "kappa1" || field == "kappa2") return Conversion::InverseLength;
  if (field == "rho") return Conversion::Unitless;
  if (field == "link") return Conversion::FlyIndex;
  return Conversion::Unknown;
}

// The window-to-world map is affine: world = origin + A·w. Tangent vectors
// go through A, normals through A^-T (columns a1×a2, a2×a0, a0×a1 over det A).
struct WorldAxes {
  Vec3d a[3], cof[3];
  double det = 1.0;
  explicit WorldAxes(const Volume& v) {
    const Vec3d o = v.windowToWorld(Vec3d(0.0));
    for (int i = 0; i < 3; ++i) {
      Vec3d e(0.0);
      e[i] = 1.0;
      a[i] = v.windowToWorld(e) - o;
    }
    cof[0] = a[1].cross(a[2]);
    cof[1] = a[2].cross(a[0]);
    cof[2] = a[0].cross(a[1]);
    det = a[0].dot(cof[0]);
    if (!(std::abs(det) > 0.0)) internalError("PLY writer: the volume's window-to-world map is singular");
  }
  static Vec3d unit(Vec3d x) {
    const double len = x.length();
    return len > 0.0 ? x / len : Vec3d(0.0);
  }
  Vec3d direction(const Vec3f& t) const { return unit(a[0] * t[0] + a[1] * t[1] + a[2] * t[2]); }
  Vec3d normal(const Vec3f& n) const { return unit((cof[0] * n[0] + cof[1] * n[1] + cof[2] * n[2]) / det); }
};

// The world frame the file states, recovered from patientRotation =
// toLps · direction with toLps a diagonal of ±1.
std::string worldFrame(const Volume& v) {
  const auto& d = v.direction();
  const auto& p = v.patientRotation();
  double sign[3];
  for (int r = 0; r < 3; ++r) {
    int c = 0;
    for (int k = 1; k < 3; ++k)
      if (std::abs(d[r][k]) > std::abs(d[r][c])) c = k;
    sign[r] = p[r][c] * d[r][c] < 0 ? -1.0 : 1.0;
  }
  if (sign[2] > 0 && sign[1] > 0) return sign[0] > 0 ? "LPS" : "RPS";
  if (sign[2] > 0 && sign[1] < 0) return sign[0] > 0 ? "LAS" : "RAS";
  return "unknown";
}

std::string oneLine(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}

std::string number(double x) {
  std::ostringstream o;
  o.precision(10);
  o << x;
  return o.str();
}

class LittleEndian {
 public:
  std::string bytes;
  void u8(uint8_t x) { bytes.push_back(char(x)); }
  void u16(uint16_t x) {
    u8(uint8_t(x));
    u8(uint8_t(x >> 8));
  }
  void u32(uint32_t x) {
    for (int k = 0; k < 4; ++k) u8(uint8_t(x >> (8 * k)));
  }
  void f32(double x) {
    const float f = float(x);
    uint32_t u;
    std::memcpy(&u, &f, 4);
    u32(u);
  }
  void i32(int64_t x) { u32(uint32_t(int32_t(x))); }
};

const float kNaN = std::numeric_limits<float>::quiet_NaN();

}  // namespace

std::string plyFieldConversion(const std::string& field) {
  switch (conversionOf(field)) {
    case Conversion::Direction: return "direction";
    case Conversion::InverseLength: return "inverse length";
    case Conversion::Unitless: return "unitless";
    case Conversion::FlyIndex: return "fly index";
    case Conversion::Unknown: break;
  }
  return "";
}

bool isParticleFormat(const std::string& path) {
  auto dot = path.find_last_of('.');
  if (dot == std::string::npos) return false;
  std::string e = path.substr(dot + 1);
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return e == "ply";
}

void writeParticlesPly(const std::string& path, const std::vector<PlySwarm>& swarms, const Volume& volume,
                       const View& view, const std::vector<std::string>& comments) {
  if (swarms.size() > 65536) badInput(path, "a PLY file holds at most 65536 swarms");
  const bool wideSwarm = swarms.size() > 256;
  const WorldAxes axes(volume);
  const double L = volume.windowLength();

  // The union of filled fields, in list order; every one must have a conversion.
  std::vector<bool> used;
  std::vector<Conversion> conv;
  Swarm().forEachField([&](const char* name, const char*, const auto&) {
    used.push_back(false);
    conv.push_back(conversionOf(name));
  });
  size_t total = 0;
  for (const auto& ps : swarms) {
    const Swarm& s = *ps.swarm;
    total += s.size();
    if (s.normal.size() != s.size()) internalError("PLY writer: swarm " + ps.name + " has " +
                                                   std::to_string(s.normal.size()) + " normals for " +
                                                   std::to_string(s.size()) + " flies");
    if (ps.labels && ps.labels->size() != s.size())
      internalError("PLY writer: swarm " + ps.name + " has " + std::to_string(ps.labels->size()) +
                    " visibility labels for " + std::to_string(s.size()) + " flies");
    size_t k = 0;
    s.forEachField([&](const char* name, const char*, const auto& f) {
      if (f.filled()) {
        if (f.values.size() != s.size()) internalError("PLY writer: swarm " + ps.name + " field " + name +
                                                       " has the wrong length");
        if (conv[k] == Conversion::Unknown)
          internalError(std::string("PLY writer: field '") + name +
                        "' has no world-unit conversion; add it to writers/ply_writer.cpp");
        used[k] = true;
      }
      ++k;
    });
  }
  if (total > size_t(std::numeric_limits<int32_t>::max())) badInput(path, "too many flies for one PLY file");

  // Header.
  std::ostringstream h;
  h << "ply\nformat binary_little_endian 1.0\n";
  for (const auto& c : comments) h << "comment " << oneLine(c) << "\n";
  h << "comment VolumeFlies particles: one vertex per fly, swarm after swarm\n";
  h << "comment volume " << oneLine(volume.source()) << "\n";
  h << "comment units: x y z in the volume file's world units (mm for scans), its own " << worldFrame(volume)
    << " axes; 1 window unit = " << number(L) << " world units\n";
  h << "comment units: nx ny nz and k1 k2 d1 d2 (x y z) are unit vectors in the same axes; kappa1 kappa2 in "
       "1/world unit; rho unitless\n";
  h << "comment visible: 1 = seen in view " << oneLine(view.name)
    << " (filtering swarms: visibility label 1; others: front-facing, normal towards the eye)\n";
  h << "comment missing: NaN where a swarm lacks a field; link0 link1 = vertex indices in this file, -1 none\n";
  for (size_t i = 0; i < swarms.size(); ++i) {
    const Swarm& s = *swarms[i].swarm;
    h << "comment swarm " << i << " = " << oneLine(swarms[i].name) << " (" << s.size() << " flies, "
      << (swarms[i].labels ? "filtering" : "not filtering");
    const auto filled = s.filledFields();
    for (size_t k = 0; k < filled.size(); ++k) h << (k ? " " : "; fields ") << filled[k];
    h << ")\n";
  }
  h << "element vertex " << total << "\n";
  for (const char* p : {"x", "y", "z", "nx", "ny", "nz"}) h << "property float " << p << "\n";
  h << "property " << (wideSwarm ? "ushort" : "uchar") << " swarm\n";
  h << "property uchar visible\n";
  {
    size_t k = 0;
    Swarm().forEachField([&](const char* name, const char*, const auto& f) {
      using T = typename std::decay_t<decltype(f.values)>::value_type;
      if (used[k]) {
        if constexpr (std::is_same_v<T, Vec3f>) {
          for (const char* a : {"x", "y", "z"}) h << "property float " << name << a << "\n";
        } else if constexpr (std::is_same_v<T, float>) {
          h << "property float " << name << "\n";
        } else if constexpr (std::is_same_v<T, LinkPair>) {
          h << "property int " << name << "0\nproperty int " << name << "1\n";
        } else {
          static_assert(!sizeof(T), "PLY writer: a swarm field of a type it cannot write");
        }
      }
      ++k;
    });
  }
  h << "end_header\n";
  const std::string header = h.str();

  writeOutputFile(path, [&](const std::string& temp) {
    std::ofstream out(temp, std::ios::binary);
    if (!out) badInput(path, std::string("cannot create output: ") + std::strerror(errno));
    out.write(header.data(), std::streamsize(header.size()));
    LittleEndian b;
    const Camera& cam = view.camera;
    size_t base = 0;
    for (size_t si = 0; si < swarms.size(); ++si) {
      const Swarm& s = *swarms[si].swarm;
      for (size_t i = 0; i < s.size(); ++i) {
        const Vec3d w = volume.windowToWorld(Vec3d(s.position[i]));
        const Vec3d n = axes.normal(s.normal[i]);
        for (int a = 0; a < 3; ++a) b.f32(w[a]);
        for (int a = 0; a < 3; ++a) b.f32(n[a]);
        if (wideSwarm) b.u16(uint16_t(si));
        else b.u8(uint8_t(si));
        bool seen;
        if (swarms[si].labels) seen = (*swarms[si].labels)[i] == 1;
        else seen = Vec3d(s.normal[i]).dot(cam.toEye(Vec3d(s.position[i]))) > 0.0;
        b.u8(seen ? 1 : 0);
        size_t k = 0;
        s.forEachField([&](const char*, const char*, const auto& f) {
          using T = typename std::decay_t<decltype(f.values)>::value_type;
          if (used[k]) {
            const bool has = f.filled();
            if constexpr (std::is_same_v<T, Vec3f>) {
              if (!has) {
                for (int a = 0; a < 3; ++a) b.f32(kNaN);
              } else {
                const Vec3d d = axes.direction(f[i]);
                for (int a = 0; a < 3; ++a) b.f32(d[a]);
              }
            } else if constexpr (std::is_same_v<T, float>) {
              if (!has) b.f32(kNaN);
              else b.f32(conv[k] == Conversion::InverseLength ? double(f[i]) / L : double(f[i]));
            } else if constexpr (std::is_same_v<T, LinkPair>) {
              for (int a = 0; a < 2; ++a) {
                const int32_t j = has ? f[i][a] : -1;
                b.i32(j >= 0 && size_t(j) < s.size() ? int64_t(base) + j : -1);
              }
            }
          }
          ++k;
        });
        if (b.bytes.size() >= (1u << 20)) {
          out.write(b.bytes.data(), std::streamsize(b.bytes.size()));
          b.bytes.clear();
        }
      }
      base += s.size();
    }
    out.write(b.bytes.data(), std::streamsize(b.bytes.size()));
    out.close();
    if (!out) badInput(path, "write failed");
  });
}

}  // namespace vf
