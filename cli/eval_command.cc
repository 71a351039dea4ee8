// ento3d eval: score a step's output against the ground truth of a synthetic
// specimen folder (written by `ento3d synth`): clouds and meshes against the
// true mesh, poses against the true poses, images and masks against the true
// ones. Prints a table; --json writes the numbers for benchmarks and checks.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "colmap_bridge/model_io.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/ply_io.h"
#include "synth/cloud_metrics.h"
#include "synth/folder_metrics.h"
#include "synth/mesh_metrics.h"
#include "synth/metrics_report.h"
#include "synth/pose_metrics.h"
#include "synth/truth_io.h"

namespace fs = std::filesystem;

namespace ento3d::cli {
namespace {

// Where the truth lives: a specimen folder (with truth/), its truth/ folder
// itself, or (for clouds and meshes) the true mesh file.
struct TruthPaths {
  fs::path dir;   // the truth/ folder
  fs::path mesh;  // truth/mesh.ply or the given file
};

TruthPaths ResolveTruth(const std::string& given) {
  const fs::path path(given);
  std::error_code ec;
  Require<FileError>(fs::exists(path, ec), path.string(),
                     ": does not exist (give a specimen folder written by "
                     "`ento3d synth`, its truth/ folder or a true mesh .ply)");
  TruthPaths truth;
  if (fs::is_regular_file(path, ec)) {
    truth.mesh = path;
    truth.dir = path.parent_path();
  } else if (fs::is_directory(path / "truth", ec)) {
    truth.dir = path / "truth";
  } else {
    truth.dir = path;
  }
  if (truth.mesh.empty()) truth.mesh = truth.dir / "mesh.ply";
  return truth;
}

fs::path RequireFile(const fs::path& path, const std::string& what) {
  std::error_code ec;
  Require<FileError>(fs::is_regular_file(path, ec), path.string(),
                     ": not found (", what, ")");
  return path;
}

fs::path RequireFolder(const fs::path& path, const std::string& what) {
  std::error_code ec;
  Require<FileError>(fs::is_directory(path, ec), path.string(),
                     ": not a folder (", what, ")");
  return path;
}

// Estimated poses: a COLMAP model folder (what `ento3d refine` and
// `ento3d sfm` write) as it is, else a poses.json or a folder holding one.
Reconstruction ReadEstimatedPoses(const std::string& given) {
  fs::path path(given);
  std::error_code ec;
  if (IsModelFolder(path)) return ReadModel(path);
  if (fs::is_directory(path, ec)) path /= "poses.json";
  return ReadPosesJson(RequireFile(path, "the estimated poses"));
}

// Options shared by the cloud and mesh subcommands.
struct SurfaceArgs {
  std::string input;           // the cloud or mesh .ply
  std::string truth;           // folder or true mesh
  std::vector<double> tau_mm;  // thresholds in millimetres
  std::vector<double> tau_px;  // thresholds in ground pixels
  double samples_per_mm2 = SurfaceSamplingOptions{}.samples_per_mm2;
  uint64_t seed = SurfaceSamplingOptions{}.seed;
  bool no_parts = false;  // cloud only: skip the per-part rows
  std::string json;       // write the JSON here
  // Poses the input was reconstructed from: the input is moved by the Sim3
  // that aligns their camera centres onto the true ones (the refinement's
  // gauge) before scoring.
  std::string align_poses;
};

void AddSurfaceOptions(CLI::App* cmd, SurfaceArgs* args, const char* what) {
  cmd->add_option("input", args->input, what)->required();
  cmd->add_option("--truth", args->truth,
                  "Specimen folder from `ento3d synth`, its truth/ folder, or "
                  "the true mesh .ply")
      ->required();
  cmd->add_option("--tau-mm", args->tau_mm,
                  "Thresholds tau in mm (repeatable; default 0.05)");
  cmd->add_option("--tau-px", args->tau_px,
                  "Thresholds tau in ground pixels (mean distance to the "
                  "specimen / focal length, from truth/poses.json)");
  cmd->add_option("--density", args->samples_per_mm2,
                  "Surface samples per mm^2 for completeness")
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "Seed of the surface sampling")
      ->capture_default_str();
  cmd->add_option("--json", args->json, "Also write the metrics as JSON here");
  cmd->add_option("--align-poses", args->align_poses,
                  "Poses the input was made from (a COLMAP model or "
                  "poses.json): move it by the similarity that aligns their "
                  "camera centres onto the true ones first");
}

// The similarity from the frame of `args.align_poses` onto the truth's
// (identity without it), printed.
Sim3 TruthFromInput(const SurfaceArgs& args, const TruthPaths& truth) {
  if (args.align_poses.empty()) return Sim3();
  PoseMetricsOptions options;
  options.align = true;
  const PoseMetrics metrics = EvaluatePoses(
      ReadEstimatedPoses(args.align_poses),
      ReadPosesJson(RequireFile(truth.dir / "poses.json",
                                "--align-poses needs the true poses")),
      {}, options);
  const Sim3& sim = metrics.truth_from_estimate;
  std::printf(
      "aligned by the poses in %s: scale %.6f, rotation %.4f deg, "
      "translation %.4f mm (centres then %.4f mm rms off)\n",
      args.align_poses.c_str(), sim.scale,
      RotationDistanceDeg(sim.rotation, Eigen::Quaterniond::Identity()),
      sim.translation.norm(), metrics.centre_mm.rms);
  return sim;
}

// Points by the similarity, normals by its rotation.
void MoveBy(const Sim3& sim, std::vector<Eigen::Vector3f>* points,
            std::vector<Eigen::Vector3f>* normals) {
  for (Eigen::Vector3f& p : *points) p = (sim * p.cast<double>()).cast<float>();
  for (Eigen::Vector3f& n : *normals)
    n = (sim.rotation * n.cast<double>()).cast<float>();
}

// The thresholds in mm: --tau-mm as given, --tau-px times the ground pixel.
std::vector<double> ThresholdsMm(const SurfaceArgs& args,
                                 const TruthPaths& truth,
                                 const TriangleMesh& true_mesh) {
  std::vector<double> thresholds = args.tau_mm;
  if (!args.tau_px.empty()) {
    const fs::path poses =
        RequireFile(truth.dir / "poses.json",
                    "--tau-px needs the true poses; give --tau-mm");
    const double ground_px =
        GroundPixelMm(ReadPosesJson(poses), BoundingBoxCentre(true_mesh));
    std::printf("ground pixel %.5f mm (from %s)\n", ground_px,
                poses.string().c_str());
    for (const double px : args.tau_px) thresholds.push_back(px * ground_px);
  }
  if (thresholds.empty()) thresholds = CloudMetricsOptions{}.thresholds_mm;
  return thresholds;
}

void WriteJson(const std::string& path, const std::string& json) {
  if (path.empty()) return;
  WriteFileAtomically(path, json);
  std::printf("wrote %s\n", path.c_str());
}

void RunCloud(const SurfaceArgs& args) {
  const TruthPaths truth = ResolveTruth(args.truth);
  const TriangleMesh true_mesh =
      ReadPlyMesh(RequireFile(truth.mesh, "the true mesh"));
  PointCloud cloud = ReadPlyPointCloud(args.input);
  MoveBy(TruthFromInput(args, truth), &cloud.points, &cloud.normals);
  CloudMetricsOptions options;
  options.thresholds_mm = ThresholdsMm(args, truth, true_mesh);
  options.sampling.samples_per_mm2 = args.samples_per_mm2;
  options.sampling.seed = args.seed;
  options.per_part = !args.no_parts;
  const CloudMetrics metrics = EvaluateCloud(cloud, true_mesh, options);
  std::fputs(CloudMetricsTable(metrics).c_str(), stdout);
  WriteJson(args.json,
            CloudMetricsJson(metrics, args.input, truth.mesh.string()));
}

void RunMesh(const SurfaceArgs& args) {
  const TruthPaths truth = ResolveTruth(args.truth);
  const TriangleMesh true_mesh =
      ReadPlyMesh(RequireFile(truth.mesh, "the true mesh"));
  TriangleMesh mesh = ReadPlyMesh(args.input);
  Require<FormatError>(!mesh.faces.empty(), args.input,
                       ": has no faces (for a point cloud use `eval cloud`)");
  MoveBy(TruthFromInput(args, truth), &mesh.vertices, &mesh.normals);
  MeshMetricsOptions options;
  options.thresholds_mm = ThresholdsMm(args, truth, true_mesh);
  options.sampling.samples_per_mm2 = args.samples_per_mm2;
  options.sampling.seed = args.seed;
  const MeshMetrics metrics = EvaluateMesh(mesh, true_mesh, options);
  std::fputs(MeshMetricsTable(metrics).c_str(), stdout);
  WriteJson(args.json,
            MeshMetricsJson(metrics, args.input, truth.mesh.string()));
}

struct PosesArgs {
  std::string estimate;  // poses.json, or a folder holding one
  std::string truth;     // specimen folder or its truth/
  bool align = false;    // Sim3-align the camera centres first
  int points = 2000;     // true surface points for the reprojection error
  bool per_image = false;
  std::string json;
};

void RunPoses(const PosesArgs& args) {
  const TruthPaths truth = ResolveTruth(args.truth);
  std::error_code ec;
  const Reconstruction estimate = ReadEstimatedPoses(args.estimate);
  const fs::path truth_poses = RequireFile(
      truth.dir / "poses.json", "the true poses from `ento3d synth`");
  const Reconstruction true_poses = ReadPosesJson(truth_poses);
  // Reprojection points: area-weighted samples of the true surface.
  std::vector<Eigen::Vector3d> points;
  if (args.points > 0 && fs::is_regular_file(truth.mesh, ec)) {
    SurfaceSamplingOptions sampling;
    sampling.max_samples = args.points;
    for (const Eigen::Vector3f& p :
         SampleSurface(ReadPlyMesh(truth.mesh), sampling).points) {
      points.push_back(p.cast<double>());
    }
  }
  PoseMetricsOptions options;
  options.align = args.align;
  const PoseMetrics metrics =
      EvaluatePoses(estimate, true_poses, points, options);
  std::fputs(PoseMetricsTable(metrics, args.per_image).c_str(), stdout);
  WriteJson(args.json,
            PoseMetricsJson(metrics, args.estimate, truth_poses.string()));
}

struct FolderArgs {
  std::string dir;         // the estimated images or masks
  std::string truth;       // specimen folder or its truth/
  bool masked = false;     // images: score inside the true masks only
  bool luminance = false;  // images: score luminance, not channels
  double tolerance_px = MaskMetricsOptions{}.boundary_tolerance_px;
  bool per_image = false;
  std::string json;
};

void RunImages(const FolderArgs& args) {
  const TruthPaths truth = ResolveTruth(args.truth);
  const fs::path images =
      RequireFolder(truth.dir / "images", "the all-in-focus true images");
  const fs::path masks =
      args.masked ? RequireFolder(truth.dir / "masks", "the true masks")
                  : fs::path();
  ImageMetricsOptions options;
  options.luminance = args.luminance;
  const ImageFolderMetrics metrics =
      EvaluateImageFolder(args.dir, images, masks, options);
  std::fputs(ImageFolderMetricsTable(metrics, args.per_image).c_str(), stdout);
  WriteJson(args.json,
            ImageFolderMetricsJson(metrics, args.dir, images.string()));
}

void RunMasks(const FolderArgs& args) {
  const TruthPaths truth = ResolveTruth(args.truth);
  const fs::path masks = RequireFolder(truth.dir / "masks", "the true masks");
  std::error_code ec;
  const fs::path labels = fs::is_directory(truth.dir / "labels", ec)
                              ? truth.dir / "labels"
                              : fs::path();
  MaskMetricsOptions options;
  options.boundary_tolerance_px = args.tolerance_px;
  const MaskFolderMetrics metrics =
      EvaluateMaskFolder(args.dir, masks, labels, options);
  std::fputs(MaskFolderMetricsTable(metrics, args.per_image).c_str(), stdout);
  WriteJson(args.json,
            MaskFolderMetricsJson(metrics, args.dir, masks.string()));
}

void AddCloudAndMesh(CLI::App* eval) {
  auto cloud = std::make_shared<SurfaceArgs>();
  CLI::App* cmd = eval->add_subcommand(
      "cloud",
      "Accuracy, completeness and F-score of a point cloud against the true "
      "mesh, overall and per part");
  AddSurfaceOptions(cmd, cloud.get(), "The point cloud (.ply, mm)");
  cmd->add_flag("--no-parts", cloud->no_parts, "Skip the per-part rows");
  cmd->callback([cloud] { RunCloud(*cloud); });

  auto mesh = std::make_shared<SurfaceArgs>();
  cmd = eval->add_subcommand(
      "mesh",
      "Chamfer and Hausdorff distances, normal consistency, F-score and "
      "watertightness of a mesh against the true mesh");
  AddSurfaceOptions(cmd, mesh.get(), "The mesh (.ply, mm)");
  cmd->callback([mesh] { RunMesh(*mesh); });
}

void AddPoses(CLI::App* eval) {
  auto args = std::make_shared<PosesArgs>();
  CLI::App* cmd = eval->add_subcommand(
      "poses",
      "Rotation, camera-centre and reprojection errors of estimated poses "
      "against the true ones (images matched by name)");
  cmd->add_option("estimate", args->estimate,
                  "Estimated poses: a COLMAP model folder (sparse/), a "
                  "poses.json as `ento3d synth` writes, or "
                  "a folder holding one")
      ->required();
  cmd->add_option("--truth", args->truth,
                  "Specimen folder from `ento3d synth` or its truth/ folder")
      ->required();
  cmd->add_flag("--align", args->align,
                "Sim3-align the estimated camera centres onto the true ones "
                "first");
  cmd->add_option("--points", args->points,
                  "True surface points for the reprojection error (0: none)")
      ->capture_default_str();
  cmd->add_flag("--per-image", args->per_image, "List every image");
  cmd->add_option("--json", args->json, "Also write the metrics as JSON here");
  cmd->callback([args] { RunPoses(*args); });
}

void AddImagesAndMasks(CLI::App* eval) {
  auto images = std::make_shared<FolderArgs>();
  CLI::App* cmd = eval->add_subcommand(
      "images", "PSNR and SSIM of images against truth/images (by name)");
  cmd->add_option("dir", images->dir, "Folder of images, one per view")
      ->required();
  cmd->add_option("--truth", images->truth,
                  "Specimen folder from `ento3d synth` or its truth/ folder")
      ->required();
  cmd->add_flag("--masks", images->masked,
                "Score only inside the true masks (truth/masks)");
  cmd->add_flag("--luminance", images->luminance,
                "Score the luminance instead of each colour channel");
  cmd->add_flag("--per-image", images->per_image, "List every image");
  cmd->add_option("--json", images->json,
                  "Also write the metrics as JSON here");
  cmd->callback([images] { RunImages(*images); });

  auto masks = std::make_shared<FolderArgs>();
  cmd = eval->add_subcommand(
      "masks",
      "IoU, precision, recall, boundary F-score and per-part recall of masks "
      "against truth/masks and truth/labels (by name)");
  cmd->add_option("dir", masks->dir, "Folder of masks (255 specimen, 0 not)")
      ->required();
  cmd->add_option("--truth", masks->truth,
                  "Specimen folder from `ento3d synth` or its truth/ folder")
      ->required();
  cmd->add_option("--tolerance", masks->tolerance_px,
                  "Boundary match tolerance in pixels")
      ->capture_default_str();
  cmd->add_flag("--per-image", masks->per_image, "List every mask");
  cmd->add_option("--json", masks->json, "Also write the metrics as JSON here");
  cmd->callback([masks] { RunMasks(*masks); });
}

}  // namespace

void AddEvalCommand(CLI::App& app) {
  CLI::App* eval = app.add_subcommand(
      "eval",
      "Score clouds, meshes, poses, images or masks against the ground truth "
      "of a synthetic specimen (tables on stdout, --json for machines)");
  eval->require_subcommand(1);
  AddCloudAndMesh(eval);
  AddPoses(eval);
  AddImagesAndMasks(eval);
}

}  // namespace ento3d::cli
