// `ento3d synth` -> `ento3d stack` -> `ento3d mask` end to end on a small
// synthetic folder: every view stacked and masked, the masks close to the
// truth, COLMAP masks and overlays written, bad views reported alone and
// nothing overwritten without --force.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/test_util.h"
#include "tests/cli_runner.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

using testing::RunEnto3d;

double MaskIoU(const fs::path& a, const fs::path& b) {
  const cv::Mat x = cv::imread(a.string(), cv::IMREAD_GRAYSCALE) > 127;
  const cv::Mat y = cv::imread(b.string(), cv::IMREAD_GRAYSCALE) > 127;
  if (x.empty() || y.empty() || x.size() != y.size()) return 0;
  const double inter = cv::countNonZero(x & y), uni = cv::countNonZero(x | y);
  return uni > 0 ? inter / uni : 0;
}

fs::path MakeFolder(const std::string& name) {
  const fs::path dir = testing::FreshTempDir(name) / "specimen";
  const testing::CliResult synth = RunEnto3d(
      {"synth", "--out", dir.string(), "--views", "1x3", "--width", "200",
       "--height", "150", "--slices", "5", "--rail-step", "5"});
  EXPECT_EQ(synth.exit_code, 0) << synth.err;
  return dir;
}

TEST(CliStackMask, StacksAndMasksASyntheticFolder) {
  const fs::path dir = MakeFolder("cli_stack_mask");
  const testing::CliResult stack = RunEnto3d({"stack", dir.string()});
  ASSERT_EQ(stack.exit_code, 0) << stack.err;
  const testing::CliResult mask = RunEnto3d({"mask", dir.string()});
  ASSERT_EQ(mask.exit_code, 0) << mask.err;
  for (const char* view : {"t0_p00", "t0_p01", "t0_p02"}) {
    SCOPED_TRACE(view);
    const std::string png = std::string(view) + ".png";
    EXPECT_TRUE(fs::exists(dir / "images" / png));
    EXPECT_TRUE(fs::exists(dir / "masks_colmap" / (png + ".png")));
    EXPECT_TRUE(fs::exists(dir / "report" / "masks" / png));
    // Plain background: the masks had the cleanest-slice map.
    EXPECT_TRUE(fs::exists(dir / "focus" / (std::string(view) + "_clean.png")));
    // Five slices 5 mm apart at 200x150 (legs under 1 px): coarse, measured
    // IoU 0.63-0.78; the benchmark scores the default sweep and size.
    EXPECT_GT(MaskIoU(dir / "masks" / png, dir / "truth" / "masks" / png),
              0.55);
  }
  EXPECT_TRUE(fs::exists(dir / "stack.json"));

  // Again without --force: nothing is replaced.
  const auto before = fs::last_write_time(dir / "images" / "t0_p00.png");
  const testing::CliResult again = RunEnto3d({"stack", dir.string()});
  EXPECT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(fs::last_write_time(dir / "images" / "t0_p00.png"), before);
}

TEST(CliStackMask, BadViewsFailAloneAndTheOthersAreDone) {
  const fs::path dir = MakeFolder("cli_stack_bad");
  // One view loses a slice, another gets an unreadable one.
  fs::remove(dir / "raw" / "t0_p00_s03.png");
  std::ofstream(dir / "raw" / "t0_p01_s02.png") << "not a png";
  const testing::CliResult stack = RunEnto3d({"stack", dir.string()});
  const std::string all = stack.out + stack.err;
  EXPECT_NE(all.find("t0_p01"), std::string::npos) << all;
  EXPECT_TRUE(fs::exists(dir / "images" / "t0_p02.png")) << all;
  EXPECT_FALSE(fs::exists(dir / "images" / "t0_p01.png"));
  if (!fs::exists(dir / "images" / "t0_p00.png")) {
    EXPECT_NE(all.find("t0_p00"), std::string::npos) << all;
  }
  EXPECT_NE(stack.exit_code, 0);  // a view failed: the run says so
}

}  // namespace
}  // namespace ento3d
