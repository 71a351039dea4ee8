#include "core/subprocess.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "core/error.h"
#include "core/test_util.h"

namespace ento3d {
namespace {

namespace fs = std::filesystem;

TEST(Subprocess, CapturesOutputAndExitCode) {
  const SubprocessResult result =
      RunSubprocess({"sh", "-c", "echo out; echo err >&2; exit 3"});
  EXPECT_EQ(result.exit_code, 3);
  EXPECT_FALSE(result.ok());
  EXPECT_EQ(result.output, "out\nerr\n");
  EXPECT_EQ(result.Describe(), "exit code 3");
}

TEST(Subprocess, ReportsSignal) {
  const SubprocessResult result = RunSubprocess({"sh", "-c", "kill -9 $$"});
  EXPECT_EQ(result.signal, 9);
  EXPECT_EQ(result.Describe(), "killed by signal 9");
}

TEST(Subprocess, AppendsToLogAndSetsEnvironmentAndDirectory) {
  const fs::path dir = testing::FreshTempDir("subprocess_log");
  const fs::path log = dir / "logs" / "child.log";
  SubprocessOptions options;
  options.log_path = log;
  options.environment = {"ENTO3D_SUBPROCESS_TEST=hello"};
  options.working_directory = dir;
  ASSERT_TRUE(RunSubprocess({"sh", "-c", "echo first"}, options).ok());
  ASSERT_TRUE(
      RunSubprocess({"sh", "-c", "echo $ENTO3D_SUBPROCESS_TEST; pwd"}, options)
          .ok());
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), "first\nhello\n" + fs::canonical(dir).string() + "\n");
}

TEST(Subprocess, MissingProgramIsAFileError) {
  EXPECT_THROW(RunSubprocess({"ento3d-no-such-program"}), FileError);
  EXPECT_THROW(RunSubprocess({}), OptionError);
  SubprocessOptions bad;
  bad.environment = {"NOVALUE"};
  EXPECT_THROW(RunSubprocess({"true"}, bad), OptionError);
}

TEST(Subprocess, FindsProgramsOnPath) {
  const auto sh = FindExecutable("sh");
  ASSERT_TRUE(sh.has_value());
  EXPECT_TRUE(sh->is_absolute());
  EXPECT_FALSE(FindExecutable("ento3d-no-such-program").has_value());
  EXPECT_TRUE(CurrentExecutable().is_absolute());
}

}  // namespace
}  // namespace ento3d
