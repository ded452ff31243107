// The volumeflies command as users run it: the demo renders, its SVG holds
// one path per dot, outputs are reproducible, and bad input exits 2 with one
// line naming the file and writes nothing.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <regex>

#include <nlohmann/json.hpp>

#include "core/file_io.h"
#include "scene/runner.h"
#include "test_support.h"

using namespace vf;
namespace fs = std::filesystem;

namespace {
using Result = test::CliResult;
Result run(const std::string& args) { return test::runCli(args); }

size_t countOf(const std::string& text, const std::string& needle) {
  size_t n = 0;
  for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

// `bench ARGS` as JSON, one run at iso 127.5, on a small sphere scan
// written to dir/s.vdb: it exits 0 and each key stands once a row (rows 0:
// at least once).
::testing::AssertionResult benchReports(const std::string& dir, const std::string& args,
                                        std::initializer_list<const char*> keys, size_t rows, Result* out = nullptr) {
  const Result p = run("phantom -q --shape sphere --size 40 -o " + dir + "/s.vdb");
  if (p.code != 0) return ::testing::AssertionFailure() << "phantom exited " << p.code << ": " << p.err;
  const Result b = run("bench " + args + " -q --json --runs 1 --iso 127.5 --volume " + dir + "/s.vdb");
  if (b.code != 0) return ::testing::AssertionFailure() << "bench exited " << b.code << ": " << b.err;
  for (const char* key : keys)
    if (rows ? countOf(b.out, key) != rows : countOf(b.out, key) == 0)
      return ::testing::AssertionFailure() << key << " " << countOf(b.out, key) << " times, not " << rows << ", in "
                                           << b.out;
  if (out) *out = b;
  return ::testing::AssertionSuccess();
}

std::vector<std::string> filesIn(const std::string& dir) {
  std::vector<std::string> names;
  if (fs::exists(dir))
    for (auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  return names;
}
}  // namespace

TEST(Cli, DemoRendersTheHeadWithOneSvgSubpathPerDot) {
  std::string dir = test::scratchDir();
  Result r = run("demo --quiet --out " + dir);
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"head.svg", "head.pdf", "head.png"}) EXPECT_TRUE(fs::exists(dir + "/" + f)) << f;
  EXPECT_NE(r.out.find(dir + "/head.svg"), std::string::npos) << "prints where the files are";

  // The expected dots: the same scene through the library.
  Scene s = parseSceneText(defaultSceneText(), "<default scene>", "");
  Session session;
  const SceneVolumes vol = loadSceneVolumes(session, s);
  runScripts(session, s, vol, RunOptions{});
  Drawing d = renderView(session, s, vol, sceneViews(s, vol).front(), 2);
  ASSERT_GT(d.dotCount(), 5000u);
  std::string svg = readFileText(dir + "/head.svg");
  EXPECT_EQ(countOf(svg, "h0"), d.dotCount()) << "a dot is a zero-length round-capped subpath";
  EXPECT_EQ(countOf(svg, "<circle "), 0u);
  EXPECT_EQ(countOf(svg, "inkscape:groupmode=\"layer\""), d.layers.size()) << "one layer per swarm";
  EXPECT_EQ(readFileBytes(dir + "/head.png", ResourceLimits{}).size() > 1000, true);
}

TEST(Cli, SameSceneAndSeedGiveIdenticalBytes) {
  std::string a = test::scratchDir() + "/a", b = test::scratchDir() + "/b";
  ASSERT_EQ(run("demo -q --threads 1 --out " + a).code, 0);
  ASSERT_EQ(run("demo -q --threads 2 --out " + b).code, 0);
  for (const char* f : {"head.svg", "head.pdf", "head.png"})
    EXPECT_EQ(readFileBytes(a + "/" + f, ResourceLimits{}), readFileBytes(b + "/" + f, ResourceLimits{})) << f;
}

TEST(Cli, BadSceneExitsTwoWithOneLineAndWritesNothing) {
  std::string dir = test::scratchDir();
  std::string scene = dir + "/bad.toml";
  test::writeText(scene, "[volume]\nphantom = \"sphere\"\nsize = 24\n[output]\nfiles = [\"x.svg\"]\n"
                         "[[swarm]]\n[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 9000\n"
                         "[swarm.visualiser]\ntype = \"Dots\"\n");
  Result r = run("render -q " + scene + " --out " + dir + "/out");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(countOf(r.err, "\n"), 1u) << r.err;
  EXPECT_NE(r.err.find("bad.toml:9"), std::string::npos) << r.err;
  EXPECT_TRUE(filesIn(dir + "/out").empty());
}

TEST(Cli, BadVolumeExitsTwoAndConvertWritesNothing) {
  std::string dir = test::scratchDir();
  test::writeText(dir + "/broken.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 4 4\nencoding: raw\n\nabc");
  Result r = run("convert " + dir + "/broken.nrrd " + dir + "/out.vdb");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("broken.nrrd"), std::string::npos) << r.err;
  EXPECT_EQ(countOf(r.err, "\n"), 1u) << r.err;
  EXPECT_EQ(filesIn(dir), std::vector<std::string>{"broken.nrrd"});
  EXPECT_EQ(run("info " + dir + "/missing.vti").code, 2);
  EXPECT_EQ(run("render").code, 2) << "usage errors exit 2";
  EXPECT_EQ(run("--help").code, 0);
}

TEST(Cli, PhantomConvertInfoRoundTrip) {
  std::string dir = test::scratchDir();
  ASSERT_EQ(run("phantom -q --shape torus --size 32 -o " + dir + "/t.vdb").code, 0);
  Result r = run("info --json " + dir + "/t.vdb");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["dims"], nlohmann::json({32, 32, 32})) << r.out;
  EXPECT_EQ(j["type"], "uint8") << r.out;
  EXPECT_EQ(j["space"], "LPS") << r.out;
  ASSERT_FALSE(j["suggested_iso"].empty()) << r.out;
  for (const char* key : {"raw", "normalised", "percent", "separates"})
    EXPECT_TRUE(j["suggested_iso"][0].contains(key)) << key;
  EXPECT_EQ(j["histogram"]["counts"].size(), 256u);
}

TEST(Cli, EveryFormatsBadInputExitsTwoAndConvertWritesNothing) {
  std::string dir = test::scratchDir();
  struct Case { std::string name, content, problem; };
  std::string nii(348, '\0');
  const int32_t hdr = 348;
  std::memcpy(&nii[0], &hdr, 4);
  std::vector<Case> cases = {
      {"short.nrrd", "NRRD0004\ntype: uint16\ndimension: 3\nsizes: 8 8 8\nendian: little\nencoding: raw\n\nxx", ""},
      {"huge.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 100000 100000 100000\nencoding: raw\n\nx", "GiB"},
      {"lying.mha", "ObjectType = Image\nNDims = 3\nDimSize = 4 4 4\nElementType = MET_UCHAR\nElementDataFile = LOCAL\nabc", ""},
      {"corrupt.mha", "ObjectType = Image\nNDims = 3\nDimSize = 4 4 4\nElementType = MET_UCHAR\nCompressedData = True\n"
                      "ElementDataFile = LOCAL\n\x78\x9c garbage", ""},
      {"bad.vti", "<VTKFile type=\"ImageData\"><ImageData WholeExtent=\"0 3 0 3 0 3\">", ""},
      {"trunc.nii", nii.substr(0, 200), ""},
      {"bad.desc", "file: missing.raw\ndims: 4 4 4\ntype: uint8\n", ""},
      {"unknown.desc", "file: x.raw\ndims: 4 4 4\ntype: uint8\nspacnig: 1 1 1\n", "spacnig"},
      {"broken.vdb", "not a vdb file at all", ""},
      {"scan.xyz", "whatever", "unknown volume format"},
  };
  for (const auto& c : cases) {
    test::writeText(dir + "/" + c.name, c.content);
    Result r = run("convert " + dir + "/" + c.name + " " + dir + "/out.vdb");
    EXPECT_EQ(r.code, 2) << c.name << ": " << r.err;
    EXPECT_EQ(countOf(r.err, "\n"), 1u) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.name), std::string::npos) << c.name << ": " << r.err;
    if (!c.problem.empty()) EXPECT_NE(r.err.find(c.problem), std::string::npos) << c.name << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir + "/out.vdb")) << c.name;
    EXPECT_EQ(run("info " + dir + "/" + c.name).code, 2) << c.name;
  }
  for (auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << "temporary file left behind";
}

TEST(Cli, StatsAndBenchReportTheirFields) {
  std::string dir = test::scratchDir();
  Result st = run("stats --json --each-step " + std::string(VF_SOURCE_DIR) + "/samples/sphere-floaters.toml");
  ASSERT_EQ(st.code, 0) << st.err;
  for (const char* key : {"\"particles\"", "\"surface_error_mean\"", "\"surface_error_max\"", "\"nn_mean\"",
                          "\"nn_cv\"", "\"nn_clumps\"", "\"nn_holes\"", "\"lattice\"", "\"off_surface\"", "\"energy\""})
    EXPECT_NE(st.out.find(key), std::string::npos) << key << " in " << st.out;
  // The sphere's located and redistributed flies all lie on its surface.
  EXPECT_NE(st.out.find("\"off_surface\": 0"), std::string::npos) << st.out;
  EXPECT_NE(st.out.find("1:InitIsoBruteforce"), std::string::npos);
  EXPECT_NE(st.out.find("2:DistributeFloaters"), std::string::npos);

  ASSERT_TRUE(benchReports(dir, "particles --dx 0.05",
                           {"\"dx\"", "\"particles\"", "\"locate_s\"", "\"floaters25_s\"", "\"random25_s\"",
                            "\"ref_ratio\"", "\"peak_mb\""},
                           0));
  EXPECT_EQ(run("bench particles -q --volume " + dir + "/missing.vti").code, 2);
}

TEST(Cli, BackendChoiceAndMissingDevice) {
  std::string dir = test::scratchDir();
  std::string scene = std::string(VF_SOURCE_DIR) + "/samples/sphere-floaters.toml";
  Result ref = run("render -q --backend reference " + scene + " --out " + dir + "/ref");
  ASSERT_EQ(ref.code, 0) << ref.err;
  Result bad = run("render -q --backend opencl --device nosuchdevice " + scene + " --out " + dir + "/bad");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("nosuchdevice"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir + "/bad"));
  EXPECT_EQ(run("render -q --backend cuda " + scene).code, 2);
}

TEST(Cli, CheckVisibilityReportsRowsAndAPicture) {
  std::string dir = test::scratchDir();
  std::string scene = readFileText(std::string(VF_SOURCE_DIR) + "/samples/sphere-floaters.toml");
  const std::string marker = "[[swarm.script]]";
  scene.insert(scene.find(marker), "filter = true\n\n");
  writeFileAtomically(dir + "/s.toml", scene);
  Result r = run("check-visibility -q --json --views 0:0 120:30 --png " + dir + "/agree.png " + dir + "/s.toml");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* key : {"\"swarm\"", "\"view\"", "\"front_facing\"", "\"visible_splat\"", "\"visible_truth\"",
                          "\"precision\"", "\"recall\"", "\"f1\""})
    EXPECT_EQ(countOf(r.out, key), 2u) << key << " in " << r.out;
  EXPECT_TRUE(fs::exists(dir + "/agree-az0_el0.png"));
  EXPECT_TRUE(fs::exists(dir + "/agree-az120_el30.png"));
  // A sphere hides nothing of itself from the front: splatting and truth agree closely.
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["rows"].size(), 2u);
  EXPECT_GT(j["rows"][0]["f1"].get<double>(), 0.95) << r.out;

  Result bad = run("check-visibility -q --views 0:x " + dir + "/s.toml");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--views"), std::string::npos) << bad.err;
  EXPECT_EQ(run("check-visibility -q --png " + dir + "/a.gif " + dir + "/s.toml").code, 2);
  Result truth = run("check-visibility -q --truth mesh " + dir + "/s.toml");
  EXPECT_EQ(truth.code, 2);
  EXPECT_NE(truth.err.find("--truth"), std::string::npos) << truth.err;
  EXPECT_EQ(run("check-visibility -q --tolerance -1 " + dir + "/s.toml").code, 2);
  EXPECT_EQ(run("check-visibility -q --radius 0 " + dir + "/s.toml").code, 2);
  EXPECT_EQ(run("check-visibility -q --radius 1 2 --png " + dir + "/b.png " + dir + "/s.toml").code, 2);
  // A sweep gives one row per combination and view.
  Result sweep = run("check-visibility -q --json --views 0:0 --radius 1 1.5 --length 2 4 " + dir + "/s.toml");
  ASSERT_EQ(sweep.code, 0) << sweep.err;
  EXPECT_EQ(countOf(sweep.out, "\"f1\""), 4u) << sweep.out;
  Result none = run("check-visibility -q " + std::string(VF_SOURCE_DIR) + "/samples/sphere-floaters.toml");
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.err.find("no swarm filters"), std::string::npos) << none.err;
  EXPECT_EQ(std::count(none.err.begin(), none.err.end(), '\n'), 1) << none.err;
}

TEST(Cli, BenchVisibilityReportsItsFields) {
  std::string dir = test::scratchDir();
  ASSERT_TRUE(benchReports(dir, "visibility --dx 0.05 0.03",
                           {"\"dx\"", "\"particles\"", "\"splat_s\"", "\"embree_s\"", "\"peak_mb\"",
                            "\"triangles\"", "\"truth_rays\"", "\"mrays_per_s\""},
                           2));
  EXPECT_EQ(run("bench visibility -q --volume " + dir + "/missing.vti").code, 2);
}

TEST(Cli, BenchStippleReportsItsFields) {
  std::string dir = test::scratchDir();
  Result b;
  ASSERT_TRUE(benchReports(dir, "stipple --dx 0.05 0.03 --resolution 256",
                           {"\"dx\"", "\"particles\"", "\"dots\"", "\"visibility_s\"", "\"stipple_s\"",
                            "\"write_svg_s\"", "\"write_pdf_s\"", "\"write_png_s\"", "\"svg_mb\"",
                            "\"svg_bytes_per_dot\""},
                           2, &b));
  // A lit sphere seen from outside gets dots where it turns away from the light.
  EXPECT_GT(nlohmann::json::parse(b.out)["rows"][0]["dots"].get<size_t>(), 0u) << b.out;
  EXPECT_EQ(run("bench stipple -q --volume " + dir + "/missing.vti").code, 2);
  EXPECT_EQ(run("bench stipple -q --resolution 8 --volume " + dir + "/s.vdb").code, 2);
}

TEST(Cli, BenchHatchingAndContoursReportTheirFields) {
  std::string dir = test::scratchDir();
  ASSERT_TRUE(benchReports(dir, "hatching --dx 0.05",
                           {"\"particles\"", "\"blur_s\"", "\"curvature_s\"", "\"smooth25_s\"",
                            "\"smooth_ref_ratio\"", "\"trace1_s\"", "\"trace2_s\"", "\"peak_mb\""},
                           1));
  ASSERT_TRUE(benchReports(dir, "contours --dx 0.05",
                           {"\"particles\"", "\"contour_curvature_s\"", "\"contour_isodepth_s\"",
                            "\"links_s\"", "\"distribute_links25_s\""},
                           1));
  EXPECT_EQ(run("bench contours -q --volume " + dir + "/missing.vti").code, 2);
}

// Section 4 of issue 10, as a new user meets it.
TEST(Cli, MisspeltCommandIsNamedWithTheNearestOne) {
  Result r = run("rendr x.toml");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("volumeflies: error: unknown command 'rendr' (did you mean render?)"), std::string::npos) << r.err;
  EXPECT_EQ(countOf(r.err, "\n"), 1u) << r.err;
  // CLI11's own errors carry the tool's prefix and stay one line.
  Result missing = run("render");
  EXPECT_EQ(missing.code, 2);
  EXPECT_EQ(missing.err.rfind("volumeflies: error: render: ", 0), 0u) << missing.err;
  EXPECT_EQ(countOf(missing.err, "\n"), 1u) << missing.err;
  Result option = run("render --no-such-option x.toml");
  EXPECT_EQ(option.code, 2);
  EXPECT_EQ(option.err.rfind("volumeflies: error:", 0), 0u) << option.err;
}

namespace {
std::string sphereScene(const std::string& script, const std::string& swarmKeys = "") {
  return "[volume]\nphantom = \"sphere\"\nsize = 32\n[output]\nfiles = [\"out.svg\"]\n[[swarm]]\nname = \"ball\"\n" +
         swarmKeys + script + "[swarm.visualiser]\ntype = \"Dots\"\n";
}
}  // namespace

TEST(Cli, ZeroFliesIsAnErrorUnlessTheSceneAllowsIt) {
  std::string dir = test::scratchDir();
  const std::string script = "[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 127.5\nstep = 2\n";
  test::writeText(dir + "/empty.toml", sphereScene(script));
  Result r = run("render -q " + dir + "/empty.toml --out " + dir + "/out");
  EXPECT_EQ(r.code, 2) << r.err;
  for (const char* f : {"empty.toml:7", "swarm \"ball\"", "no flies", "iso-value 127.5 raw", "data range 0..",
                        "step 2", "allow_empty"})
    EXPECT_NE(r.err.find(f), std::string::npos) << f << " in " << r.err;
  EXPECT_EQ(countOf(r.err, "\n"), 1u) << r.err;
  EXPECT_TRUE(filesIn(dir + "/out").empty());
  test::writeText(dir + "/allowed.toml", sphereScene(script, "allow_empty = true\n"));
  Result ok = run("render -q " + dir + "/allowed.toml --out " + dir + "/out");
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_TRUE(fs::exists(dir + "/out/out.svg"));
}

TEST(Cli, IsoAtTheEndOfTheRangeSaysSoOnce) {
  std::string dir = test::scratchDir();
  // The sphere phantom spans 0..255 exactly.
  test::writeText(dir + "/top.toml", sphereScene("[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 255\n"));
  Result r = run("render -q " + dir + "/top.toml --out " + dir + "/out");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("iso-value 255 raw is the data's maximum"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("(raw 255)"), std::string::npos) << "repeats itself: " << r.err;
  EXPECT_EQ(r.err.find("outside"), std::string::npos) << r.err;
  test::writeText(dir + "/pct.toml", sphereScene("[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 46.67%\n"));
  Result p = run("render -q " + dir + "/pct.toml --out " + dir + "/out");
  EXPECT_EQ(p.code, 2);
  EXPECT_NE(p.err.find("pct.toml:10"), std::string::npos) << p.err;
  EXPECT_NE(p.err.find("iso = \"46.67%\""), std::string::npos) << p.err;
}

TEST(Cli, TinyStepIsRefusedWithTheStepThatFits) {
  std::string dir = test::scratchDir();
  test::writeText(dir + "/tiny.toml",
                  sphereScene("[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 127.5\nstep = 0.0005\n"));
  const auto start = std::chrono::steady_clock::now();
  Result r = run("render -q --max-particles 100000 " + dir + "/tiny.toml --out " + dir + "/out");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r.code, 2) << r.err;
  for (const char* f : {"tiny.toml:11", "'step' 0.0005", "flies", "--max-particles", "or larger would fit"})
    EXPECT_NE(r.err.find(f), std::string::npos) << f << " in " << r.err;
  EXPECT_LT(seconds, 20.0) << "refused before the work, not after";
  EXPECT_TRUE(filesIn(dir + "/out").empty());
  // The suggested step does fit.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.err, m, std::regex("step ([0-9.e-]+) or larger would fit"))) << r.err;
  test::writeText(dir + "/fits.toml", sphereScene("[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 127.5\nstep = " +
                                                  m[1].str() + "\n"));
  Result fits = run("stats -q --json --max-particles 100000 " + dir + "/fits.toml");
  ASSERT_EQ(fits.code, 0) << fits.err;
  const size_t made = nlohmann::json::parse(fits.out)[0]["particles"].get<size_t>();
  EXPECT_LE(made, 100000u);
  EXPECT_GT(made, 50000u) << "the estimate is close, not wildly cautious";
  // Memory is checked the same way.
  Result mem = run("render -q --max-memory 20M " + dir + "/fits.toml --out " + dir + "/out");
  EXPECT_EQ(mem.code, 2);
  EXPECT_NE(mem.err.find("--max-memory limit of 20 MiB"), std::string::npos) << mem.err;
  EXPECT_EQ(run("render -q --max-memory lots " + dir + "/fits.toml").code, 2);
}

TEST(Cli, CountParametersAreBoundedAndListed) {
  std::string dir = test::scratchDir();
  test::writeText(dir + "/forever.toml",
                  sphereScene("[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 127.5\nstep = 0.05\n"
                              "[[swarm.script]]\ntype = \"DistributeRandom\"\nsteps = 4294967295\n"));
  Result r = run("render -q " + dir + "/forever.toml --out " + dir + "/out");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("'steps' must be 1..100000, got 4294967295"), std::string::npos) << r.err;
  Result list = run("list");
  ASSERT_EQ(list.code, 0);
  std::smatch m;
  EXPECT_TRUE(std::regex_search(list.out, m, std::regex("steps +integer +default 25 +range 1\\.\\.100000;")))
      << list.out;
}

TEST(Cli, AnOutputNeverReplacesAnInput) {
  std::string dir = test::scratchDir();
  ASSERT_EQ(run("phantom -q --shape sphere --size 24 -o " + dir + "/a.vdb").code, 0);
  const auto before = readFileBytes(dir + "/a.vdb", ResourceLimits{});
  Result r = run("convert " + dir + "/a.vdb " + dir + "/a.vdb");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("is the input"), std::string::npos) << r.err;
  Result dots = run("convert " + dir + "/a.vdb " + dir + "/./a.vdb");
  EXPECT_EQ(dots.code, 2) << "the same file by another spelling";
  fs::create_symlink(dir + "/a.vdb", dir + "/link.vdb");
  EXPECT_EQ(run("convert " + dir + "/a.vdb " + dir + "/link.vdb").code, 2) << "the same file through a link";
  EXPECT_EQ(readFileBytes(dir + "/a.vdb", ResourceLimits{}), before);
  // A render whose output is (a link to) its own scene file.
  test::writeText(dir + "/s.toml", sphereScene("[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 127.5\nstep = 0.05\n"));
  const std::string sceneText = readFileText(dir + "/s.toml");
  fs::create_directories(dir + "/out");
  fs::create_symlink(dir + "/s.toml", dir + "/out/out.svg");
  Result over = run("render -q " + dir + "/s.toml --out " + dir + "/out");
  EXPECT_EQ(over.code, 2);
  EXPECT_NE(over.err.find("is the input"), std::string::npos) << over.err;
  EXPECT_EQ(readFileText(dir + "/s.toml"), sceneText);
}

TEST(Cli, WritingThroughASymbolicLinkKeepsTheLink) {
  std::string dir = test::scratchDir();
  test::writeText(dir + "/s.toml", sphereScene("[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 127.5\nstep = 0.05\n"));
  fs::create_directories(dir + "/out");
  fs::create_directories(dir + "/real");
  test::writeText(dir + "/real/picture.svg", "old");
  fs::create_symlink("../real/picture.svg", dir + "/out/out.svg");  // relative to the link's folder
  Result r = run("render -q " + dir + "/s.toml --out " + dir + "/out");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(dir + "/out/out.svg"));
  const std::string svg = readFileText(dir + "/real/picture.svg");
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  for (const auto& name : filesIn(dir + "/real")) EXPECT_EQ(name, "picture.svg") << "no temporary file left";
}

TEST(Cli, TinyStepOnARealScanIsRefusedAtOnceAndInfoNamesItsFrame) {
  VF_REQUIRE_SHARED(lidc, "LIDC2.mha");
  const std::string dir = test::scratchDir();
  const std::string scene = std::string(VF_SOURCE_DIR) + "/samples/lidc2-skin-bone.toml";
  const auto start = std::chrono::steady_clock::now();
  Result r = run("render -q --max-memory 4G " + scene + " --set swarm.1.script.1.step=0.0005 --out " + dir);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r.code, 2) << r.err;
  for (const char* f : {"swarm \"skin\"", "'step' 0.0005", "flies", "--max-memory limit of 4.0 GiB", "or larger would fit"})
    EXPECT_NE(r.err.find(f), std::string::npos) << f << " in " << r.err;
  EXPECT_LT(seconds, 10.0) << "estimated, not run (the run took 135 s and 3 GB)";
  EXPECT_TRUE(filesIn(dir).empty());
  Result info = run("info " + lidc);
  ASSERT_EQ(info.code, 0) << info.err;
  EXPECT_NE(info.out.find("frame:     LPS"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("LPS dir:   [1 0 0] [0 -1 0] [0 0 -1]"), std::string::npos) << info.out;
}
