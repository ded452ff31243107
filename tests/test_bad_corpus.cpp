// The malformed-input corpus (issue 10, section 7; docs/robustness.md):
// tests/make_bad_corpus.py writes the cases into the test's scratch folder
// and every one goes through the CLI as a user would give it: `info FILE`
// for volumes, `render SCENE` for scenes. Each must exit 2 with one line on
// stderr naming the file at fault, write no output, and finish promptly.
#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "test_support.h"

namespace fs = std::filesystem;

namespace {

struct Case {
  std::string command, file, names, what;
};

std::vector<Case> readCases(const std::string& manifest) {
  std::vector<Case> cases;
  std::ifstream in(manifest);
  for (std::string line; std::getline(in, line);) {
    std::istringstream row(line);
    Case c;
    std::getline(row, c.command, '\t');
    std::getline(row, c.file, '\t');
    std::getline(row, c.names, '\t');
    std::getline(row, c.what);
    cases.push_back(c);
  }
  return cases;
}

std::set<std::string> listing(const std::string& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(dir)) names.insert(e.path().string());
  return names;
}

}  // namespace

TEST(BadCorpus, EveryCaseExitsTwoWithOneLineNamingTheFileAndNoOutput) {
  const std::string dir = vf::test::scratchDir() + "/corpus";
  const std::string make = "python3 " + std::string(VF_SOURCE_DIR) + "/tests/make_bad_corpus.py " +
                           dir + " " + VF_BINARY + " >/dev/null";
  ASSERT_EQ(std::system(make.c_str()), 0) << make;
  const std::vector<Case> cases = readCases(dir + "/cases.tsv");
  ASSERT_GE(cases.size(), 50u) << "the corpus should hold at least 50 cases";

  const std::set<std::string> before = listing(dir);
  std::set<std::string> commands;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.file + " (" + c.what + ")");
    const std::string path = dir + "/" + c.file;
    const std::string out = dir + "/out-" + c.file;
    const std::string args = c.command == "render" ? "render --quiet " + path + " --out " + out
                                                   : c.command + " --quiet " + path;
    const auto start = std::chrono::steady_clock::now();
    const vf::test::CliResult r = vf::test::runCli(args);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_FALSE(r.err.empty());
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "not one line: " << r.err;
    EXPECT_NE(r.err.find(c.names), std::string::npos) << "does not name " << c.names << ": " << r.err;
    EXPECT_EQ(r.out, "") << "nothing on stdout when refusing";
    EXPECT_FALSE(fs::exists(out)) << "output folder created for a refused scene";
    // Not a timing benchmark: a generous bound that only a hang or a
    // gigabyte allocation would exceed.
    EXPECT_LT(seconds, 20.0) << "took " << seconds << " s";
    commands.insert(c.command);
  }
  EXPECT_EQ(listing(dir), before) << "a refused input left a file behind";
  EXPECT_EQ(commands, (std::set<std::string>{"info", "render"}));
}
