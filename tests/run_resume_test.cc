// `ento3d run` killed during each step, then run again, ends with the same
// outputs as an uninterrupted run. The kill comes from the runner itself
// (ENTO3D_TEST_KILL_AT=STEP: SIGKILL once the step has started writing its
// outputs, or has just finished before writing its stamp), so no test
// depends on timing. Small scene: 24 views of 240x180, 2 focus slices.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <set>

#include "core/atomic_file.h"
#include "core/test_util.h"
#include "tests/cli_runner.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

using testing::RunEnto3d;

// FNV-1a of a file's bytes.
std::string FileHash(const fs::path& path) {
  const std::string bytes = ReadFileToString(path);
  uint64_t hash = 14695981039346656037ull;
  for (const unsigned char c : bytes) hash = (hash ^ c) * 1099511628211ull;
  return std::to_string(hash);
}

// Content hashes of the deterministic outputs. Left out: logs/ (timings),
// report/ (the page shows timings and the date), and mesh/mesh.json and
// stack.json (they hold timings and absolute paths).
std::map<std::string, std::string> OutputHashes(const fs::path& folder) {
  const std::set<std::string> skipped = {"logs", "report"};
  const std::set<std::string> timed = {"mesh/mesh.json", "stack.json",
                                       "acquisition.json"};
  std::map<std::string, std::string> hashes;
  for (const auto& entry : fs::recursive_directory_iterator(folder)) {
    if (!entry.is_regular_file()) continue;
    const std::string relative =
        fs::relative(entry.path(), folder).generic_string();
    // Atomic-write temporaries that a killed step left behind hold nothing.
    if (skipped.count(relative.substr(0, relative.find('/'))) ||
        timed.count(relative) || relative.find(".tmp-") != std::string::npos)
      continue;
    hashes[relative] = FileHash(entry.path());
  }
  return hashes;
}

class RunResume : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    base_ = testing::FreshTempDir("run_resume");
    const fs::path specimen = base_ / "base";
    const auto synth =
        RunEnto3d({"synth", "--out", specimen.string(), "--views", "2x12",
                   "--width", "240", "--height", "180", "--slices", "2"});
    ASSERT_EQ(synth.exit_code, 0) << synth.err;
    // No refine: at this size colmap verifies 1 of 84 pairs (measured; also
    // at 480x360) and the step fails. Killing refine is safe for the same
    // reason as the others: sparse/ is replaced as a whole, and colmap's
    // features and matches are made afresh on every run (no
    // --reuse-matches).
    std::ofstream(specimen / "rig.yaml", std::ios::app)
        << "\npipeline:\n  refine: {refiner: none}\n  mesh: {colour-views: 8}\n"
           "  eval_cloud: {no-parts: true}\n";
    Copy("base", "reference");
    const auto run = RunEnto3d({"run", (base_ / "reference").string()});
    ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
    reference_ = OutputHashes(base_ / "reference");
  }

  // A copy with the files' modification times (fs::copy would reset them).
  static fs::path CopyKeepingTimes(const std::string& from,
                                   const std::string& to) {
    const fs::path copy = Copy(from, to);
    for (const auto& entry : fs::recursive_directory_iterator(base_ / from))
      if (entry.is_regular_file() && !entry.is_symlink())
        fs::last_write_time(copy / fs::relative(entry.path(), base_ / from),
                            entry.last_write_time());
    return copy;
  }

  static fs::path Copy(const std::string& from, const std::string& to) {
    fs::remove_all(base_ / to);
    // Links stay links (colmap/images links to the views).
    fs::copy(base_ / from, base_ / to,
             fs::copy_options::recursive | fs::copy_options::copy_symlinks);
    return base_ / to;
  }

  static fs::path base_;
  static std::map<std::string, std::string> reference_;
};

fs::path RunResume::base_;
std::map<std::string, std::string> RunResume::reference_;

TEST_F(RunResume, TheReferenceRunMadeEveryOutput) {
  ASSERT_FALSE(HasFatalFailure());
  for (const char* output :
       {"images/t0_p00.png", "masks/t0_p00.png", "dense/fused.ply",
        "mesh/mesh.ply", "mesh/measurements.json", "report/eval_cloud.json"})
    EXPECT_TRUE(fs::exists(base_ / "reference" / output)) << output;
  EXPECT_TRUE(fs::exists(base_ / "reference" / "report" / "index.html"));
  // A second run finds everything up to date.
  const auto check =
      RunEnto3d({"run", (base_ / "reference").string(), "--check"});
  EXPECT_EQ(check.exit_code, 0) << check.out;
}

TEST_F(RunResume, AKillDuringEachStepResumesToTheSameOutputs) {
  ASSERT_FALSE(HasFatalFailure());
  // Each case starts from the finished reference (times kept, so its stamps
  // hold), forces the step and is killed during it: the steps before it stay
  // up to date, the step and those after it run again on the resumed run.
  for (const char* step : {"stack", "mask", "pose", "densify", "mesh",
                           "measure", "eval", "report"}) {
    SCOPED_TRACE(step);
    const fs::path folder =
        CopyKeepingTimes("reference", std::string("killed_") + step);
    ::setenv("ENTO3D_TEST_KILL_AT", step, 1);
    const auto killed = RunEnto3d({"run", folder.string(), "--force", step});
    ::unsetenv("ENTO3D_TEST_KILL_AT");
    EXPECT_EQ(killed.exit_code, 128 + 9) << killed.err;
    const std::string state = ReadFileToString(folder / "logs" / "run.json");
    EXPECT_NE(state.find("\"state\": \"running\""), std::string::npos) << state;
    EXPECT_NE(state.find(std::string("\"step\": \"") + step + "\""),
              std::string::npos)
        << state;
    const auto check = RunEnto3d({"run", folder.string(), "--check"});
    EXPECT_EQ(check.exit_code, 3) << check.out;
    EXPECT_NE(check.out.find(std::string("stale: ") + step), std::string::npos)
        << check.out;
    const auto resumed = RunEnto3d({"run", folder.string()});
    ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
    const std::map<std::string, std::string> hashes = OutputHashes(folder);
    for (const auto& [file, hash] : reference_) {
      const auto it = hashes.find(file);
      EXPECT_TRUE(it != hashes.end() && it->second == hash)
          << file << (it == hashes.end() ? " is missing" : " differs");
    }
    for (const auto& [file, hash] : hashes)
      EXPECT_TRUE(reference_.count(file)) << file << " is extra";
    fs::remove_all(folder);
  }
}

}  // namespace
}  // namespace ento3d
