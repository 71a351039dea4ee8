#include "synth/specimen_folder.h"

#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/ply_io.h"
#include "core/rig_config_io.h"
#include "core/test_util.h"
#include "synth/truth_io.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

SynthOptions SmallOptions(int slices) {
  SynthOptions o;
  o.rig.tilt_count = 1;
  o.rig.pan_count = 3;
  o.rig.width = 160;
  o.rig.height = 120;
  o.rig.slices = slices;
  o.perturb = 1.0;
  return o;
}

TEST(SpecimenFolderTest, WritesTheCompleteLayout) {
  const fs::path dir = testing::FreshTempDir("synth_folder_layout");
  SynthOptions options = SmallOptions(3);
  options.with_masks = true;
  options.contact_sheet = true;
  const SynthSummary summary = WriteSyntheticSpecimen(options, dir);
  EXPECT_EQ(summary.views, 3);
  EXPECT_EQ(summary.slices, 3);
  // 6 + 3 views x (3 slices + 4 truth maps + 1 mask) + acquisition + sheets.
  EXPECT_EQ(summary.files_written, 6u + 3 * 8 + 1 + 2);
  EXPECT_DOUBLE_EQ(summary.rail_step_mm, 1.0);
  EXPECT_NE(summary.Report().find("3 views at 160x120"), std::string::npos);

  const RigConfig nominal = LoadRigConfig(dir / "rig.yaml");
  const RigConfig truth = LoadRigConfig(dir / "truth" / "rig_true.yaml");
  EXPECT_EQ(nominal.acquisition.focus_slices, 3);
  EXPECT_EQ(nominal.camera.width, 160);
  EXPECT_EQ(nominal.geometry.tilt_zero_offset_deg, 0.0);
  EXPECT_NE(truth.geometry.tilt_zero_offset_deg, 0.0);  // perturbed
  const Reconstruction poses = ReadPosesJson(dir / "truth" / "poses.json");
  ASSERT_EQ(poses.images().size(), 3u);
  EXPECT_EQ(poses.images().begin()->second.name, "t0_p00.png");
  EXPECT_NEAR(poses.cameras().begin()->second.MeanFocalLength(),
              RigModel(truth).MakeCamera().MeanFocalLength(), 1e-6);
  const TriangleMesh mesh = ReadPlyMesh(dir / "truth" / "mesh.ply");
  EXPECT_GT(mesh.faces.size(), 10000u);
  EXPECT_EQ(mesh.face_labels.size(), mesh.faces.size());

  for (const char* name : {"t0_p00", "t0_p01", "t0_p02"}) {
    SCOPED_TRACE(name);
    for (int s = 0; s < 3; ++s) {
      const cv::Mat raw =
          ReadImage(dir / "raw" /
                    (std::string(name) + "_s0" + std::to_string(s) + ".png"));
      EXPECT_EQ(raw.size(), cv::Size(160, 120));
    }
    const cv::Mat depth =
        ReadFloatMap(dir / "truth" / "depth" / (std::string(name) + ".pfm"));
    const cv::Mat mask =
        ReadImage(dir / "truth" / "masks" / (std::string(name) + ".png"),
                  ImageReadMode::kGray);
    const cv::Mat labels =
        ReadImage(dir / "truth" / "labels" / (std::string(name) + ".png"),
                  ImageReadMode::kGray);
    const cv::Mat copy = ReadImage(dir / "masks" / (std::string(name) + ".png"),
                                   ImageReadMode::kGray);
    EXPECT_EQ(cv::countNonZero(depth > 0), cv::countNonZero(mask));
    EXPECT_EQ(cv::countNonZero(labels), cv::countNonZero(mask));
    EXPECT_EQ(cv::norm(mask, copy, cv::NORM_INF), 0.0);
    EXPECT_GT(cv::countNonZero(mask), 300);
    EXPECT_TRUE(
        fs::exists(dir / "truth" / "images" / (std::string(name) + ".png")));
  }
  EXPECT_FALSE(fs::exists(dir / "images"));  // stacking makes those
  EXPECT_TRUE(fs::exists(dir / "report" / "contact_sheet.png"));
  EXPECT_TRUE(fs::exists(dir / "report" / "focus_stack.png"));
  EXPECT_TRUE(fs::exists(dir / "truth" / "synth.json"));

  const auto acquisition =
      nlohmann::json::parse(ReadFileToString(dir / "acquisition.json"));
  const auto& records = acquisition.at("records");
  ASSERT_EQ(records.size(), 9u);
  std::set<std::string> files;
  for (const auto& r : records) {
    files.insert(r.at("file").get<std::string>());
    EXPECT_TRUE(fs::exists(dir / r.at("file").get<std::string>()));
  }
  EXPECT_EQ(files.size(), 9u);
  EXPECT_EQ(records[0].at("slice"), 0);
  EXPECT_EQ(records[3].at("slice"), 1);  // every view, then the next slice
  EXPECT_EQ(records[1].at("view"), "t0_p01");
  // Rail positions: one rail step per slice, the focus from the sweep.
  EXPECT_DOUBLE_EQ(records[3].at("rail_mm").get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(records[6].at("rail_mm").get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(acquisition.at("rail_step_mm").get<double>(), 1.0);
  EXPECT_NEAR(acquisition.at("focus_distance_mm").get<double>(),
              summary.focus_distance_mm, 1e-9);
  const auto settings =
      nlohmann::json::parse(ReadFileToString(dir / "truth" / "synth.json"));
  EXPECT_EQ(
      settings.at("focus_sweep").at("focal_plane_depth_at_slice0_mm").size(),
      3u);
  // The true surface is closed, with its area and volume beside it.
  const auto measures =
      nlohmann::json::parse(ReadFileToString(dir / "truth" / "measures.json"));
  EXPECT_TRUE(measures.at("total").at("watertight").get<bool>());
  EXPECT_GT(measures.at("total").at("volume_mm3").get<double>(), 10.0);
  EXPECT_GT(measures.at("parts").at("wings").at("volume_mm3").get<double>(),
            0.0);
  // No temporary files left behind.
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos);
  }
}

TEST(SpecimenFolderTest, OneSliceWritesImagesDirectly) {
  const fs::path dir = testing::FreshTempDir("synth_folder_one_slice");
  const SynthSummary summary = WriteSyntheticSpecimen(SmallOptions(1), dir);
  EXPECT_EQ(summary.slices, 1);
  EXPECT_FALSE(fs::exists(dir / "raw"));
  EXPECT_FALSE(fs::exists(dir / "masks"));
  const cv::Mat image = ReadImage(dir / "images" / "t0_p01.png");
  EXPECT_EQ(image.size(), cv::Size(160, 120));
  // The camera image is the truth plus sensor noise.
  const cv::Mat truth = ReadImage(dir / "truth" / "images" / "t0_p01.png");
  cv::Mat diff;
  cv::absdiff(image, truth, diff);
  EXPECT_GT(cv::norm(diff, cv::NORM_L1), 0.0);
  EXPECT_LT(cv::mean(diff)[0], 4.0);
}

TEST(SpecimenFolderTest, SameSeedSameImages) {
  const fs::path a = testing::FreshTempDir("synth_folder_seed_a");
  const fs::path b = testing::FreshTempDir("synth_folder_seed_b");
  WriteSyntheticSpecimen(SmallOptions(1), a);
  WriteSyntheticSpecimen(SmallOptions(1), b);
  const cv::Mat ia = ReadImage(a / "images" / "t0_p02.png");
  const cv::Mat ib = ReadImage(b / "images" / "t0_p02.png");
  EXPECT_EQ(cv::norm(ia, ib, cv::NORM_INF), 0.0);
  EXPECT_EQ(ReadFileToString(a / "truth" / "poses.json"),
            ReadFileToString(b / "truth" / "poses.json"));
}

TEST(SpecimenFolderTest, RefusesANonEmptyFolderUnlessForced) {
  const fs::path dir = testing::FreshTempDir("synth_folder_refuse");
  WriteFileAtomically(dir / "notes.txt", "keep me");
  EXPECT_THROW(WriteSyntheticSpecimen(SmallOptions(1), dir), FileError);
  EXPECT_EQ(testing::CountFiles(dir), 1u);
  SynthOptions forced = SmallOptions(1);
  forced.force = true;
  WriteSyntheticSpecimen(forced, dir);
  EXPECT_EQ(ReadFileToString(dir / "notes.txt"), "keep me");
  EXPECT_TRUE(fs::exists(dir / "images" / "t0_p00.png"));
  // A file where the folder should be.
  EXPECT_THROW(WriteSyntheticSpecimen(SmallOptions(1), dir / "notes.txt"),
               FileError);
}

TEST(SpecimenFolderTest, RejectsBadOptions) {
  const fs::path dir = testing::FreshTempDir("synth_folder_bad");
  SynthOptions o = SmallOptions(1);
  o.perturb = -1;
  std::string error;
  EXPECT_FALSE(o.Check(&error));
  EXPECT_NE(error.find("perturb"), std::string::npos);
  EXPECT_THROW(WriteSyntheticSpecimen(o, dir), OptionError);
  o = SmallOptions(1);
  o.rig.width = 0;
  EXPECT_THROW(WriteSyntheticSpecimen(o, dir), OptionError);
  o = SmallOptions(1);
  o.defocus.f_number = -2;
  EXPECT_THROW(WriteSyntheticSpecimen(o, dir), OptionError);
  EXPECT_EQ(testing::CountFiles(dir), 0u);  // nothing written
}

}  // namespace
}  // namespace ento3d
