#include "output/ply_writer.h"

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
#include "output/fly_frame.h"
#include "output/output_file.h"
#include "view/view.h"
#include "volume/volume.h"

namespace vf {

namespace {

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

// Which optional fields the file carries: one entry per swarm field in list
// order, `used` for those any swarm filled.
struct FieldPlan {
  std::vector<bool> used;
  std::vector<FieldUnit> conv;
  size_t total = 0;  // flies over all swarms
};

// The union of filled fields, in list order; every one must have a
// conversion, and every swarm's arrays must match its size.
FieldPlan planFields(const std::string& path, const std::vector<PlySwarm>& swarms) {
  FieldPlan plan;
  Swarm().forEachField([&](const char* name, const char*, const auto&) {
    plan.used.push_back(false);
    plan.conv.push_back(fieldUnit(name));
  });
  for (const auto& ps : swarms) {
    const Swarm& s = *ps.swarm;
    plan.total += s.size();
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
        if (plan.conv[k] == FieldUnit::Unknown)
          internalError(std::string("PLY writer: field '") + name +
                        "' has no world-unit conversion; add it to output/fly_frame.cpp");
        plan.used[k] = true;
      }
      ++k;
    });
  }
  if (plan.total > size_t(std::numeric_limits<int32_t>::max())) badInput(path, "too many flies for one PLY file");
  return plan;
}

// The comment lines: the caller's, then what a reader needs to interpret
// the numbers (units, frame, which vertex belongs to which swarm).
void headerComments(std::ostringstream& h, const std::vector<PlySwarm>& swarms, const Volume& volume,
                    const View& view, const std::vector<std::string>& comments) {
  for (const auto& c : comments) h << "comment " << oneLine(c) << "\n";
  h << "comment VolumeFlies particles: one vertex per fly, swarm after swarm\n";
  h << "comment volume " << oneLine(volume.source()) << "\n";
  h << "comment units: x y z in the volume file's world units (mm for scans), its own " << worldFrame(volume)
    << " axes; 1 window unit = " << number(volume.windowLength()) << " world units\n";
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
}

std::string plyHeader(const std::vector<PlySwarm>& swarms, const Volume& volume, const View& view,
                      const std::vector<std::string>& comments, const FieldPlan& plan, bool wideSwarm) {
  std::ostringstream h;
  h << "ply\nformat binary_little_endian 1.0\n";
  headerComments(h, swarms, volume, view, comments);
  h << "element vertex " << plan.total << "\n";
  for (const char* p : {"x", "y", "z", "nx", "ny", "nz"}) h << "property float " << p << "\n";
  h << "property " << (wideSwarm ? "ushort" : "uchar") << " swarm\n";
  h << "property uchar visible\n";
  size_t k = 0;
  Swarm().forEachField([&](const char* name, const char*, const auto& f) {
    using T = typename std::decay_t<decltype(f.values)>::value_type;
    if (plan.used[k]) {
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
  h << "end_header\n";
  return h.str();
}

// The binary vertex records, swarm after swarm.
class VertexWriter {
 public:
  VertexWriter(const std::vector<PlySwarm>& swarms, const Volume& volume, const Camera& cam, const FlyFrame& axes,
               const FieldPlan& plan, bool wideSwarm)
      : swarms_(swarms), volume_(volume), cam_(cam), axes_(axes), plan_(plan),
        wideSwarm_(wideSwarm) {}

  // Buffered in about 1 MiB pieces.
  void write(std::ofstream& out) {
    size_t base = 0;
    for (size_t si = 0; si < swarms_.size(); ++si) {
      const Swarm& s = *swarms_[si].swarm;
      for (size_t i = 0; i < s.size(); ++i) {
        fixedProperties(si, i);
        optionalFields(s, i, base);
        if (b_.bytes.size() >= (1u << 20)) {
          out.write(b_.bytes.data(), std::streamsize(b_.bytes.size()));
          b_.bytes.clear();
        }
      }
      base += s.size();
    }
    out.write(b_.bytes.data(), std::streamsize(b_.bytes.size()));
  }

 private:
  // x y z nx ny nz swarm visible of fly i of swarm si.
  void fixedProperties(size_t si, size_t i) {
    const Swarm& s = *swarms_[si].swarm;
    const Vec3d w = axes_.position(s.position[i]);
    const Vec3d n = axes_.normal(s.normal[i]);
    for (int a = 0; a < 3; ++a) b_.f32(w[a]);
    for (int a = 0; a < 3; ++a) b_.f32(n[a]);
    if (wideSwarm_) b_.u16(uint16_t(si));
    else b_.u8(uint8_t(si));
    bool seen;
    if (swarms_[si].labels) seen = (*swarms_[si].labels)[i] == 1;
    else seen = Vec3d(s.normal[i]).dot(cam_.toEye(Vec3d(s.position[i]))) > 0.0;
    b_.u8(seen ? 1 : 0);
  }

  // The planned fields of fly i in world units; NaN (−1 for links) where
  // this swarm lacks one. Links become indices in the file: `base` is the
  // swarm's first vertex.
  void optionalFields(const Swarm& s, size_t i, size_t base) {
    size_t k = 0;
    s.forEachField([&](const char*, const char*, const auto& f) {
      using T = typename std::decay_t<decltype(f.values)>::value_type;
      if (plan_.used[k]) {
        const bool has = f.filled();
        if constexpr (std::is_same_v<T, Vec3f>) {
          if (!has) {
            for (int a = 0; a < 3; ++a) b_.f32(kNaN);
          } else {
            const Vec3d d = axes_.direction(f[i]);
            for (int a = 0; a < 3; ++a) b_.f32(d[a]);
          }
        } else if constexpr (std::is_same_v<T, float>) {
          if (!has) b_.f32(kNaN);
          else b_.f32(plan_.conv[k] == FieldUnit::InverseLength ? axes_.inverseLength(f[i]) : double(f[i]));
        } else if constexpr (std::is_same_v<T, LinkPair>) {
          for (int a = 0; a < 2; ++a) {
            const int32_t j = has ? f[i][a] : -1;
            b_.i32(j >= 0 && size_t(j) < s.size() ? int64_t(base) + j : -1);
          }
        }
      }
      ++k;
    });
  }

  const std::vector<PlySwarm>& swarms_;
  const Volume& volume_;
  const Camera& cam_;
  const FlyFrame& axes_;
  const FieldPlan& plan_;
  const bool wideSwarm_;
  LittleEndian b_;
};

}  // namespace

std::string plyFieldConversion(const std::string& field) {
  switch (fieldUnit(field)) {
    case FieldUnit::Direction: return "direction";
    case FieldUnit::InverseLength: return "inverse length";
    case FieldUnit::Unitless: return "unitless";
    case FieldUnit::FlyIndex: return "fly index";
    case FieldUnit::Unknown: break;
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
  const FlyFrame axes(volume, FlyFrame::Axes::World);
  const FieldPlan plan = planFields(path, swarms);
  const std::string header = plyHeader(swarms, volume, view, comments, plan, wideSwarm);
  writeOutputFile(path, [&](const std::string& temp) {
    std::ofstream out(temp, std::ios::binary);
    if (!out) badInput(path, std::string("cannot create output: ") + std::strerror(errno));
    out.write(header.data(), std::streamsize(header.size()));
    VertexWriter(swarms, volume, view.camera, axes, plan, wideSwarm).write(out);
    out.close();
    if (!out) badInput(path, "write failed");
  });
}

}  // namespace vf
