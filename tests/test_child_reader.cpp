// core/child_reader.h: a third-party reader run in a child process. Whatever
// the child does (returns, throws our errors, runs out of its memory cap,
// crashes, is interrupted), the parent gets a value or one vf::Error of the
// right kind with a one-line message.
#include <gtest/gtest.h>

#include <csignal>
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
    readInChild("in.dat", "cannot read it: the reader", kBudget, read);
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "no error";
  return Error(ErrorKind::Internal, "");
}
}  // namespace

TEST(ChildReader, ReturnsWhatTheChildReturnsWholeEvenWhenLarge) {
  EXPECT_EQ(readInChild("in.dat", "r", kBudget, [] { return std::string("grid"); }), "grid");
  std::string big(5 << 20, '\0');
  for (size_t i = 0; i < big.size(); ++i) big[i] = char(i * 131);
  EXPECT_EQ(readInChild("in.dat", "r", kBudget, [&] { return big; }), big);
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
