// `ento3d sfm` end to end on Kermit's 11 photographs (skips without
// ../shared/datasets): the part's COLMAP model, its cloud and its picture.
#include <filesystem>

#include <gtest/gtest.h>

#include "colmap_bridge/model_io.h"
#include "core/image_io.h"
#include "core/test_util.h"
#include "tests/cli_runner.h"

namespace ento3d {
namespace {

namespace fs = std::filesystem;
using testing::RunEnto3d;

TEST(CliSfm, ReconstructsKermitAndShowsItsCloud) {
  const fs::path kermit = fs::path(ENTO3D_DATASETS_DIR) / "sfm" / "kermit";
  if (!fs::exists(kermit / "kermit000.jpg")) {
    GTEST_SKIP() << "datasets absent: " << kermit;
  }
  const fs::path out = testing::FreshTempDir("cli_sfm");
  const testing::CliResult result =
      RunEnto3d({"sfm", kermit.string(), "--out", out.string()});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.out.find("part 0: 11 images"), std::string::npos)
      << result.out;
  // The focal length came from the photographs' EXIF.
  EXPECT_NE(result.err.find("from the EXIF"), std::string::npos) << result.err;
  const Reconstruction model = ReadModel(out / "sparse" / "0");
  EXPECT_EQ(model.images().size(), 11u);
  EXPECT_GT(model.points3D().size(), 500u);
  EXPECT_TRUE(fs::exists(out / "sparse" / "0.ply"));
  const cv::Mat picture = ReadImage(out / "sparse" / "0.png");
  EXPECT_GT(picture.cols, picture.rows);  // two panels side by side
}

}  // namespace
}  // namespace ento3d
