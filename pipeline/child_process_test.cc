#include "pipeline/child_process.h"

#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "core/subprocess.h"
#include "core/test_util.h"

namespace ento3d {
namespace {

TEST(ChildProcess, CapturesOutputAndExitStatus) {
  const auto dir = testing::FreshTempDir("child_process_status");
  const auto log = dir / "logs" / "step.log";
  int polls = 0;
  const ChildResult result = RunChild(
      {"/bin/sh", "-c", "echo out; echo err >&2; sleep 0.1; exit 3"}, log,
      [&](int pid) {
        EXPECT_GT(pid, 0);
        ++polls;
      },
      0.01);
  EXPECT_EQ(result.exit_code, 3);
  EXPECT_EQ(result.signal, 0);
  EXPECT_GT(polls, 0);
  const std::string text = ReadFileToString(log);
  EXPECT_NE(text.find("out\n"), std::string::npos);
  EXPECT_NE(text.find("err\n"), std::string::npos);
}

TEST(ChildProcess, ReportsTheSignalThatKilledIt) {
  const auto dir = testing::FreshTempDir("child_process_signal");
  const ChildResult result =
      RunChild({"/bin/sh", "-c", "kill -9 $$"}, dir / "log", nullptr, 0.01);
  EXPECT_EQ(result.exit_code, -1);
  EXPECT_EQ(result.signal, 9);
}

TEST(ChildProcess, AMissingProgramFailsWithStatus127) {
  const auto dir = testing::FreshTempDir("child_process_missing");
  const ChildResult result =
      RunChild({"/nonexistent/ento3d", "x"}, dir / "log", nullptr, 0.01);
  EXPECT_EQ(result.exit_code, 127);
  EXPECT_NE(ReadFileToString(dir / "log").find("cannot execute"),
            std::string::npos);
}

TEST(ChildProcess, FindsItsOwnExecutable) {
  EXPECT_TRUE(CurrentExecutable().is_absolute());
  EXPECT_NE(CurrentExecutable().filename().string().find("child_process"),
            std::string::npos);
}

}  // namespace
}  // namespace ento3d
