// `ento3d run` killed during refine, then run again, ends with a refinement
// that agrees with an uninterrupted run's. refine needs frames colmap can
// match (run_resume's small scene verifies 1 of 84 pairs), so this is its
// own test on refine_end_to_end's scene: 2 x 20 sharp views at 640x480
// with masks, the rig perturbed so that the rig refiner moves the poses.
// Not to the bit: colmap 3.8's two-view RANSAC runs in worker threads whose
// random generators are seeded by the clock (its --random_seed seeds only
// the main thread), so no two runs verify the same matches. Four
// uninterrupted runs of this scene (also with --threads 1) gave focal
// lengths 1859 to 1895 px (+-66 px one sigma) and mean rotation errors
// 0.32 to 0.35 deg. Seven killed-and-resumed runs against their
// uninterrupted twins differed by at most 0.009 to 0.129 deg, 0.007 to
// 0.160 mm and 0.01 to 1.33 % of focal length (the worst image each): the
// test allows 3 % of focal length, 0.25 deg and 0.4 mm, still well under
// the perturbed priors' errors (--perturb 1: about 1 deg, and 1 % of the
// 100 mm distance).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "colmap_bridge/colmap_runner.h"
#include "colmap_bridge/model_io.h"
#include "core/atomic_file.h"
#include "core/test_util.h"
#include "tests/cli_runner.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

using testing::RunEnto3d;

TEST(RunResumeRefine, AKillDuringRefineResumesToTheSamePoses) {
  if (!FindExecutable("colmap").has_value())
    GTEST_SKIP() << "colmap is not on PATH (apt install colmap); refine runs "
                    "the real executable";
  const fs::path base = testing::FreshTempDir("run_resume_refine");
  const fs::path reference = base / "reference";
  const auto synth =
      RunEnto3d({"synth", "--out", reference.string(), "--views", "2x20",
                 "--width", "640", "--height", "480", "--slices", "1",
                 "--perturb", "1", "--with-masks", "--seed", "3"});
  ASSERT_EQ(synth.exit_code, 0) << synth.err;
  const fs::path killed = base / "killed";
  fs::copy(reference, killed, fs::copy_options::recursive);

  const auto run = RunEnto3d({"run", reference.string(), "--until", "refine"});
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;

  ::setenv("ENTO3D_TEST_KILL_AT", "refine", 1);
  const auto interrupted =
      RunEnto3d({"run", killed.string(), "--until", "refine"});
  ::unsetenv("ENTO3D_TEST_KILL_AT");
  EXPECT_EQ(interrupted.exit_code, 128 + 9) << interrupted.err;
  const std::string state = ReadFileToString(killed / "logs" / "run.json");
  EXPECT_NE(state.find("\"step\": \"refine\""), std::string::npos) << state;
  const auto resumed = RunEnto3d({"run", killed.string(), "--until", "refine"});
  ASSERT_EQ(resumed.exit_code, 0) << resumed.out << resumed.err;

  const Reconstruction expected = ReadModel(reference / "sparse");
  const Reconstruction actual = ReadModel(killed / "sparse");
  ASSERT_EQ(actual.images().size(), expected.images().size());
  ASSERT_GT(expected.images().size(), 0u);
  double rotation_deg = 0, centre_mm = 0, focal = 0;
  for (const auto& [id, image] : expected.images()) {
    ASSERT_TRUE(actual.images().count(id)) << image.name;
    const Rigid3& a = actual.image(id).cam_from_world;
    const Rigid3& e = image.cam_from_world;
    EXPECT_EQ(actual.image(id).name, image.name);
    rotation_deg =
        std::max(rotation_deg, RotationDistanceDeg(a.rotation, e.rotation));
    centre_mm = std::max(centre_mm, (a.Centre() - e.Centre()).norm());
  }
  for (const auto& [id, camera] : expected.cameras()) {
    ASSERT_TRUE(actual.cameras().count(id));
    focal = std::max(focal, std::abs(actual.camera(id).MeanFocalLength() /
                                         camera.MeanFocalLength() -
                                     1));
  }
  std::printf(
      "resumed against uninterrupted: rotation %.4f deg, centre %.4f mm, "
      "focal length %.2f %%\n",
      rotation_deg, centre_mm, 100 * focal);
  EXPECT_LT(rotation_deg, 0.25);
  EXPECT_LT(centre_mm, 0.4);
  EXPECT_LT(focal, 0.03);
  // The refiner did move the perturbed rig's poses: the comparison is of
  // two refinements, not of two copies of the priors.
  const std::string summary =
      ReadFileToString(reference / "sparse" / "rig_refined.json");
  EXPECT_NE(summary.find("\"kept_nominal\": false"), std::string::npos)
      << summary;
}

}  // namespace
}  // namespace ento3d
