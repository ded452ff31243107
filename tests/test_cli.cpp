// The volumeflies command as users run it: the demo renders, its SVG holds
// one path per dot, outputs are reproducible, and bad input exits 2 with one
// line naming the file and writes nothing.
#include <cstdio>
#include <filesystem>
#include <regex>

#include "core/file_io.h"
#include "scene/runner.h"
#include "test_support.h"

using namespace vf;
namespace fs = std::filesystem;

namespace {
struct Result {
  int code;
  std::string out, err;
};

Result run(const std::string& args) {
  std::string dir = fs::temp_directory_path() / "vf-cli";
  fs::create_directories(dir);
  std::string errFile = dir + "/stderr-" + std::to_string(::getpid()) + ".txt";
  std::string cmd = std::string(VF_BINARY) + " " + args + " 2>" + errFile;
  Result r{0, "", ""};
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = readFileText(errFile);
  return r;
}

size_t countOf(const std::string& text, const std::string& needle) {
  size_t n = 0;
  for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

std::vector<std::string> filesIn(const std::string& dir) {
  std::vector<std::string> names;
  if (fs::exists(dir))
    for (auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  return names;
}
}  // namespace

TEST(Cli, DemoRendersTheHeadWithOneSvgPathPerDot) {
  std::string dir = test::scratchDir();
  Result r = run("demo --quiet --out " + dir);
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"head.svg", "head.pdf", "head.png"}) EXPECT_TRUE(fs::exists(dir + "/" + f)) << f;
  EXPECT_NE(r.out.find(dir + "/head.svg"), std::string::npos) << "prints where the files are";

  // The expected dots: the same scene through the library.
  Scene s = parseSceneText(defaultSceneText(), "<default scene>", "");
  Progress quiet(true);
  Volume vol = loadSceneVolume(s, quiet);
  runScripts(s, vol, RunOptions{}, quiet);
  Drawing d = visualise(s, vol);
  ASSERT_GT(d.dotCount(), 5000u);
  std::string svg = readFileText(dir + "/head.svg");
  EXPECT_EQ(countOf(svg, "<path "), d.dotCount());
  EXPECT_EQ(readFileBytes(dir + "/head.png").size() > 1000, true);
}

TEST(Cli, SameSceneAndSeedGiveIdenticalBytes) {
  std::string a = test::scratchDir() + "/a", b = test::scratchDir() + "/b";
  ASSERT_EQ(run("demo -q --threads 1 --out " + a).code, 0);
  ASSERT_EQ(run("demo -q --threads 2 --out " + b).code, 0);
  for (const char* f : {"head.svg", "head.pdf", "head.png"})
    EXPECT_EQ(readFileBytes(a + "/" + f), readFileBytes(b + "/" + f)) << f;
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
  EXPECT_NE(r.out.find("\"dims\": [32, 32, 32]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"type\": \"uint8\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"suggested_iso\": [{"), std::string::npos) << r.out;
}
