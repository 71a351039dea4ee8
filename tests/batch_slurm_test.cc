// End to end through a real Slurm: a small collection of synthetic specimens
// (one already done, one broken) submitted with `ento3d batch submit`, waited
// for, checked with `ento3d batch status`, then resubmitted after the broken
// one is fixed. The CTest fixture "slurm" starts a single-node cluster
// (scripts/slurm-local); where none can start the test is skipped with the
// reason, and under ENTO3D_REQUIRE_SLURM=1 (scripts/test) it fails instead,
// so that CI never hides a broken batch feature behind a skip.
#include <gtest/gtest.h>

#include <cctype>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include "core/atomic_file.h"
#include "core/subprocess.h"
#include "core/test_util.h"
#include "tests/cli_runner.h"

namespace ento3d {
namespace {

namespace fs = std::filesystem;
using testing::RunEnto3d;

// The tasks only stack and mask: enough to exercise the scheduler, the
// per-task logs and the up-to-date checks in seconds.
const std::vector<std::string> kRunArgs = {"--until", "mask"};

std::vector<std::string> SubmitArgs(const fs::path& collection) {
  std::vector<std::string> args = {
      "batch", "submit", collection.string(), "--cpus",        "1", "--mem-gb",
      "1",     "--time", "00:10:00",          "--max-running", "2"};
  for (const std::string& a : kRunArgs) {
    args.push_back("--run-arg");
    args.push_back(a);
  }
  return args;
}

// Waits until `batch status` shows nothing pending or running.
testing::CliResult WaitForCollection(const fs::path& collection) {
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::minutes(8);
  for (;;) {
    testing::CliResult status =
        RunEnto3d({"batch", "status", collection.string()});
    const bool active =
        status.out.find(" 0 pending or running") == std::string::npos;
    if (!active || std::chrono::steady_clock::now() > deadline) return status;
    std::this_thread::sleep_for(std::chrono::seconds(2));
  }
}

bool RequireSlurm() {
  const char* require = std::getenv("ENTO3D_REQUIRE_SLURM");
  return require != nullptr && std::string(require) == "1";
}

// Empty when a cluster answers; otherwise why not. Sets SLURM_CONF (which
// the ento3d children inherit) from the fixture when it is not set.
std::string ClusterUnavailable() {
  const char* fixture = std::getenv("ENTO3D_SLURM_FIXTURE_DIR");
  if (std::getenv("SLURM_CONF") == nullptr && fixture != nullptr) {
    const fs::path dir(fixture);
    if (fs::exists(dir / "unavailable"))
      return ReadFileToString(dir / "unavailable");
    if (fs::exists(dir / "slurm_conf")) {
      std::string conf = ReadFileToString(dir / "slurm_conf");
      while (!conf.empty() && std::isspace((unsigned char)conf.back()))
        conf.pop_back();
      setenv("SLURM_CONF", conf.c_str(), 1);
    }
  }
  if (std::getenv("SLURM_CONF") == nullptr)
    return "SLURM_CONF is not set and the CTest fixture 'slurm' did not run: "
           "no Slurm cluster to test against (run this test through ctest, "
           "or eval \"$(scripts/slurm-local start /tmp/ento3d-slurm)\")";
  const SubprocessResult sinfo = RunSubprocess({"sinfo", "--noheader"});
  if (!sinfo.ok()) return "sinfo failed: " + sinfo.output;
  return "";
}

// The cluster of the CTest fixture "slurm" (cmake/slurm_fixture.sh), or of
// SLURM_CONF. Without one each test is skipped with the fixture's reason,
// unless ENTO3D_REQUIRE_SLURM=1 (scripts/test, CI) makes that a failure.
class BatchSlurm : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string why = ClusterUnavailable();
    if (why.empty()) return;
    if (RequireSlurm()) FAIL() << why;
    GTEST_SKIP() << why;
  }
};

TEST_F(BatchSlurm, CollectionThroughJobArraysThenOnlyTheFailedOneAgain) {
  const fs::path collection = testing::FreshTempDir("batch_slurm") / "insects";
  for (const char* name : {"ant", "bee", "broken", "done"}) {
    const testing::CliResult synth = RunEnto3d(
        {"synth", "--out", (collection / name).string(), "--views", "3x4",
         "--width", "160", "--height", "120", "--slices", "3"});
    ASSERT_EQ(synth.exit_code, 0) << synth.err;
  }
  const fs::path broken_rig = collection / "broken" / "rig.yaml";
  const std::string good_rig = ReadFileToString(broken_rig);
  WriteFileAtomically(broken_rig, "camera: [unclosed\n");
  std::vector<std::string> run_done = {"run", (collection / "done").string()};
  run_done.insert(run_done.end(), kRunArgs.begin(), kRunArgs.end());
  const testing::CliResult done = RunEnto3d(run_done);
  ASSERT_EQ(done.exit_code, 0) << done.err;

  // First submission: everything but the finished specimen.
  const testing::CliResult submit = RunEnto3d(SubmitArgs(collection));
  ASSERT_EQ(submit.exit_code, 0) << submit.out << submit.err;
  EXPECT_NE(submit.out.find("3 to submit, 1 up to date"), std::string::npos)
      << submit.out;

  const testing::CliResult status = WaitForCollection(collection);
  EXPECT_NE(status.exit_code, 0) << "status must fail while one failed";
  EXPECT_NE(status.out.find("3 done, 0 pending or running, 1 failed"),
            std::string::npos)
      << status.out << status.err;
  EXPECT_NE(status.out.find("rig.yaml"), std::string::npos)
      << "the failed row should quote the error naming rig.yaml:\n"
      << status.out;
  for (const char* name : {"ant", "bee"}) {
    EXPECT_TRUE(fs::exists(collection / name / "masks")) << name;
    bool has_task_log = false;
    for (const auto& e : fs::directory_iterator(collection / name / "logs"))
      has_task_log |= e.path().filename().string().rfind("slurm-", 0) == 0;
    EXPECT_TRUE(has_task_log) << name << " has no logs/slurm-*.log";
  }

  // Fix the broken one: the resubmission runs it alone.
  WriteFileAtomically(broken_rig, good_rig);
  const testing::CliResult again = RunEnto3d(SubmitArgs(collection));
  ASSERT_EQ(again.exit_code, 0) << again.out << again.err;
  EXPECT_NE(again.out.find("1 to submit, 3 up to date"), std::string::npos)
      << again.out;
  EXPECT_NE(again.out.find("submit  broken"), std::string::npos) << again.out;
  const testing::CliResult final_status = WaitForCollection(collection);
  EXPECT_EQ(final_status.exit_code, 0) << final_status.out << final_status.err;
  EXPECT_NE(final_status.out.find("4 done"), std::string::npos)
      << final_status.out;
}

TEST_F(BatchSlurm, DensifySplitOverArrayTasksIsFusedByTheLastJob) {
  const fs::path collection = testing::FreshTempDir("batch_split") / "big";
  const fs::path specimen = collection / "beetle";
  const testing::CliResult synth = RunEnto3d(
      {"synth", "--out", specimen.string(), "--views", "2x8", "--width", "240",
       "--height", "180", "--slices", "1", "--with-masks"});
  ASSERT_EQ(synth.exit_code, 0) << synth.err;
  {
    std::ofstream rig(specimen / "rig.yaml", std::ios::app);
    rig << "\npipeline:\n  refine: {refiner: none}\n  densify: {stride: 2}\n";
  }
  const testing::CliResult submit =
      RunEnto3d({"batch", "submit", collection.string(), "--cpus", "1",
                 "--mem-gb", "1", "--time", "00:10:00", "--dense-parts", "2",
                 "--run-arg", "--until", "--run-arg", "densify"});
  ASSERT_EQ(submit.exit_code, 0) << submit.out << submit.err;
  EXPECT_NE(submit.out.find("(stage 2)"), std::string::npos) << submit.out;
  const testing::CliResult status = WaitForCollection(collection);
  EXPECT_EQ(status.exit_code, 0) << status.out << status.err;
  EXPECT_NE(status.out.find("1 done"), std::string::npos) << status.out;
  // Each part matched half of the 16 views; the last job matched none and
  // fused all of them from the stored maps.
  for (const char* part : {"densify_part_1_2.log", "densify_part_2_2.log"}) {
    const std::string log = ReadFileToString(specimen / "logs" / part);
    EXPECT_NE(log.find("8 views matched"), std::string::npos) << part << log;
  }
  const std::string densify = ReadFileToString(specimen / "logs/densify.log");
  EXPECT_NE(densify.find("0 views matched, 16 stored maps reused"),
            std::string::npos)
      << densify;
  EXPECT_TRUE(fs::exists(specimen / "dense" / "fused.ply"));
}

}  // namespace
}  // namespace ento3d
