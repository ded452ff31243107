// Issue 23 §2: the preview's request handlers without a browser or a port:
// the token, per-view changes that redraw only, script changes that re-run
// from their step, refusals worded as the CLI words them (and leaving the
// preview as it was), body limits, save and export.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>

#include "core/session.h"
#include "preview/marks_binary.h"
#include "preview/preview_http.h"
#include "preview/tiled_svg.h"
#include "test_support.h"
#include "view/camera.h"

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

// Issue §5: the preview refuses, never fails. Each endpoint's body is an
// object of exactly its fields, each of its type; anything else is a 400
// naming the field in one line, and changes nothing (no file written).
TEST(Preview, EveryEndpointRefusesWrongMissingAndExtraFieldsWith400) {
  Preview p("preview-fields");
  const std::string shown = p.get("/api/view.svg").body;
  auto refused = [&](const HttpReply& r, const std::string& what, const std::vector<const char*>& words) {
    EXPECT_EQ(r.status, 400) << what << " -> " << r.body;
    if (r.status != 400) return;
    EXPECT_EQ(r.body.find('\n'), std::string::npos) << what;
    const std::string msg = p.json(r).value("error", "");
    EXPECT_FALSE(msg.empty()) << what;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << what << " -> " << msg;
    EXPECT_LT(msg.size(), 300u) << what << " -> " << msg;
    for (const char* w : words) EXPECT_NE(msg.find(w), std::string::npos) << what << " -> " << msg << " (no '" << w << "')";
  };
  struct Case {
    const char* path;
    const char* body;
    std::vector<const char*> words;
  };
  const std::vector<Case> cases = {
      // The bug: value("overwrite", false) threw type_error, a 500.
      {"/api/save", R"({"overwrite": null})", {"'overwrite'", "boolean", "null"}},
      {"/api/save", R"({"overwrite": "yes"})", {"'overwrite'", "boolean", "a string"}},
      {"/api/save", R"({"overwrite": 1})", {"'overwrite'", "boolean", "a number"}},
      {"/api/save", R"({"overwrite": [true]})", {"'overwrite'", "boolean", "an array"}},
      {"/api/save", R"({"overwrite": {}})", {"'overwrite'", "an object"}},
      {"/api/save", R"({"overwrite": true, "force": true})", {"unknown field 'force'", "'overwrite'"}},
      {"/api/save", "[]", {"JSON object", "an array"}},
      {"/api/save", "null", {"JSON object", "null"}},
      {"/api/save", R"("overwrite")", {"JSON object", "a string"}},
      {"/api/save", R"({"overwrite": tru)", {"malformed JSON"}},
      {"/api/export", R"({"files": ["x.svg"]})", {"unknown field 'files'", "takes none"}},
      {"/api/export", "[1]", {"JSON object"}},
      {"/api/export", "42", {"JSON object", "a number"}},
      {"/api/set", "{}", {"missing field 'set'"}},
      {"/api/set", "", {"missing field 'set'"}},
      {"/api/set", R"({"set": null})", {"'set'", "an object", "null"}},
      {"/api/set", R"({"set": "camera.azimuth=30"})", {"'set'", "an object", "a string"}},
      {"/api/set", R"({"set": [["camera.azimuth", 30]]})", {"'set'", "an object", "an array"}},
      {"/api/set", R"({"set": {}})", {"'set'"}},
      {"/api/set", R"({"set": {"camera.azimuth": 30}, "then": "save"})", {"unknown field 'then'", "'set'"}},
      {"/api/set", R"({"set": {"camera.azimuth": {"deg": 30}}})", {"'camera.azimuth'", "object"}},
      {"/api/set", R"({"set": {"camera.azimuth": [null]}})", {"'camera.azimuth'", "null"}},
      // It wrapped to -1 through get<int64_t>().
      {"/api/set", R"({"set": {"seed": 18446744073709551615}})", {"'seed'", "18446744073709551615"}},
      {"/api/set", R"({"set": {"output.files": [[[[["a.svg"]]]]]}})", {"'output.files'", "nest"}},
      {"/api/set", "{\"set\": {\"camera.\\nazimuth\": 1}}", {"not a scene key"}},
  };
  for (const Case& c : cases) refused(p.post(c.path, c.body), std::string(c.path) + " " + c.body, c.words);
  // A field name a page long is quoted short.
  refused(p.post("/api/save", "{\"" + std::string(5000, 'x') + "\": true}"), "a long field", {"unknown field 'xxx"});
  // GETs take no body; the event stream is checked like the rest.
  for (const char* path : {"/api/state", "/api/view.svg", "/api/events", "/"})
    refused(p.handler->handle({"GET", path, "secret", R"({"a": 1})"}), std::string("GET ") + path + " with a body",
            {"takes no body"});
  const HttpReply events = p.get("/api/events");
  EXPECT_EQ(events.status, 200);
  EXPECT_EQ(events.type, "text/event-stream");
  EXPECT_EQ(p.post("/api/events", "{}").status, 405);
  EXPECT_EQ(p.get("/api/events", "wrong").status, 403);
  EXPECT_EQ(p.handler->handle({"PUT", "/api/save", "secret", "{}"}).status, 405);
  EXPECT_EQ(p.get("/api/export").status, 405);

  // Nothing was written or changed by any of them.
  EXPECT_FALSE(fs::exists(p.dir / "s.tuned.toml"));
  EXPECT_FALSE(fs::exists(p.dir / "s.svg"));
  EXPECT_EQ(p.get("/api/view.svg").body, shown);
  EXPECT_TRUE(p.json(p.get("/api/state"))["overrides"].empty());
  // And the right shapes still work.
  EXPECT_EQ(p.post("/api/save", R"({"overwrite": false})").status, 200);
  EXPECT_EQ(p.post("/api/save", R"({"overwrite": false})").status, 409);
  EXPECT_EQ(p.post("/api/save", "").status, 409);
  EXPECT_EQ(p.post("/api/save", R"({"overwrite": true})").status, 200);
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

namespace {

// /api/marks.bin read back (the layout is preview/marks_binary.h's).
struct Marks {
  uint32_t m = 0, points = 0;
  bool perspective = false;
  double width, height, clip[4], scale, distance, pivot[3], camera[4];
  std::vector<float> size, depth, xy;
  std::vector<uint32_t> rgba, kindCount, first;
};

Marks readMarks(const std::string& b) {
  Marks k;
  auto at = [&](size_t o, auto& v) { std::memcpy(&v, b.data() + o, sizeof v); };
  EXPECT_EQ(b.compare(0, 4, "VFMK"), 0);
  uint32_t version = 0, flags = 0;
  at(4, version);
  EXPECT_EQ(version, 1u);
  at(8, k.m);
  at(12, k.points);
  at(16, flags);
  k.perspective = flags & 1;
  EXPECT_EQ(b.size(), kMarksHeaderBytes + 16 * size_t(k.m) + 8 * size_t(k.points));
  at(24, k.width);
  at(32, k.height);
  for (int i = 0; i < 4; ++i) at(40 + 8 * i, k.clip[i]);
  at(72, k.scale);
  at(80, k.distance);
  for (int i = 0; i < 3; ++i) at(88 + 8 * i, k.pivot[i]);
  for (int i = 0; i < 4; ++i) at(112 + 8 * i, k.camera[i]);
  auto array = [&](auto& v, size_t n, size_t& o) {
    v.resize(n);
    std::memcpy(v.data(), b.data() + o, 4 * n);
    o += 4 * n;
  };
  size_t o = kMarksHeaderBytes;
  array(k.size, k.m, o);
  array(k.depth, k.m, o);
  array(k.rgba, k.m, o);
  array(k.kindCount, k.m, o);
  array(k.xy, 2 * size_t(k.points), o);
  for (uint32_t i = 0, p = 0; i < k.m; p += k.kindCount[i] >> 2, ++i) k.first.push_back(p);
  return k;
}

// The dots of `a` turned to the camera of `b` as the page turns them
// (tools/preview/app.js), the pivot kept in place.
std::vector<std::array<double, 2>> turnedDots(const Marks& a, const Marks& b) {
  auto basis = [](const double* c) {
    CameraSettings s;
    s.azimuthDeg = c[0];
    s.elevationDeg = c[1];
    s.rollDeg = c[2];
    return Camera(s, Vec3d(1, 1, 1), 100, 100);
  };
  const Camera from = basis(a.camera), to = basis(b.camera);
  const double cx = a.clip[0] + a.clip[2] / 2, cy = a.clip[1] + a.clip[3] / 2;
  const double pk = a.perspective ? a.distance / a.pivot[2] : 1;
  const double px = (a.pivot[0] - cx) / (a.scale * pk), py = (cy - a.pivot[1]) / (a.scale * pk), pd = a.pivot[2];
  std::vector<std::array<double, 2>> out;
  for (uint32_t i = 0; i < a.m; ++i) {
    if ((a.kindCount[i] & 3) != 0) continue;
    const double k = a.perspective ? a.distance / a.depth[i] : 1;
    const double X = (a.xy[2 * a.first[i]] - cx) / (a.scale * k) - px, Y = (cy - a.xy[2 * a.first[i] + 1]) / (a.scale * k) - py;
    const Vec3d w = from.right() * X + from.up() * Y + from.forward() * (a.depth[i] - pd);
    const double Z = w.dot(to.forward()) + pd, k2 = a.perspective ? a.distance / Z : 1;
    out.push_back({cx + (w.dot(to.right()) + px) * a.scale * k2, cy - (w.dot(to.up()) + py) * a.scale * k2});
  }
  return out;
}

// The share of b's dots with one of `pts` within 0.01 pt.
double matched(const std::vector<std::array<double, 2>>& pts, const Marks& b) {
  size_t hit = 0, n = 0;
  for (uint32_t i = 0; i < b.m; ++i) {
    if ((b.kindCount[i] & 3) != 0) continue;
    ++n;
    const double x = b.xy[2 * b.first[i]], y = b.xy[2 * b.first[i] + 1];
    for (const auto& p : pts)
      if (std::hypot(p[0] - x, p[1] - y) < 0.01) {
        ++hit;
        break;
      }
  }
  return n ? double(hit) / double(n) : 0.0;
}

// Each "<path d=... REST/>" of dots as its REST and sorted "M x yh0" list;
// everything else of the SVG as text.
struct SvgDots {
  std::map<std::string, std::vector<std::string>> dots;
  std::string rest;
};
SvgDots svgDots(const std::string& svg) {
  SvgDots out;
  static const std::regex path(R"re(<path d="((?:M[-0-9.e]+ [-0-9.e]+h0)+)"([^>]*)/>\n?)re");
  static const std::regex dot(R"(M[-0-9.e]+ [-0-9.e]+h0)");
  size_t at = 0;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), path); it != std::sregex_iterator(); ++it) {
    out.rest += svg.substr(at, size_t(it->position()) - at);
    at = size_t(it->position() + it->length());
    const std::string d = (*it)[1];
    auto& list = out.dots[(*it)[2]];
    for (auto m = std::sregex_iterator(d.begin(), d.end(), dot); m != std::sregex_iterator(); ++m) list.push_back(m->str());
  }
  out.rest += svg.substr(at);
  for (auto& [k, v] : out.dots) std::sort(v.begin(), v.end());
  return out;
}

}  // namespace

// Issue §1: the page turns the picture's marks itself while the camera
// moves. The marks a view sends, turned as the page turns them, land on the
// marks the server draws from the new camera (the same flies are dotted in
// both), and a turn redraws only the view, exactly as `render` draws it.
TEST(Preview, MarksTurnToWhereTheServerDrawsThemAndATurnRendersAsTheCli) {
  Preview p("preview-marks");
  const HttpReply r0 = p.get("/api/marks.bin");
  ASSERT_EQ(r0.status, 200);
  EXPECT_EQ(r0.type, "application/octet-stream");
  const Marks a = readMarks(r0.body);
  const auto s0 = p.json(p.get("/api/state"));
  EXPECT_EQ(a.m, s0["render"]["marks"].get<uint32_t>());
  EXPECT_NE(p.get("/api/view.svg").body.find("viewBox=\"0 0 " + std::to_string(int(a.width))), std::string::npos);
  EXPECT_NEAR(a.pivot[0], a.clip[0] + a.clip[2] / 2, 1e-6) << "the data's centre is the page's";
  EXPECT_NEAR(a.pivot[1], a.clip[1] + a.clip[3] / 2, 1e-6);
  EXPECT_EQ(a.camera[0], s0["camera"]["azimuth"].get<double>());

  auto r = p.post("/api/set", R"({"set": {"camera.azimuth": 30, "camera.elevation": 20}})");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_TRUE(p.json(r)["render"]["rerun"].empty());
  const Marks b = readMarks(p.get("/api/marks.bin").body);
  EXPECT_EQ(b.camera[0], 30.0);
  std::vector<std::array<double, 2>> still;
  for (uint32_t i = 0; i < a.m; ++i) still.push_back({a.xy[2 * a.first[i]], a.xy[2 * a.first[i] + 1]});
  const double turned = matched(turnedDots(a, b), b), unturned = matched(still, b);
  EXPECT_GT(turned, 0.3) << "turned dots land on the server's (unturned: " << unturned << ")";
  EXPECT_LT(unturned, 0.05);

  // The turn took the short way (no script resume): still what render draws.
  const std::string tuned = p.json(p.post("/api/save", "{}"))["path"];
  const auto cli = test::runCli("render " + tuned + " --quiet --out " + (p.dir / "cli").string());
  ASSERT_EQ(cli.code, 0) << cli.err;
  EXPECT_EQ(test::readText(p.dir / "cli" / "s.svg"), p.get("/api/view.svg").body);
}

// The SVG the page paints has the exact SVG's dots, split by place.
TEST(Preview, TheTiledSvgHoldsTheSameDotsWithTheSameAttributes) {
  Preview p("preview-tiled");
  const std::string svg = p.get("/api/view.svg").body;
  const HttpReply tiled = p.get("/api/view-tiled.svg");
  ASSERT_EQ(tiled.status, 200);
  EXPECT_EQ(tiled.type, "image/svg+xml");
  const Marks m = readMarks(p.get("/api/marks.bin").body);
  EXPECT_EQ(tiled.body, tiledSvg(svg, m.width, m.height));
  // This scene's paths are short: split them all, finely.
  const std::string fine = tiledSvg(svg, m.width, m.height, 4, 1);
  const SvgDots a = svgDots(svg), b = svgDots(fine);
  ASSERT_FALSE(a.dots.empty());
  EXPECT_EQ(a.dots, b.dots) << "the same dots under the same attributes";
  EXPECT_GT(std::count(fine.begin(), fine.end(), '\n'), std::count(svg.begin(), svg.end(), '\n') + 10)
      << "split into more paths";
  EXPECT_EQ(a.rest, b.rest) << "without the dot paths the documents are the same text";
  // Nothing that is not a path of dots is touched.
  const std::string other = R"(<svg><path d="M0 0L10 10" stroke-width="1" /><path d="M1 2h0M3 4h0" /></svg>)";
  EXPECT_EQ(tiledSvg(other, 10, 10), other);
}
