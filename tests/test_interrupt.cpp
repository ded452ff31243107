// Ctrl-C: a running render stops promptly with exit 130 and leaves no
// output, and every writer (SVG, PDF, PNG, PLY, .vdb) that is interrupted
// keeps the previous file and leaves no temporary one.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "core/file_io.h"
#include "core/interrupt.h"
#include "scene_support.h"
#include "test_support.h"
#include "volume/phantom.h"
#include "output/vdb_writer.h"
#include "output/writer.h"

using namespace vf;
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

std::vector<std::string> filesIn(const std::string& dir) {
  std::vector<std::string> names;
  if (fs::exists(dir))
    for (auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  return names;
}

// Raises the process's signal flag, as a Ctrl-C would, and clears it
// whatever the test does.
struct InterruptFlag {
  InterruptFlag() { setSignalled(true); }
  ~InterruptFlag() { setSignalled(false); }
};

}  // namespace

TEST(Interrupt, SigintStopsARenderPromptlyAndLeavesNoOutput) {
  const std::string dir = test::scratchDir();
  test::writeText(dir + "/long.toml",
                  "[volume]\nphantom = \"sphere\"\nsize = 64\n[output]\nfiles = [\"a.svg\", \"a.png\", \"a.ply\"]\n"
                  "[[swarm]]\nname = \"ball\"\n[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 127.5\nstep = 0.004\n"
                  "[[swarm.script]]\ntype = \"DistributeRandom\"\nsteps = 100000\n"
                  "[swarm.visualiser]\ntype = \"Dots\"\n");
  const std::string err = dir + "/stderr.txt";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    FILE* f = std::freopen(err.c_str(), "w", stderr);
    (void)f;
    execl(VF_BINARY, VF_BINARY, "render", "--backend", "reference", "--threads", "2", (dir + "/long.toml").c_str(),
          "--out", (dir + "/out").c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait until the location is done and the random walk runs.
  const auto start = Clock::now();
  bool walking = false;
  while (!walking && Clock::now() - start < std::chrono::seconds(60)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    walking = fs::exists(err) && readFileText(err).find("InitIsoBruteforce:") != std::string::npos;
  }
  ASSERT_TRUE(walking) << readFileText(err);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto sent = Clock::now();
  ASSERT_EQ(kill(pid, SIGINT), 0);
  int status = 0;
  pid_t done = 0;
  while ((done = waitpid(pid, &status, WNOHANG)) == 0 && Clock::now() - sent < std::chrono::seconds(10))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (done == 0) {
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    FAIL() << "still running 10 s after SIGINT";
  }
  const double seconds = std::chrono::duration<double>(Clock::now() - sent).count();
  EXPECT_LT(seconds, 2.0) << "exits promptly";
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  const std::string text = readFileText(err);
  EXPECT_NE(text.find("volumeflies: interrupted during the scripts"), std::string::npos) << text;
  EXPECT_TRUE(filesIn(dir + "/out").empty());
}

TEST(Interrupt, RunStopsAtTheNextStepBoundary) {
  const std::string text =
      "[volume]\nphantom = \"sphere\"\nsize = 24\n[output]\nfiles = [\"a.svg\"]\n[[swarm]]\n"
      "[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 127.5\n[swarm.visualiser]\ntype = \"Dots\"\n";
  auto expectInterrupted = [&](Session& session) {
    Scene s = parseSceneText(text, "test.toml", "");
    const SceneVolumes v = loadSceneVolumes(session, s);
    try {
      runScripts(session, s, v, RunOptions{});
      ADD_FAILURE() << "expected an interruption";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::Interrupted) << e.what();
    }
  };
  {
    // A session's own interrupt() (another thread, a Python caller) stops it
    // and no other session.
    Session stopped, running;
    stopped.interrupt();
    expectInterrupted(stopped);
    Scene s = parseSceneText(text, "test.toml", "");
    const SceneVolumes v = loadSceneVolumes(running, s);
    EXPECT_NO_THROW(runScripts(running, s, v, RunOptions{}));
  }
  {
    // A Ctrl-C of the process stops every session.
    InterruptFlag flag;
    Session session;
    expectInterrupted(session);
  }
}

TEST(Interrupt, EveryWriterKeepsThePreviousFileAndNoTemporary) {
  const std::string dir = test::scratchDir();
  test::RanScene ran = test::runSceneText(
      "[volume]\nphantom = \"sphere\"\nsize = 24\n[output]\nfiles = [\"a.svg\"]\n[[swarm]]\n"
      "[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 127.5\nstep = 0.05\n[swarm.visualiser]\ntype = \"Dots\"\n");
  const View view = sceneViews(ran.scene, ran.volumes).front();
  const ViewVisibility seen = sceneVisibility(*ran.session, ran.scene, ran.volumes, view, 2);
  const Drawing d = visualise(*ran.session, ran.scene, ran.volumes, view, seen);
  const VoxelData vox = makePhantom(PhantomShape::Sphere, 16);
  for (const char* name : {"a.svg", "a.pdf", "a.png", "a.ply", "a.vdb"}) test::writeText(dir + "/" + name, "previous");
  {
    InterruptFlag flag;
    for (const char* name : {"a.svg", "a.pdf", "a.png"})
      EXPECT_THROW(writeDrawing(d, dir + "/" + name), Error) << name;
    EXPECT_THROW(writeSceneParticles(ran.scene, ParticleSource{ran.volume(), view, seen}, dir + "/a.ply"), Error);
    EXPECT_THROW(writeVdb(vox, dir + "/a.vdb"), Error);
  }
  for (const char* name : {"a.svg", "a.pdf", "a.png", "a.ply", "a.vdb"})
    EXPECT_EQ(readFileText(dir + "/" + name), "previous") << name;
  EXPECT_EQ(filesIn(dir).size(), 5u) << "a temporary file was left behind";
  // Without the interruption each is replaced.
  for (const char* name : {"a.svg", "a.pdf", "a.png"}) writeDrawing(d, dir + "/" + name);
  writeSceneParticles(ran.scene, ParticleSource{ran.volume(), view, seen}, dir + "/a.ply");
  writeVdb(vox, dir + "/a.vdb");
  for (const char* name : {"a.svg", "a.pdf", "a.png", "a.ply", "a.vdb"})
    EXPECT_NE(readFileText(dir + "/" + name), "previous") << name;
  EXPECT_EQ(filesIn(dir).size(), 5u);
}
