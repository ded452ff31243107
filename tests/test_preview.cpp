// Issue 23 §2: the preview's request handlers without a browser or a port:
// the token, per-view changes that redraw only, script changes that re-run
// from their step, refusals worded as the CLI words them (and leaving the
// preview as it was), body limits, save and export.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/session.h"
#include "preview/preview_http.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace vf;

namespace {

const char* kScene = R"(seed = 2
[volume]
phantom = "sphere"
size = 32
[output]
files = ["s.svg"]
width_mm = 50
height_mm = 50
dpi = 72
[[swarm]]
name = "ball"
filter = true
[[swarm.script]]
type = "InitIsoBruteforce"
iso = 127.5
step = 0.02
[[swarm.script]]
type = "DistributeFloaters"
steps = 2
[swarm.visualiser]
type = "StippleScaled"
threshold = 1.0
)";

struct Preview {
  fs::path dir;
  Session session;
  std::unique_ptr<PreviewState> state;
  std::unique_ptr<PreviewHandler> handler;
  static PreviewOptions twoThreads() {
    PreviewOptions opt;
    opt.run.threads = 2;
    return opt;
  }
  explicit Preview(const std::string& name, const std::string& scene = kScene, const PreviewOptions& opt = twoThreads())
      : dir(fs::path(test::scratchDir()) / name) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    test::writeText((dir / "s.toml").string(), scene);
    state = std::make_unique<PreviewState>(session, (dir / "s.toml").string(), opt);
    handler = std::make_unique<PreviewHandler>(*state, "secret");
  }
  HttpReply get(const std::string& path, const std::string& token = "secret") {
    return handler->handle({"GET", path, token, ""});
  }
  HttpReply post(const std::string& path, const std::string& body) {
    return handler->handle({"POST", path, "secret", body});
  }
  nlohmann::json json(const HttpReply& r) { return nlohmann::json::parse(r.body); }
};

}  // namespace

TEST(Preview, TokenPageAndState) {
  Preview p("preview-state");
  EXPECT_EQ(p.get("/api/state", "").status, 403);
  EXPECT_EQ(p.get("/api/state", "secreT").status, 403);
  EXPECT_EQ(p.get("/", "wrong").status, 403);
  const HttpReply page = p.get("/");
  ASSERT_EQ(page.status, 200);
  EXPECT_NE(page.body.find("app.js?token=secret"), std::string::npos) << "the page carries its token";
  EXPECT_EQ(page.body.find("{{TOKEN}}"), std::string::npos);
  EXPECT_EQ(page.body.find("http"), std::string::npos) << "no outside resources";
  EXPECT_EQ(p.get("/app.js").status, 200);
  EXPECT_EQ(p.get("/nothing").status, 404);

  const auto s = p.json(p.get("/api/state"));
  ASSERT_EQ(s["swarms"].size(), 1u);
  const auto& ball = s["swarms"][0];
  EXPECT_EQ(ball["visualiser"]["type"], "StippleScaled");
  bool threshold = false;
  for (const auto& q : ball["visualiser"]["params"])
    if (q["key"] == "swarm.1.visualiser.threshold") threshold = q["value"] == 1.0;
  EXPECT_TRUE(threshold) << "the current value of a visualiser parameter";
  ASSERT_EQ(ball["script"].size(), 2u);
  EXPECT_EQ(ball["script"][0]["params"][0]["key"], "swarm.1.script.1.iso");
  EXPECT_EQ(s["volumes"][0]["histogram"].size(), 64u);
  EXPECT_FALSE(s["volumes"][0]["suggestions"].empty()) << "as info suggests them";
  const std::string svg = p.get("/api/view.svg").body;
  EXPECT_NE(svg.find("<svg"), std::string::npos);
}

TEST(Preview, PerViewChangesRedrawOnlyAndScriptChangesReRunFromTheirStep) {
  Preview p("preview-set");
  const auto before = p.json(p.get("/api/state"));
  const std::string svg0 = p.get("/api/view.svg").body;
  auto r = p.post("/api/set", R"({"set": {"swarm.1.visualiser.threshold": 0.4, "camera.azimuth": 40}})");
  ASSERT_EQ(r.status, 200) << r.body;
  auto s = p.json(r);
  EXPECT_TRUE(s["render"]["rerun"].empty()) << "no script ran again";
  EXPECT_LT(s["render"]["dots"].get<int>(), before["render"]["dots"].get<int>());
  EXPECT_EQ(s["camera"]["azimuth"], 40.0);
  EXPECT_NE(p.get("/api/view.svg").body, svg0);
  EXPECT_EQ(s["swarms"][0]["flies"], before["swarms"][0]["flies"]) << "the same flies";

  r = p.post("/api/set", R"({"set": {"swarm.1.script.2.steps": 3}})");
  ASSERT_EQ(r.status, 200) << r.body;
  s = p.json(r);
  ASSERT_EQ(s["render"]["rerun"].size(), 1u);
  EXPECT_EQ(s["render"]["rerun"][0], "ball");

  // A refusal, worded as the CLI words it, leaves the preview as it was.
  const std::string shown = p.get("/api/view.svg").body;
  for (const char* bad : {R"({"set": {"camera.elevation": 120}})", R"({"set": {"swarm.1.visualiser.no_such": 1}})",
                          R"({"set": {"swarm.1.script.1.iso": 1000}})", R"({"set": {"camera.azimuth": null}})",
                          R"({"set": {"../x": 1}})", R"({"set": [1]})", R"({"set": )", R"({"nothing": 1})"}) {
    r = p.post("/api/set", bad);
    EXPECT_EQ(r.status, 400) << bad << " -> " << r.body;
    const std::string msg = p.json(r)["error"];
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    EXPECT_FALSE(msg.empty());
  }
  // Bytes that are not UTF-8 come back as U+FFFD in the message, not as an
  // exception out of the handler (fuzz_preview found it).
  r = p.post("/api/set", "{\"set\": {\"\xb3\": 1}}");
  EXPECT_EQ(r.status, 400) << r.body;
  EXPECT_FALSE(p.json(r)["error"].get<std::string>().empty());
  // A number past a double's range is malformed JSON too, not a 500.
  r = p.post("/api/set", R"({"set": {"camera.zoom": 7e777}})");
  EXPECT_EQ(r.status, 400) << r.body;
  EXPECT_EQ(p.get("/api/view.svg").body, shown);
  EXPECT_EQ(p.json(p.get("/api/state"))["camera"]["azimuth"], 40.0);
  EXPECT_EQ(p.post("/api/set", std::string(kMaxPreviewBody + 1, ' ')).status, 413);
  EXPECT_EQ(p.handler->handle({"GET", "/api/set", "secret", ""}).status, 405);
}

TEST(Preview, SavedSceneRendersTheBytesExportWrote) {
  Preview p("preview-save");
  ASSERT_EQ(p.post("/api/set", R"({"set": {"swarm.1.visualiser.threshold": 0.55, "camera.zoom": 1.3}})").status, 200);
  // Re-run from step 2 on the kept flies of step 1: the same as a whole run.
  ASSERT_EQ(p.post("/api/set", R"({"set": {"swarm.1.script.2.steps": 4}})").status, 200);
  auto r = p.post("/api/save", "{}");
  ASSERT_EQ(r.status, 200) << r.body;
  const fs::path tuned = p.json(r)["path"].get<std::string>();
  EXPECT_EQ(tuned, p.dir / "s.tuned.toml");
  EXPECT_NE(test::readText(tuned).find("threshold = 0.55\n"), std::string::npos) << "floats as a person writes them";
  EXPECT_EQ(test::readText(p.dir / "s.toml"), kScene) << "the original is never touched";
  EXPECT_EQ(p.post("/api/save", "{}").status, 409) << "an existing tuned file needs overwrite";
  EXPECT_EQ(p.post("/api/save", R"({"overwrite": true})").status, 200);
  r = p.post("/api/export", "{}");
  ASSERT_EQ(r.status, 200) << r.body;
  const fs::path exported = p.dir / "s.svg";
  ASSERT_TRUE(fs::exists(exported));
  const auto cli = test::runCli("render " + tuned.string() + " --quiet --out " + (p.dir / "cli").string());
  ASSERT_EQ(cli.code, 0) << cli.err;
  EXPECT_EQ(test::readText(p.dir / "cli" / "s.svg"), test::readText(exported)) << "the tuned scene renders what export wrote";
  EXPECT_EQ(test::readText(exported), p.get("/api/view.svg").body) << "and what the preview showed";

  ASSERT_EQ(p.post("/api/set", R"({"set": {"output.files": ["../escape.svg"]}})").status, 200);
  r = p.post("/api/export", "{}");
  EXPECT_EQ(r.status, 400) << r.body;
  EXPECT_FALSE(fs::exists(p.dir.parent_path() / "escape.svg"));
}

TEST(Preview, AZoomReRunsAScriptThatMeasuresOnThePage) {
  std::string scene = kScene;
  scene.replace(scene.find("step = 0.02"), 11, "step_mm = 2");
  Preview p("preview-page-lengths", scene);
  auto r = p.post("/api/set", R"({"set": {"camera.zoom": 1.5}})");
  ASSERT_EQ(r.status, 200) << r.body;
  const auto s = p.json(r);
  ASSERT_EQ(s["render"]["rerun"].size(), 1u) << "step_mm is a length on the page: the lattice follows the zoom";
  r = p.post("/api/set", R"({"set": {"camera.azimuth": 70}})");
  EXPECT_TRUE(p.json(r)["render"]["rerun"].empty()) << "turning keeps the page's scale";
}

TEST(Preview, BadCommandLinesAreOneLineErrors) {
  auto r = test::runCli("preview /no/such/scene.toml --quiet");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("/no/such/scene.toml"), std::string::npos) << r.err;
  r = test::runCli("preview " + std::string(VF_SOURCE_DIR) + "/samples/sphere-floaters.toml --quiet --host 203.0.113.1");
  EXPECT_EQ(r.code, 2) << "not an address of this machine";
  EXPECT_NE(r.err.find("cannot listen on 203.0.113.1"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << "no URL printed: " << r.out;
}

TEST(Preview, ASeedFromTheCommandLineIsSavedWithTheScene) {
  PreviewOptions opt;
  opt.run.seed = 7;
  Preview p("preview-seed", kScene, opt);
  const fs::path& dir = p.dir;
  PreviewState& state = *p.state;
  const std::string tuned = state.save(false);
  EXPECT_NE(test::readText(tuned).find("seed = 7\n"), std::string::npos) << test::readText(tuned);
  const auto cli = test::runCli("render " + tuned + " --quiet --out " + (dir / "cli").string());
  ASSERT_EQ(cli.code, 0) << cli.err;
  EXPECT_EQ(test::readText(dir / "cli" / "s.svg"), state.svg()) << "the tuned scene renders what the preview showed";
}

TEST(Preview, KeptStepsStayWithinTheirBudgetAndTheirLossOnlyCostsTime) {
  Preview roomy("preview-roomy");
  EXPECT_GT(roomy.state->keptBytes(), 0u);
  PreviewOptions opt = Preview::twoThreads();
  // Room for one step's flies of the two: the last step stays, the first goes.
  opt.keepBytes = roomy.state->keptBytes() * 2 / 3;
  Preview p("preview-tight", kScene, opt);
  PreviewState& tight = *p.state;
  EXPECT_LE(tight.keptBytes(), opt.keepBytes);
  EXPECT_GT(tight.keptBytes(), 0u);
  // A change to step 2 needs step 1's flies, which went: the script re-runs
  // from the start and draws what the roomy preview draws from step 2.
  const nlohmann::json change = nlohmann::json::parse(R"({"swarm.1.script.2.steps": 3})");
  roomy.state->set(change);
  tight.set(change);
  EXPECT_EQ(tight.svg(), roomy.state->svg());
  EXPECT_EQ(tight.state()["render"]["rerun"].size(), 1u);
  // A per-view change re-runs nothing when the last step is kept.
  tight.set(nlohmann::json::parse(R"({"camera.azimuth": 25})"));
  EXPECT_TRUE(tight.state()["render"]["rerun"].empty());
  // With no room at all every change re-runs, and still draws the same.
  opt.keepBytes = 1;
  Preview q("preview-none", kScene, opt);
  PreviewState& none = *q.state;
  EXPECT_EQ(none.keptBytes(), 0u);
  none.set(change);
  none.set(nlohmann::json::parse(R"({"camera.azimuth": 25})"));
  roomy.state->set(nlohmann::json::parse(R"({"camera.azimuth": 25})"));
  EXPECT_EQ(none.svg(), roomy.state->svg());
}
