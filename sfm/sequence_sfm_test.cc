#include "sfm/sequence_sfm.h"

#include <filesystem>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/image_io.h"
#include "sfm/key_images.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

cv::Mat Texture(int width, int height, unsigned seed) {
  std::mt19937 random(seed);
  cv::Mat image(height, width, CV_8UC1);
  cv::randu(image, 0, 255);
  cv::GaussianBlur(image, image, cv::Size(0, 0), 2.0);
  cv::normalize(image, image, 0, 255, cv::NORM_MINMAX);
  return image;
}

fs::path Folder(const std::string& name) {
  const fs::path folder = fs::path(ENTO3D_TEST_TMP_DIR) / "sequence_sfm" / name;
  fs::remove_all(folder);
  fs::create_directories(folder);
  return folder;
}

TEST(SequenceSfmTest, ImagesOfDifferentSizesAreNamed) {
  const fs::path folder = Folder("sizes");
  WriteImage(folder / "a.png", Texture(64, 48, 1));
  WriteImage(folder / "b.png", Texture(32, 48, 2));
  try {
    RunSequenceSfm({folder / "a.png", folder / "b.png"}, folder, nullptr, {});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("a.png is 64x48"), std::string::npos) << message;
    EXPECT_NE(message.find("b.png is 32x48"), std::string::npos) << message;
  }
}

TEST(SequenceSfmTest, FewerThanTwoDistinctImagesIsAnError) {
  const fs::path folder = Folder("few");
  const cv::Mat image = Texture(64, 48, 3);
  WriteImage(folder / "a.png", image);
  WriteImage(folder / "b.png", image);
  EXPECT_THROW(RunSequenceSfm({folder / "a.png"}, folder, nullptr, {}), Error);
  try {
    RunSequenceSfm({folder / "a.png", folder / "b.png"}, folder, nullptr, {});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("duplicates"), std::string::npos)
        << e.what();
  }
}

TEST(KeyImagesTest, SkipsStillsAndKeepsOverlap) {
  const cv::Mat big = Texture(900, 300, 4);
  std::vector<cv::Mat> frames;
  // 0..9: moving right by 3 px a frame; 10..14: still; 15..29: moving.
  int x = 0;
  for (int i = 0; i < 30; ++i) {
    if (i < 10 || i >= 15) x += 3;
    frames.push_back(big(cv::Rect(x, 0, 400, 300)).clone());
  }
  KeyImageOptions options;
  options.min_flow_fraction = 0.02;  // 10 px of a 500 px diagonal
  const KeyImageSelection selection = SelectKeyImages(frames, options);
  ASSERT_GE(selection.keys.size(), 3u);
  EXPECT_EQ(selection.keys.front(), 0);
  EXPECT_EQ(selection.keys.size() + selection.skipped.size(), frames.size());
  // Keys are about 4 frames (12 px) apart; none of the stills 11..14 is
  // one (frame 10 moved from 9 and may be).
  for (size_t i = 1; i < selection.keys.size(); ++i) {
    EXPECT_GE(selection.keys[i] - selection.keys[i - 1], 3);
    EXPECT_FALSE(selection.keys[i] > 10 && selection.keys[i] < 15)
        << selection.keys[i];
  }
}

}  // namespace
}  // namespace ento3d
