// core/child_reader.h: a third-party reader run in a child process. Whatever
// the child does (returns, throws our errors, runs out of its memory cap,
// crashes, is interrupted), the parent gets a value or one vf::Error of the
// right kind with a one-line message.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <new>
#include <string>
#include <vector>

#include "core/child_reader.h"
#include "core/error.h"
#include "core/interrupt.h"

using vf::Error;
using vf::ErrorKind;
using vf::readInChild;

namespace {
constexpr uint64_t kBudget = uint64_t(256) << 20;

Error errorOf(const std::function<std::string()>& read) {
  try {
    readInChild("in.dat", "cannot read it: the reader", kBudget, read, {});
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "no error";
  return Error(ErrorKind::Internal, "");
}
}  // namespace

TEST(ChildReader, ReturnsWhatTheChildReturnsWholeEvenWhenLarge) {
  EXPECT_EQ(readInChild("in.dat", "r", kBudget, [] { return std::string("grid"); }, {}), "grid");
  std::string big(5 << 20, '\0');
  for (size_t i = 0; i < big.size(); ++i) big[i] = char(i * 131);
  EXPECT_EQ(readInChild("in.dat", "r", kBudget, [&] { return big; }, {}), big);
}

TEST(ChildReader, ErrorsComeBackWithTheirKindAndMessage) {
  const Error bad = errorOf([]() -> std::string { vf::badInput("in.dat", "grid 0 is empty"); });
  EXPECT_EQ(bad.kind(), ErrorKind::BadInput);
  EXPECT_STREQ(bad.what(), "in.dat: grid 0 is empty");
  const Error internal = errorOf([]() -> std::string { throw std::runtime_error("odd"); });
  EXPECT_EQ(internal.kind(), ErrorKind::Internal);
  EXPECT_NE(std::string(internal.what()).find("odd"), std::string::npos);
}

TEST(ChildReader, RunningOutOfTheBudgetIsABadFile) {
  const Error e = errorOf([]() -> std::string { throw std::bad_alloc(); });
  EXPECT_EQ(e.kind(), ErrorKind::BadInput);
  EXPECT_STREQ(e.what(),
               "in.dat: cannot read it: the reader asked for more than 256 MiB; the file is corrupt (or raise "
               "--max-memory)");
}

TEST(ChildReader, ACrashInTheChildIsABadFileNotTheEndOfTheRun) {
  const Error e = errorOf([]() -> std::string {
    std::raise(SIGSEGV);
    return "";
  });
  EXPECT_EQ(e.kind(), ErrorKind::BadInput);
  const std::string msg = e.what();
  EXPECT_NE(msg.find("in.dat: cannot read it: the reader failed on it ("), std::string::npos) << msg;
  EXPECT_NE(msg.find("the file is corrupt"), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos);
  const Error quiet = errorOf([]() -> std::string { std::_Exit(3); });
  EXPECT_NE(std::string(quiet.what()).find("(exit 3)"), std::string::npos) << quiet.what();
}

// Ctrl-C reaches the whole process group: the child dies at once (its
// handler is the default) and the parent, whose flag is set, reports the
// interrupt instead of a corrupt file.
TEST(ChildReader, InterruptedChildIsAnInterruptNotABadFile) {
  vf::setSignalled(true);
  const Error e = errorOf([]() -> std::string {
    std::raise(SIGINT);
    return "never";
  });
  vf::setSignalled(false);
  EXPECT_EQ(e.kind(), ErrorKind::Interrupted) << e.what();
  EXPECT_NE(std::string(e.what()).find("in.dat"), std::string::npos);
}

// A child stuck on a lock (a fork from a threaded process can leave one
// locked forever) is killed and the read tried again; one stuck twice is a
// one-line error, not a hang. Both ways a stop is told: asleep (no CPU time)
// and spinning (CPU time but no end).
TEST(ChildReader, AStuckChildIsTriedOnceMoreThenRefusedNeverAHang) {
  const std::string marker = ::testing::TempDir() + "vf-child-stuck-once";
  std::remove(marker.c_str());
  vf::ChildDeadline quick;
  quick.stallSeconds = 0.4;
  quick.totalSeconds = 0.8;
  const auto start = std::chrono::steady_clock::now();
  const std::string got = readInChild("in.dat", "r", kBudget, [&] {
    if (std::FILE* f = std::fopen(marker.c_str(), "r")) {
      std::fclose(f);
      return std::string("second time");
    }
    if (std::FILE* f = std::fopen(marker.c_str(), "w")) std::fclose(f);
    ::pause();
    return std::string("never");
  }, quick);
  EXPECT_EQ(got, "second time");
  std::remove(marker.c_str());
  for (bool spin : {false, true}) {
    vf::Error e(ErrorKind::Internal, "");
    try {
      readInChild("in.dat", "cannot read it: the reader", kBudget, [&]() -> std::string {
        volatile unsigned long n = 0;
        while (true) spin ? void(n = n + 1) : void(::pause());
      }, quick);
      ADD_FAILURE() << "no error";
    } catch (const Error& caught) {
      e = caught;
    }
    EXPECT_EQ(e.kind(), ErrorKind::BadInput) << e.what();
    const std::string msg = e.what();
    EXPECT_NE(msg.find("in.dat: cannot read it: the reader stopped twice ("), std::string::npos) << msg;
    EXPECT_NE(msg.find(spin ? "not done after 0.8 s" : "no progress for 0.4 s"), std::string::npos) << msg;
  }
  // Two stuck tries of each kind and one good one: a few seconds, nowhere near a hang.
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 20.0);
}
