#include "synth/folder_metrics.h"

#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/test_util.h"

namespace ento3d {
namespace {

namespace fs = std::filesystem;

cv::Mat Square(int x) {
  cv::Mat mask = cv::Mat::zeros(40, 40, CV_8UC1);
  mask(cv::Rect(x, 10, 20, 20)).setTo(255);
  return mask;
}

TEST(EvaluateImageFolder, MatchesByNameAcrossExtensionsAndListsMissing) {
  const fs::path dir = testing::FreshTempDir("folder_metrics_images");
  cv::Mat truth(30, 40, CV_8UC3, cv::Scalar(90, 120, 150));
  WriteImage(dir / "truth/images/v0.png", truth);
  WriteImage(dir / "truth/images/v1.png", truth);
  WriteImage(dir / "truth/images/v2.png", truth);
  WriteImage(dir / "truth/masks/v0.png", Square(5).rowRange(0, 30));
  WriteImage(dir / "truth/masks/v1.png", Square(5).rowRange(0, 30));
  WriteImage(dir / "estimate/v0.png", truth + cv::Scalar::all(1));
  WriteImage(dir / "estimate/v1.tif", truth);
  const ImageFolderMetrics m = EvaluateImageFolder(
      dir / "estimate", dir / "truth/images", {}, ImageMetricsOptions{});
  ASSERT_EQ(m.images.size(), 2u);
  EXPECT_EQ(m.images[0].name, "v0.png");
  EXPECT_NEAR(m.images[0].scores.psnr_db, 48.1308, 1e-4);
  EXPECT_DOUBLE_EQ(m.images[1].scores.ssim, 1.0);
  ASSERT_EQ(m.missing, std::vector<std::string>{"v2.png"});
  EXPECT_EQ(m.psnr_db.count, 1u);  // the identical image is left out
  const ImageFolderMetrics masked =
      EvaluateImageFolder(dir / "estimate", dir / "truth/images",
                          dir / "truth/masks", ImageMetricsOptions{});
  EXPECT_TRUE(masked.masked);
  EXPECT_EQ(masked.images[0].scores.pixels, 400u);
}

TEST(EvaluateImageFolder, MissingFoldersAndUndecodableFilesNameTheFile) {
  const fs::path dir = testing::FreshTempDir("folder_metrics_bad");
  EXPECT_THROW(
      EvaluateImageFolder(dir / "nope", dir, {}, ImageMetricsOptions{}),
      FileError);
  WriteImage(dir / "truth/v0.png", cv::Mat(8, 8, CV_8UC3, cv::Scalar::all(3)));
  fs::create_directories(dir / "estimate");
  WriteFileAtomically(dir / "estimate/v0.png", "not a png");
  try {
    EvaluateImageFolder(dir / "estimate", dir / "truth", {},
                        ImageMetricsOptions{});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("v0.png"), std::string::npos)
        << e.what();
  }
}

TEST(EvaluateMaskFolder, PoolsMasksAndUsesLabels) {
  const fs::path dir = testing::FreshTempDir("folder_metrics_masks");
  WriteImage(dir / "truth/masks/a.png", Square(10));
  WriteImage(dir / "truth/masks/b.png", Square(10));
  cv::Mat labels = Square(10) / 255 * 2;  // all legs
  WriteImage(dir / "truth/labels/a.png", labels);
  WriteImage(dir / "truth/labels/b.png", labels);
  WriteImage(dir / "estimate/a.png", Square(10));
  WriteImage(dir / "estimate/b.png", Square(15));
  const MaskFolderMetrics m =
      EvaluateMaskFolder(dir / "estimate", dir / "truth/masks",
                         dir / "truth/labels", MaskMetricsOptions{});
  ASSERT_EQ(m.masks.size(), 2u);
  EXPECT_DOUBLE_EQ(m.masks[0].scores.iou, 1.0);
  EXPECT_NEAR(m.masks[1].scores.iou, 300.0 / 500.0, 1e-12);
  EXPECT_NEAR(m.pooled.iou, 700.0 / 900.0, 1e-12);
  EXPECT_NEAR(m.pooled.part_recall.at(2), 700.0 / 800.0, 1e-12);
  EXPECT_NEAR(m.iou.mean, 0.8, 1e-12);
}

}  // namespace
}  // namespace ento3d
