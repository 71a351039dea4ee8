#include "core/image_io.h"

#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/test_util.h"

namespace ento3d {
namespace {

TEST(ImageIo, PngRoundTripIsLossless) {
  const auto dir = testing::FreshTempDir("image_png");
  cv::Mat image(17, 23, CV_8UC3);
  cv::randu(image, 0, 255);
  WriteImage(dir / "a.png", image);
  const cv::Mat back = ReadImage(dir / "a.png");
  EXPECT_EQ(cv::norm(image, back, cv::NORM_INF), 0.0);
  EXPECT_EQ(testing::CountFiles(dir), 1u);
}

TEST(ImageIo, FloatMapRoundTripIsExact) {
  const auto dir = testing::FreshTempDir("image_pfm");
  cv::Mat depth(31, 47, CV_32FC1);
  cv::randu(depth, -100.0f, 250.0f);
  depth.at<float>(0, 0) = 0.0f;
  WriteFloatMap(dir / "depth.pfm", depth);
  const cv::Mat back = ReadFloatMap(dir / "depth.pfm");
  ASSERT_EQ(back.size(), depth.size());
  EXPECT_EQ(cv::norm(depth, back, cv::NORM_INF), 0.0);
  // Row order: the first row comes back first.
  EXPECT_EQ(back.at<float>(0, 1), depth.at<float>(0, 1));
}

TEST(ImageIo, BadFilesAreNamedErrors) {
  const auto dir = testing::FreshTempDir("image_bad");
  EXPECT_THROW(ReadImage(dir / "missing.png"), FileError);
  WriteFileAtomically(dir / "junk.png", "this is not a png");
  try {
    ReadImage(dir / "junk.png");
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("junk.png"), std::string::npos);
  }
  WriteFileAtomically(dir / "short.pfm", "Pf\n100 100\n-1\nabc");
  EXPECT_THROW(ReadFloatMap(dir / "short.pfm"), FormatError);
}

}  // namespace
}  // namespace ento3d
