#include "colmap_bridge/colmap_project.h"

#include <opencv2/core.hpp>

#include <gtest/gtest.h>

#include "colmap_bridge/database.h"
#include "colmap_bridge/test_support.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/rig_config_io.h"
#include "core/rig_model.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

using testing::FreshTempDir;

RigConfig SmallRig() {
  RigConfig config;
  config.camera.width = 160;
  config.camera.height = 120;
  config.camera.focal_length_mm = 65;
  config.camera.pixel_size_mm = 0.1;
  config.acquisition.tilts_deg = {0.0, 30.0};
  config.acquisition.pan_count = 4;
  config.acquisition.pan_step_deg = 90;
  config.acquisition.focus_slices = 1;
  config.acquisition.reference_slice = 0;
  return config;
}

// A specimen folder with rig.yaml, textured images and masks.
fs::path MakeSpecimen(const std::string& name, bool masks = true) {
  const fs::path dir = FreshTempDir(name) / "specimen";
  const RigConfig config = SmallRig();
  SaveRigConfig(config, dir / "rig.yaml");
  const RigModel rig(config);
  cv::RNG rng(11);
  for (const RigView& view : rig.views()) {
    cv::Mat image(config.camera.height, config.camera.width, CV_8UC3);
    rng.fill(image, cv::RNG::UNIFORM, 0, 256);
    WriteImage(dir / "images" / (view.name + ".png"), image);
    if (masks) {
      cv::Mat mask(image.rows, image.cols, CV_8UC1, cv::Scalar(0));
      mask(cv::Rect(20, 20, 120, 80)).setTo(255);
      WriteImage(dir / "masks" / (view.name + ".png"), mask);
    }
  }
  return dir;
}

// Every path below `dir`, for "nothing else changed" checks.
std::vector<std::string> Listing(const fs::path& dir) {
  std::vector<std::string> paths;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    paths.push_back(fs::relative(entry.path(), dir).string());
  }
  std::sort(paths.begin(), paths.end());
  return paths;
}

TEST(ColmapExportTest, WritesDatabaseImagesMasksAndModel) {
  const fs::path specimen = MakeSpecimen("export_project");
  const fs::path out = specimen.parent_path() / "project";
  const std::vector<std::string> before = Listing(specimen);
  const ColmapExportSummary summary =
      ExportColmapProject(specimen, out, ColmapExportOptions{});
  EXPECT_EQ(summary.num_images, 8u);
  EXPECT_EQ(summary.num_masks, 8u);
  EXPECT_EQ(Listing(specimen), before);  // nothing written into the input

  const RigModel rig(LoadRigConfig(specimen / "rig.yaml"));
  const Database db = Database::Open(out / "database.db");
  const std::vector<Camera> cameras = db.ReadAllCameras();
  ASSERT_EQ(cameras.size(), 1u);
  EXPECT_EQ(cameras[0].params, rig.MakeCamera().params);
  EXPECT_TRUE(cameras[0].has_prior_focal_length);
  const std::vector<DatabaseImage> images = db.ReadAllImages();
  ASSERT_EQ(images.size(), 8u);
  const Reconstruction model = ReadModel(out / "sparse" / "0");
  EXPECT_EQ(DetectModelFormat(out / "sparse" / "0"), ModelFormat::kBinary);
  for (const DatabaseImage& row : images) {
    const RigView& view = rig.views().at(row.image_id - 1);
    const Rigid3 pose = rig.CamFromWorld(view);
    EXPECT_EQ(row.name, view.name + ".png");
    // prior_t holds the camera centre (what colmap 3.8 reads), not t.
    EXPECT_LT((*row.prior_position - pose.Centre()).norm(), 1e-12);
    EXPECT_LT(RotationDistanceDeg(*row.prior_rotation, pose.rotation), 1e-9);
    EXPECT_EQ(model.image(row.image_id).name, row.name);
    EXPECT_LT((model.image(row.image_id).cam_from_world.translation -
               pose.translation)
                  .norm(),
              1e-12);
    // images/ links to the specimen's file; masks/ has colmap's names.
    EXPECT_TRUE(fs::is_symlink(out / "images" / row.name));
    EXPECT_TRUE(fs::equivalent(out / "images" / row.name,
                               specimen / "images" / row.name));
    EXPECT_TRUE(fs::is_regular_file(out / "masks" / (row.name + ".png")));
  }
}

TEST(ColmapExportTest, RefusesMissingInputsAndExistingDatabases) {
  const fs::path specimen = MakeSpecimen("export_errors");
  const fs::path out = specimen.parent_path() / "project";
  fs::remove(specimen / "images" / "t1_p02.png");
  try {
    ExportColmapProject(specimen, out, ColmapExportOptions{});
    FAIL();
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("t1_p02"), std::string::npos);
  }
  EXPECT_FALSE(fs::exists(out));  // nothing written before the checks
  ColmapExportOptions skip;
  skip.skip_missing_images = true;
  skip.copy_images = true;
  skip.model_format = ModelFormat::kText;
  const ColmapExportSummary summary = ExportColmapProject(specimen, out, skip);
  EXPECT_EQ(summary.num_images, 7u);
  EXPECT_EQ(summary.skipped, std::vector<std::string>{"t1_p02"});
  EXPECT_FALSE(fs::is_symlink(out / "images" / "t0_p00.png"));
  EXPECT_THROW(ExportColmapProject(specimen, out, skip), FileError);
  skip.overwrite = true;
  EXPECT_EQ(ExportColmapProject(specimen, out, skip).num_images, 7u);

  fs::remove(specimen / "masks" / "t0_p01.png");
  EXPECT_THROW(ExportColmapProject(specimen, out, skip), FileError);
}

TEST(ColmapExportTest, RefusesToWriteIntoTheSpecimensOwnFolders) {
  const fs::path specimen = MakeSpecimen("export_into_itself");
  const std::string image_bytes =
      testing::FileBytes(specimen / "images" / "t0_p00.png");
  EXPECT_THROW(ExportColmapProject(specimen, specimen, ColmapExportOptions{}),
               FileError);
  EXPECT_FALSE(fs::is_symlink(specimen / "images" / "t0_p00.png"));
  EXPECT_EQ(testing::FileBytes(specimen / "images" / "t0_p00.png"),
            image_bytes);
}

TEST(ColmapImportTest, ReadsProjectsAndModelFoldersAndChecksImages) {
  const fs::path specimen = MakeSpecimen("import_project", false);
  const fs::path out = specimen.parent_path() / "project";
  ExportColmapProject(specimen, out, ColmapExportOptions{});
  EXPECT_EQ(FindColmapModel(out), out / "sparse" / "0");
  const ColmapImport project = ImportColmap(out);
  EXPECT_EQ(project.reconstruction.images().size(), 8u);
  EXPECT_EQ(project.images_dir, out / "images");
  const ColmapImport model = ImportColmap(out / "sparse" / "0");
  EXPECT_TRUE(model.images_dir.empty());
  fs::remove(out / "images" / "t0_p03.png");
  try {
    ImportColmap(out);
    FAIL();
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("t0_p03.png"), std::string::npos);
  }
  EXPECT_THROW(FindColmapModel(specimen), FileError);
}

// The exported project is a valid COLMAP project: model_analyzer reads the
// model, and feature_extractor uses our database (camera, images, masks)
// without complaint and keeps our priors.
TEST(ColmapExportColmapTest, ColmapAcceptsTheExportedProject) {
  ENTO3D_SKIP_WITHOUT_COLMAP();
  const fs::path specimen = MakeSpecimen("export_colmap");
  const fs::path out = specimen.parent_path() / "project";
  ExportColmapProject(specimen, out, ColmapExportOptions{});
  testing::RunColmap("model_analyzer",
                     {"--path", (out / "sparse" / "0").string()}, out);
  const std::vector<DatabaseImage> before =
      Database::Open(out / "database.db").ReadAllImages();
  testing::RunColmap(
      "feature_extractor",
      {"--database_path", (out / "database.db").string(), "--image_path",
       (out / "images").string(), "--ImageReader.mask_path",
       (out / "masks").string(), "--ImageReader.single_camera", "1",
       "--SiftExtraction.use_gpu", "0", "--SiftExtraction.num_threads", "2"},
      out);
  const Database db = Database::Open(out / "database.db");
  EXPECT_EQ(db.NumCameras(), 1u);  // colmap used our camera
  EXPECT_EQ(db.NumKeypointImages(), 8u);
  const std::vector<DatabaseImage> after = db.ReadAllImages();
  ASSERT_EQ(after.size(), before.size());
  for (size_t i = 0; i < after.size(); ++i) {
    EXPECT_EQ(after[i].name, before[i].name);
    EXPECT_EQ(*after[i].prior_position, *before[i].prior_position);
  }
  // The masks were applied: no keypoint outside the unmasked rectangle.
  for (const DatabaseImage& image : after) {
    const FeatureKeypoints keypoints = db.ReadKeypoints(image.image_id);
    for (size_t k = 0; k < keypoints.size(); ++k) {
      const Eigen::Vector2d xy = keypoints.xy(k);
      EXPECT_TRUE(xy.x() >= 19 && xy.x() <= 141 && xy.y() >= 19 &&
                  xy.y() <= 101)
          << image.name << " keypoint at " << xy.transpose();
    }
  }
}

}  // namespace
}  // namespace ento3d
