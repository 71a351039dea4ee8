#include "stacking/stack_folder.h"

#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "core/image_io.h"
#include "core/test_util.h"
#include "stacking/mask_folder.h"
#include "stacking/synthetic_stack.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

std::string SliceName(const std::string& view, int k) {
  return "raw/" + view + "_s0" + std::to_string(k) + ".png";
}

// Two good views, and one of each kind of bad input.
fs::path MakeFolder(const std::string& name) {
  const fs::path dir = testing::FreshTempDir(name);
  SyntheticStackOptions o;
  o.slices = 4;
  const SyntheticStack stack = MakeSyntheticStack(o);
  for (const std::string view :
       {"good_a", "good_b", "missing", "resized", "unreadable"}) {
    for (int k = 0; k < o.slices; ++k) {
      if (view == "missing" && k == 2) continue;
      cv::Mat slice = stack.slices[k];
      if (view == "resized" && k == 3) {
        cv::resize(slice, slice, cv::Size(200, 120));
      }
      WriteImage(dir / SliceName(view, k), slice);
    }
  }
  WriteFileAtomically(dir / SliceName("unreadable", 1), "not a png");
  return dir;
}

bool HasErrorFor(const StackFolderSummary& s, const std::string& view,
                 const std::string& words) {
  for (const std::string& e : s.errors) {
    if (e.rfind(view + ":", 0) == 0 && e.find(words) != std::string::npos) {
      return true;
    }
  }
  return false;
}

TEST(StackFolder, BadViewsFailAloneWithClearErrors) {
  const fs::path dir = MakeFolder("stack_folder_bad");
  // An earlier stack's map, which this one must not leave behind.
  WriteImage(dir / "focus" / "good_a_clean.png", cv::Mat(8, 8, CV_8U));
  const StackFolderSummary s = StackFolder(dir, StackFolderOptions());
  EXPECT_EQ(s.views_found, 5);
  EXPECT_EQ(s.stacked, 2);
  EXPECT_EQ(s.failed, 3);
  EXPECT_TRUE(HasErrorFor(s, "missing", "slice 2 of 4 is missing"));
  EXPECT_TRUE(HasErrorFor(s, "resized", "200x120"));
  EXPECT_TRUE(HasErrorFor(s, "unreadable", "unreadable_s01.png"));
  EXPECT_TRUE(fs::exists(dir / "images" / "good_a.png"));
  EXPECT_TRUE(fs::exists(dir / "focus" / "good_b_index.png"));
  EXPECT_FALSE(fs::exists(dir / "images" / "missing.png"));
  const nlohmann::json doc =
      nlohmann::json::parse(ReadFileToString(dir / "stack.json"));
  EXPECT_EQ(doc["views"]["good_a"]["reference_slice"], 0);
  EXPECT_EQ(doc["views"]["good_a"]["slice_from_ref"].size(), 4u);
  const cv::Mat index =
      ReadImage(dir / "focus" / "good_a_index.png", ImageReadMode::kUnchanged);
  EXPECT_EQ(index.type(), CV_16U);
  // The synthetic stack's background is textured: no halo suppression and
  // so no cleanest-slice map for the masks (the stale one is gone), and
  // stack.json says so.
  EXPECT_EQ(doc["views"]["good_a"]["clean_map"], "");
  EXPECT_EQ(doc["views"]["good_a"]["halo_suppressed_fraction"], 0.0);
  EXPECT_FALSE(fs::exists(dir / "focus" / "good_a_clean.png"));
}

TEST(StackFolder, KeepsExistingOutputsUnlessForced) {
  const fs::path dir = MakeFolder("stack_folder_force");
  StackFolderOptions options;
  options.views = {"good_a"};
  fs::create_directories(dir / "images");
  WriteFileAtomically(dir / "images" / "good_a.png", "precious");
  StackFolderSummary s = StackFolder(dir, options);
  EXPECT_EQ(s.skipped, 1);
  EXPECT_EQ(ReadFileToString(dir / "images" / "good_a.png"), "precious");
  options.force = true;
  s = StackFolder(dir, options);
  EXPECT_EQ(s.stacked, 1);
  EXPECT_EQ(ReadImage(dir / "images" / "good_a.png").cols, 240);
}

TEST(StackFolder, ReusedTransformsMatchPerViewAlignment) {
  const fs::path dir = MakeFolder("stack_folder_reuse");
  StackFolderOptions options;
  options.views = {"good_a", "good_b"};
  options.reuse_views = 2;
  const StackFolderSummary s = StackFolder(dir, options);
  EXPECT_TRUE(s.reused_transforms);
  EXPECT_EQ(s.stacked, 2);
  const nlohmann::json doc =
      nlohmann::json::parse(ReadFileToString(dir / "stack.json"));
  EXPECT_TRUE(doc["views"]["good_b"]["shared_transforms"].get<bool>());
}

TEST(MaskFolder, WritesMasksColmapMasksAndOverlays) {
  const fs::path dir = testing::FreshTempDir("mask_folder");
  SyntheticStackOptions o;
  cv::Mat image(120, 160, CV_8UC3, cv::Scalar(200, 200, 205));
  cv::circle(image, cv::Point(80, 60), 20, cv::Scalar(40, 60, 90), cv::FILLED);
  WriteImage(dir / "images" / "v1.png", image);
  // An all-background view fails alone.
  WriteImage(dir / "images" / "empty.png",
             cv::Mat(120, 160, CV_8UC3, cv::Scalar(200, 200, 205)));
  const MaskFolderSummary s = MaskFolder(dir, MaskFolderOptions());
  EXPECT_EQ(s.masked, 1);
  EXPECT_EQ(s.failed, 1);
  ASSERT_EQ(s.errors.size(), 1u);
  EXPECT_NE(s.errors[0].find("no specimen"), std::string::npos);
  const cv::Mat mask =
      ReadImage(dir / "masks" / "v1.png", ImageReadMode::kUnchanged);
  EXPECT_EQ(mask.type(), CV_8U);
  EXPECT_EQ(mask.at<uchar>(60, 80), 255);
  EXPECT_EQ(mask.at<uchar>(5, 5), 0);
  EXPECT_TRUE(fs::exists(dir / "masks_colmap" / "v1.png.png"));
  EXPECT_TRUE(fs::exists(dir / "report" / "masks" / "v1.png"));
  EXPECT_TRUE(fs::exists(dir / "report" / "masks_contact_sheet.png"));
  // A second run keeps the mask.
  const MaskFolderSummary again = MaskFolder(dir, MaskFolderOptions());
  EXPECT_EQ(again.skipped, 1);
}

// A ring of haze around the specimen, which the stacking's cleanest-slice
// map says some slice showed as background: cut with the map, kept (as
// before) when the map is of another size, with a warning.
TEST(MaskFolder, CutsHazeTheCleanestSliceMapShowsAsBackground) {
  const fs::path dir = testing::FreshTempDir("mask_folder_clean");
  cv::Mat image(120, 160, CV_8UC3, cv::Scalar(200, 200, 205));
  cv::circle(image, cv::Point(80, 60), 26, cv::Scalar(170, 170, 175),
             cv::FILLED);
  cv::circle(image, cv::Point(80, 60), 20, cv::Scalar(40, 60, 90), cv::FILLED);
  WriteImage(dir / "images" / "v1.png", image);
  WriteImage(dir / "images" / "v2.png", image);
  cv::Mat clean(120, 160, CV_8U, cv::Scalar(2));  // half a grey level
  cv::circle(clean, cv::Point(80, 60), 20, 255, cv::FILLED);
  WriteImage(dir / "focus" / "v1_clean.png", clean);
  WriteImage(dir / "focus" / "v2_clean.png", cv::Mat(60, 80, CV_8U));
  const MaskFolderSummary s = MaskFolder(dir, MaskFolderOptions());
  EXPECT_EQ(s.masked, 2);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("v2_clean.png"), std::string::npos);
  const cv::Mat cut = ReadImage(dir / "masks" / "v1.png", ImageReadMode::kGray);
  const cv::Mat kept =
      ReadImage(dir / "masks" / "v2.png", ImageReadMode::kGray);
  EXPECT_EQ(cut.at<uchar>(60, 80), 255);
  EXPECT_EQ(cut.at<uchar>(60, 80 + 23), 0);  // in the haze ring
  EXPECT_EQ(kept.at<uchar>(60, 80 + 23), 255);
}

}  // namespace
}  // namespace ento3d
