// The PLY particle output (output/ply_writer.h): a scene's [output] .ply
// holds every swarm's flies in one `vertex` element with world positions,
// world normals, first-view visibility and the filled optional fields in
// world units; read back here with a small reader of its own.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/file_io.h"
#include "scene/runner.h"
#include "scene_support.h"
#include "test_support.h"
#include "volume/voxel_data.h"
#include "output/ply_writer.h"
#include "output/writer.h"

using namespace vf;
namespace fs = std::filesystem;

namespace {

// The two-swarm phantom head (tests/scene_support.h): skin filters, bone not.
std::string headScene(const std::string& files = R"(["head.svg", "head.ply"])") {
  test::HeadScene h;
  h.files = files;
  return test::headSceneText(h);
}

using Ran = test::RanScene;

Ran runScene(const std::string& text, int threads = 2) {
  return test::runSceneText(text, threads, Backend::Auto, "head.toml");
}

// Renders and writes every output of r into dir, as `render` does.
std::vector<std::string> writeAll(const Ran& r, const std::string& dir, int threads = 2) {
  const View view = sceneViews(r.scene, r.volumes).front();
  const ViewVisibility seen = sceneVisibility(*r.session, r.scene, r.volumes, view, threads);
  const Drawing d = visualise(*r.session, r.scene, r.volumes, view, seen);
  RunOptions opt;
  opt.outDir = dir;
  const ParticleSource particles{r.volume(), view, seen};
  return writeOutputs(*r.session, r.scene, d, opt, &particles);
}

// A minimal binary little-endian PLY reader: the header's comments and the
// one vertex element, every property as doubles.
struct Ply {
  std::vector<std::string> comments;
  std::vector<std::string> names, types;
  size_t count = 0;
  std::map<std::string, std::vector<double>> values;
  const std::vector<double>& operator[](const std::string& n) const { return values.at(n); }
  bool has(const std::string& n) const { return values.count(n) != 0; }
};

Ply readPly(const std::string& path) {
  const std::vector<uint8_t> bytes = readFileBytes(path, ResourceLimits{});
  const std::string text(bytes.begin(), bytes.end());
  const size_t end = text.find("end_header\n");
  if (end == std::string::npos) throw std::runtime_error("no end_header");
  std::istringstream header(text.substr(0, end));
  Ply p;
  std::string line;
  int elements = 0;
  std::getline(header, line);
  if (line != "ply") throw std::runtime_error("not a PLY file");
  while (std::getline(header, line)) {
    std::istringstream l(line);
    std::string word;
    l >> word;
    if (word == "format") {
      std::string f;
      l >> f;
      if (f != "binary_little_endian") throw std::runtime_error("format " + f);
    } else if (word == "comment") {
      p.comments.push_back(line.substr(8));
    } else if (word == "element") {
      std::string name;
      l >> name >> p.count;
      if (name != "vertex") throw std::runtime_error("element " + name);
      ++elements;
    } else if (word == "property") {
      std::string type, name;
      l >> type >> name;
      p.types.push_back(type);
      p.names.push_back(name);
    }
  }
  if (elements != 1) throw std::runtime_error("expected one element");
  auto sizeOf = [](const std::string& t) -> size_t {
    if (t == "float" || t == "int" || t == "uint") return 4;
    if (t == "ushort" || t == "short") return 2;
    if (t == "uchar" || t == "char") return 1;
    if (t == "double") return 8;
    throw std::runtime_error("type " + t);
  };
  size_t record = 0;
  for (const auto& t : p.types) record += sizeOf(t);
  const size_t body = end + std::strlen("end_header\n");
  if (bytes.size() != body + record * p.count)
    throw std::runtime_error("body is " + std::to_string(bytes.size() - body) + " bytes, expected " +
                             std::to_string(record * p.count));
  for (const auto& n : p.names) p.values[n].reserve(p.count);
  const uint8_t* at = bytes.data() + body;
  for (size_t v = 0; v < p.count; ++v) {
    for (size_t k = 0; k < p.names.size(); ++k) {
      const std::string& t = p.types[k];
      uint32_t u = 0;
      const size_t n = sizeOf(t);
      for (size_t b = 0; b < n; ++b) u |= uint32_t(at[b]) << (8 * b);
      double x;
      if (t == "float") {
        float f;
        std::memcpy(&f, &u, 4);
        x = f;
      } else if (t == "int") {
        x = double(int32_t(u));
      } else {
        x = double(u);
      }
      p.values[p.names[k]].push_back(x);
      at += n;
    }
  }
  return p;
}

bool hasComment(const Ply& p, const std::string& fragment) {
  for (const auto& c : p.comments)
    if (c.find(fragment) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST(Ply, SceneOutputHoldsEveryFlyInWorldUnits) {
  Ran r = runScene(headScene());
  ASSERT_EQ(r.scene.swarms.size(), 2u);
  Swarm& skin = r.scene.swarms[0].swarm;
  const Swarm& bone = r.scene.swarms[1].swarm;
  ASSERT_GT(skin.size(), 1000u);
  ASSERT_GT(bone.size(), 100u);
  // A field only the skin has, filled by hand (1/window units).
  skin.fill(skin.kappa1, 0.0f);
  for (size_t i = 0; i < skin.size(); ++i) skin.kappa1[i] = float(i % 17) - 3.5f;
  ASSERT_FALSE(bone.kappa1.filled());

  const std::string dir = test::scratchDir();
  const auto written = writeAll(r, dir);
  ASSERT_EQ(written.size(), 2u);
  EXPECT_EQ(written[1], dir + "/head.ply");
  const Ply p = readPly(dir + "/head.ply");

  const size_t total = skin.size() + bone.size();
  ASSERT_EQ(p.count, total);
  const std::vector<std::string> expected = {"x", "y", "z", "nx", "ny", "nz", "swarm", "visible", "kappa1"};
  EXPECT_EQ(p.names, expected) << "only filled fields are written";
  EXPECT_EQ(p.types[6], "uchar");
  EXPECT_EQ(p.types[7], "uchar");
  EXPECT_TRUE(hasComment(p, "swarm 0 = skin")) << "swarm names in comments";
  EXPECT_TRUE(hasComment(p, "swarm 1 = bone"));
  EXPECT_TRUE(hasComment(p, "scene head.toml"));
  EXPECT_TRUE(hasComment(p, "volume phantom:head"));
  EXPECT_TRUE(hasComment(p, "1/world unit"));
  EXPECT_TRUE(hasComment(p, "seed 3"));

  const View view = sceneViews(r.scene, r.volumes).front();
  const ViewVisibility seen = sceneVisibility(*r.session, r.scene, r.volumes, view, 2);
  const double L = r.volume().windowLength();
  size_t v = 0, seenSkin = 0, fileSeen[2] = {0, 0}, frontBone = 0;
  for (uint8_t l : seen.labels[0]) seenSkin += l == 1;
  for (size_t s = 0; s < 2; ++s) {
    const Swarm& sw = r.scene.swarms[s].swarm;
    for (size_t i = 0; i < sw.size(); ++i, ++v) {
      ASSERT_EQ(p["swarm"][v], double(s));
      const Vec3d w = r.volume().windowToWorld(Vec3d(sw.position[i]));
      for (int a = 0; a < 3; ++a) {
        const double got = p[std::string(1, "xyz"[a])][v];
        ASSERT_NEAR(got, w[a], 1e-6 * (1.0 + std::abs(w[a]))) << "fly " << v << " axis " << a;
      }
      const Vec3d n(p["nx"][v], p["ny"][v], p["nz"][v]);
      ASSERT_NEAR(n.length(), 1.0, 1e-5) << "fly " << v;
      fileSeen[s] += p["visible"][v] == 1.0;
      if (s == 1) frontBone += Vec3d(sw.normal[i]).dot(view.camera.toEye(Vec3d(sw.position[i]))) > 0.0;
      if (s == 0) {
        ASSERT_NEAR(p["kappa1"][v], double(sw.kappa1[i]) / L, 1e-6 * std::abs(double(sw.kappa1[i]) / L) + 1e-12);
      } else {
        ASSERT_TRUE(std::isnan(p["kappa1"][v])) << "bone has no kappa1";
      }
    }
  }
  EXPECT_EQ(fileSeen[0], seenSkin) << "filtering swarm: visibility label 1";
  EXPECT_GT(seenSkin, 100u);
  EXPECT_EQ(fileSeen[1], frontBone) << "non-filtering swarm: front-facing";
  EXPECT_GT(frontBone, 0u);
  EXPECT_LT(frontBone, bone.size());
}

TEST(Ply, NormalsAndDirectionsFollowAnObliqueAnisotropicGrid) {
  VoxelData data;
  data.dims = {6, 5, 4};
  data.spacing = {0.5, 1.25, 2.0};
  data.origin = {10.0, -20.0, 30.0};
  // An oriented grid: 30° about z then 20° about x...
  const double deg = std::acos(-1.0) / 180.0, a = 30.0 * deg, b = 20.0 * deg;
  openvdb::math::Mat3d rz(std::cos(a), -std::sin(a), 0.0, std::sin(a), std::cos(a), 0.0, 0.0, 0.0, 1.0);
  openvdb::math::Mat3d rx(1.0, 0.0, 0.0, 0.0, std::cos(b), -std::sin(b), 0.0, std::sin(b), std::cos(b));
  // ...and sheared: the third index axis leans towards the first (unit but
  // not orthogonal columns, as a file with a sheared matrix gives), so
  // normals need the inverse transpose, not the map itself.
  const double c = 1.0 / std::sqrt(1.09);
  openvdb::math::Mat3d shear(1.0, 0.0, 0.3 * c, 0.0, 1.0, 0.0, 0.0, 0.0, c);
  data.direction = rx * rz * shear;
  data.values.assign(data.voxelCount(), 0.0f);
  for (size_t i = 0; i < data.values.size(); ++i) data.values[i] = float(i % 7);
  data.source = "oblique";
  Volume vol(std::move(data));
  const View view = makeView("main", CameraSettings{}, Page{}, vol);

  // A world plane with normal N: in window axes its normal is A^T N and a
  // tangent t satisfies (A t)·N = 0.
  const Vec3d o = vol.windowToWorld(Vec3d(0.0));
  Vec3d A[3];
  for (int i = 0; i < 3; ++i) {
    Vec3d e(0.0);
    e[i] = 1.0;
    A[i] = vol.windowToWorld(e) - o;
  }
  const Vec3d N = Vec3d(0.3, -0.5, 0.8).unit();
  Vec3d nWin(A[0].dot(N), A[1].dot(N), A[2].dot(N));
  nWin.normalize();
  // Tangent in window: anything orthogonal to A^T N in the A-metric, i.e. A t ⊥ N.
  const Vec3d T = N.cross(Vec3d(1, 0, 0)).unit();  // a world tangent
  // t = A^-1 T via Cramer's rule.
  const double det = A[0].dot(A[1].cross(A[2]));
  Vec3d tWin(T.dot(A[1].cross(A[2])) / det, T.dot(A[2].cross(A[0])) / det, T.dot(A[0].cross(A[1])) / det);
  tWin.normalize();

  Swarm s;
  s.name = "plane";
  s.add(Vec3f(0.2f, 0.1f, 0.05f), Vec3f(nWin), 0.5f);
  s.add(Vec3f(0.4f, 0.3f, 0.2f), Vec3f(nWin), 0.25f);
  s.fill(s.k1, Vec3f(tWin));
  s.fill(s.kappa2, 0.5f);
  s.fill(s.rho, 0.75f);
  s.fill(s.link, LinkPair{1, -1});
  Swarm other;
  other.add(Vec3f(0.1f), Vec3f(0, 0, 1), 0.1f);
  other.fill(other.link, LinkPair{-1, 0});

  const std::string path = test::scratchDir() + "/plane.ply";
  writeParticlesPly(path, {{&other, "other", nullptr}, {&s, "plane", nullptr}}, vol, view, {"test"});
  const Ply p = readPly(path);
  ASSERT_EQ(p.count, 3u);
  const std::vector<std::string> expected = {"x",      "y",   "z",   "nx",  "ny",    "nz",    "swarm",
                                             "visible", "k1x", "k1y", "k1z", "kappa2", "rho", "link0", "link1"};
  EXPECT_EQ(p.names, expected);
  EXPECT_EQ(p.comments.front(), "test");
  for (size_t v = 1; v < 3; ++v) {
    const Vec3d n(p["nx"][v], p["ny"][v], p["nz"][v]);
    const Vec3d k1(p["k1x"][v], p["k1y"][v], p["k1z"][v]);
    EXPECT_NEAR((n - N).length(), 0.0, 1e-6) << "the world plane's normal, not the window's";
    EXPECT_NEAR((k1 - T).length(), 0.0, 1e-6) << "tangents go through the grid's map";
    EXPECT_NEAR(n.dot(k1), 0.0, 1e-6);
    EXPECT_NEAR(p["kappa2"][v], 0.5 / vol.windowLength(), 1e-7);
    EXPECT_NEAR(p["rho"][v], 0.75, 1e-7);
    EXPECT_EQ(p["link0"][v], 2.0) << "links are vertex indices in the file";
    EXPECT_EQ(p["link1"][v], -1.0);
  }
  EXPECT_TRUE(std::isnan(p["k1x"][0]) && std::isnan(p["kappa2"][0]) && std::isnan(p["rho"][0]));
  EXPECT_EQ(p["link0"][0], -1.0);
  EXPECT_EQ(p["link1"][0], 0.0);
  const Vec3d w = vol.windowToWorld(Vec3d(0.4, 0.3, 0.2));
  EXPECT_NEAR(p["x"][2], w[0], 1e-4);
  EXPECT_NEAR(p["y"][2], w[1], 1e-4);
  EXPECT_NEAR(p["z"][2], w[2], 1e-4);
}

TEST(Ply, EveryFieldHasAWorldUnitConversion) {
  Swarm().forEachField([](const char* name, const char*, const auto&) {
    EXPECT_NE(plyFieldConversion(name), "") << "field " << name << ": give it a conversion in output/ply_writer.cpp";
  });
}

TEST(Ply, RepeatedWritesAreByteIdentical) {
  std::vector<std::string> files;
  for (int threads : {1, 2}) {
    Ran r = runScene(headScene(), threads);
    const std::string dir = test::scratchDir();
    writeAll(r, dir, threads);
    files.push_back(readFileText(dir + "/head.ply"));
    writeAll(r, dir, threads);
    EXPECT_TRUE(readFileText(dir + "/head.ply") == files.back()) << "rewriting the same flies";
  }
  EXPECT_GT(files[0].size(), 10000u);
  EXPECT_TRUE(files[0] == files[1]) << "1 and 2 threads differ";
}

TEST(Ply, BadOutputsAreBadInput) {
  EXPECT_FALSE(isDrawingFormat("a.ply")) << "a PLY is not a drawing";
  EXPECT_TRUE(isParticleFormat("a.PLY"));
  test::expectBadInput([] { parseSceneText(headScene(R"(["a.xyz"])"), "s.toml", ""); },
                       {"s.toml:9", "'a.xyz'", ".ply"});
  Ran r = runScene(headScene(R"(["head.ply"])"));
  const std::string dir = test::scratchDir();
  test::writeText(dir + "/blocker", "a file, not a folder");
  test::expectBadInput([&] { writeAll(r, dir + "/blocker/out"); }, {dir + "/blocker/out/head.ply", "cannot"});
  EXPECT_FALSE(fs::exists(dir + "/blocker/out"));
  // Drawing-only callers get a clear error rather than a silent skip.
  RunOptions opt;
  opt.outDir = dir;
  try {
    writeOutputs(*r.session, r.scene, Drawing{}, opt);
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Internal);
  }
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename(), "blocker") << "no half-written or temporary file";
}

TEST(Ply, RenderCommandWritesThePly) {
  const std::string dir = test::scratchDir();
  test::writeText(dir + "/head.toml", headScene(R"(["head.png", "head.ply"])"));
  const std::string cmd = std::string(VF_BINARY) + " render --quiet " + dir + "/head.toml --out " + dir + "/out";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const Ply p = readPly(dir + "/out/head.ply");
  EXPECT_GT(p.count, 1000u);
  EXPECT_TRUE(hasComment(p, "scene " + dir + "/head.toml"));
  EXPECT_TRUE(fs::exists(dir + "/out/head.png"));
}
