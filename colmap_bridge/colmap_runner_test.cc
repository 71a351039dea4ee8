#include "colmap_bridge/colmap_runner.h"

#include <gtest/gtest.h>

#include "colmap_bridge/test_support.h"
#include "core/error.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

using testing::FileBytes;
using testing::FreshTempDir;

TEST(ColmapRunnerTest, FindsExecutablesOnPath) {
  const auto sh = FindExecutable("sh");
  ASSERT_TRUE(sh.has_value());
  EXPECT_TRUE(sh->is_absolute());
  EXPECT_FALSE(FindExecutable("ento3d-no-such-program").has_value());
  EXPECT_FALSE(FindExecutable("/etc/passwd").has_value());  // not executable
}

TEST(ColmapRunnerTest, MissingExecutableIsAClearError) {
  ColmapRunnerOptions options;
  options.executable = "ento3d-no-such-colmap";
  try {
    ColmapRunner runner(options);
    FAIL();
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("apt install colmap"),
              std::string::npos);
  }
  options.executable = "";
  EXPECT_THROW(ColmapRunner{options}, OptionError);
}

// /bin/sh stands in for colmap: "sh -c SCRIPT" is "colmap STEP ARGS".
TEST(ColmapRunnerTest, SetsOffscreenQtLogsOutputAndReturnsExitCode) {
  const fs::path dir = FreshTempDir("runner_exit_code");
  ColmapRunnerOptions options;
  options.executable = "sh";
  options.extra_environment = {"ENTO3D_TEST_VALUE=42"};
  const ColmapRunner runner(options);
  const ColmapRunSummary summary = runner.Run(
      "-c",
      {"echo qt=$QT_QPA_PLATFORM value=$ENTO3D_TEST_VALUE; echo oops >&2; "
       "exit 3"},
      dir / "logs" / "step.log");
  EXPECT_EQ(summary.exit_code, 3);
  EXPECT_FALSE(summary.ok());
  const std::string log = FileBytes(dir / "logs" / "step.log");
  EXPECT_NE(log.find("qt=offscreen value=42"), std::string::npos) << log;
  EXPECT_NE(log.find("oops"), std::string::npos) << log;
}

TEST(ColmapRunnerTest, ArgumentsAreNotInterpretedByAShell) {
  const fs::path dir = FreshTempDir("runner_no_shell");
  ColmapRunnerOptions options;
  options.executable = "echo";
  const ColmapRunner runner(options);
  const fs::path victim = dir / "victim";
  testing::WriteBytes(victim, "x");
  const ColmapRunSummary summary = runner.Run(
      "step", {"a; rm " + victim.string(), "$(id)", "`id`"}, dir / "echo.log");
  EXPECT_TRUE(summary.ok());
  EXPECT_TRUE(fs::exists(victim));
  const std::string log = FileBytes(dir / "echo.log");
  EXPECT_NE(log.find("step a; rm " + victim.string() + " $(id) `id`"),
            std::string::npos)
      << log;
}

TEST(ColmapRunnerTest, RunOrThrowNamesStepLogAndTail) {
  const fs::path dir = FreshTempDir("runner_throw");
  ColmapRunnerOptions options;
  options.executable = "sh";
  const ColmapRunner runner(options);
  try {
    runner.RunOrThrow("-c", {"echo the last words; exit 9"}, dir / "fail.log");
    FAIL();
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("exit code 9"), std::string::npos) << what;
    EXPECT_NE(what.find((dir / "fail.log").string()), std::string::npos);
    EXPECT_NE(what.find("the last words"), std::string::npos) << what;
  }
  try {
    runner.RunOrThrow("-c", {"kill -9 $$"}, dir / "killed.log");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("signal 9"), std::string::npos);
  }
}

TEST(ColmapRunnerColmapTest, RunsTheRealColmap) {
  ENTO3D_SKIP_WITHOUT_COLMAP();
  const fs::path dir = FreshTempDir("runner_colmap");
  const ColmapRunner runner;
  const ColmapRunSummary help = runner.Run("help", {}, dir / "help.log");
  EXPECT_TRUE(help.ok());
  EXPECT_NE(FileBytes(dir / "help.log").find("COLMAP"), std::string::npos);
  // colmap aborts on a missing model; that must become a clear error.
  EXPECT_THROW(runner.RunOrThrow("model_analyzer",
                                 {"--path", (dir / "missing").string()},
                                 dir / "fail.log"),
               Error);
}

}  // namespace
}  // namespace ento3d
