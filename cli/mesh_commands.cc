// ento3d mesh / ento3d measure: the fused cloud of a specimen folder (or any
// cloud) to a repaired, coloured, metric mesh with its exports; and the
// morphometrics of a mesh. The work is in mesh/; the poses and views for
// colour and landmarks come from the folder's sparse/ model (colmap_bridge).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "cli/option_flags.h"
#include "colmap_bridge/model_io.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/logging.h"
#include "core/ply_io.h"
#include "mesh/landmarks.h"
#include "mesh/mesh_export.h"
#include "mesh/mesh_measure.h"
#include "mesh/mesh_pipeline.h"

namespace fs = std::filesystem;

namespace ento3d::cli {
namespace {

struct MeshArgs {
  std::string input;      // specimen folder or cloud .ply
  std::string out;        // default: FOLDER/mesh or beside the cloud
  std::string model;      // COLMAP model folder for view colours
  std::string images;     // folder of the views
  int colour_views = 40;  // most views loaded for colour (evenly spaced)
  bool no_view_colours = false;
  double web_budget_mb = 10.0;
  MeshPipelineOptions options;
};

// The model folder to use: --model, else FOLDER/sparse (or sparse/0).
fs::path FindModel(const fs::path& folder, const std::string& given) {
  if (!given.empty()) return given;
  if (folder.empty()) return {};
  for (const fs::path& candidate : {folder / "sparse", folder / "sparse" / "0"})
    if (IsModelFolder(candidate)) return candidate;
  return {};
}

// Evenly spaced views (at most `max_views`) whose image files exist.
std::map<image_t, cv::Mat> LoadViews(const Reconstruction& reconstruction,
                                     const fs::path& images_dir,
                                     int max_views) {
  std::vector<image_t> ids;
  std::error_code ec;
  for (const auto& [id, image] : reconstruction.images())
    if (fs::is_regular_file(images_dir / image.name, ec)) ids.push_back(id);
  std::map<image_t, cv::Mat> views;
  const size_t n = ids.size();
  const size_t keep = max_views > 0 ? std::min<size_t>(n, max_views) : n;
  for (size_t k = 0; k < keep; ++k) {
    const image_t id = ids[k * n / keep];
    views[id] = ReadImage(images_dir / reconstruction.image(id).name,
                          ImageReadMode::kColor);
  }
  return views;
}

std::string ScaleSource(const fs::path& folder) {
  std::error_code ec;
  if (!folder.empty() && fs::exists(folder / "rig.yaml", ec))
    return "rig model (rig.yaml; world in mm)";
  if (!folder.empty() && fs::is_directory(folder / "truth", ec))
    return "synthetic scene (world in mm)";
  return "the cloud's coordinates, taken as mm";
}

void RunMesh(MeshArgs args) {
  const fs::path input(args.input);
  std::error_code ec;
  Require<FileError>(fs::exists(input, ec), input.string(),
                     ": does not exist (give a specimen folder with "
                     "dense/fused.ply, or a cloud .ply)");
  const bool is_folder = fs::is_directory(input, ec);
  const fs::path folder = is_folder ? input : fs::path();
  const fs::path cloud_path = is_folder ? input / "dense" / "fused.ply" : input;
  Require<FileError>(fs::is_regular_file(cloud_path, ec), cloud_path.string(),
                     ": not found; run `ento3d densify` first or give the "
                     "cloud .ply");
  const fs::path out = !args.out.empty() ? fs::path(args.out)
                       : is_folder       ? input / "mesh"
                                         : cloud_path.parent_path() / "mesh";
  Require<OptionError>(args.web_budget_mb > 0,
                       "--web-budget-mb = ", args.web_budget_mb,
                       ": must be > 0");
  args.options.web_budget_bytes = size_t(args.web_budget_mb * 1e6);
  args.options.scale_source = ScaleSource(folder);

  const PointCloud cloud = ReadPlyPointCloud(cloud_path);
  MeshInputs inputs;
  inputs.cloud_source = cloud_path.string();
  inputs.input_files.push_back(cloud_path.string());
  Reconstruction reconstruction;
  const fs::path model = FindModel(folder, args.model);
  if (!model.empty()) {
    reconstruction = ReadModel(model);
    inputs.reconstruction = &reconstruction;
    inputs.input_files.push_back(model.string());
    const fs::path images_dir = !args.images.empty() ? fs::path(args.images)
                                : !folder.empty()    ? folder / "images"
                                                     : fs::path();
    if (!args.no_view_colours && !images_dir.empty()) {
      inputs.images = LoadViews(reconstruction, images_dir, args.colour_views);
      if (inputs.images.empty())
        LogWarning("no view of ", model.string(), " found in ",
                   images_dir.string(), "; colours come from the cloud");
    }
  }
  MeshPipelineSummary summary;
  RunMeshPipeline(cloud, inputs, args.options, out, &summary);
  // The steps were logged on stderr as they ended; stdout gets the result.
  std::fputs(summary.ResultReport().c_str(), stdout);
}

void AddMeshCommand(CLI::App& app) {
  auto args = std::make_shared<MeshArgs>();
  MeshPipelineOptions& o = args->options;
  CLI::App* cmd = app.add_subcommand(
      "mesh",
      "Mesh a fused cloud: outlier removal, normals, Poisson (trimmed) or "
      "advancing-front surface, repair, colour; writes mesh.ply, .obj, .stl, "
      ".glb and mesh.json");
  cmd->add_option("input", args->input,
                  "Specimen folder (reads dense/fused.ply) or a cloud .ply")
      ->required();
  cmd->add_option("--out", args->out,
                  "Output folder (default FOLDER/mesh, or mesh/ beside the "
                  "cloud)");
  // One flag per declared field (mesh/mesh_pipeline.h); these are set by
  // the flags below instead: bare flags, and the budget in MB.
  AddOptionFlags(cmd, &o, "Mesh options",
                 {"recompute-normals", "no-clean", "web-budget-bytes"});
  cmd->add_flag("--recompute-normals", o.cleanup.recompute_normals,
                "Estimate normals even when the cloud has them");
  cmd->add_flag("--no-clean", o.skip_cleanup,
                "Skip the clean-up (the cloud is clean and has oriented "
                "normals)");
  cmd->add_option("--web-budget-mb", args->web_budget_mb,
                  "Size budget of mesh.glb in MB (10^6 bytes)")
      ->capture_default_str();
  cmd->add_option("--model", args->model,
                  "COLMAP model of the views for colour (default "
                  "FOLDER/sparse)");
  cmd->add_option("--images", args->images,
                  "Folder of the views (default FOLDER/images)");
  cmd->add_option("--colour-views", args->colour_views,
                  "Most views loaded for colour, evenly spaced (0: all)")
      ->capture_default_str();
  cmd->add_flag("--no-view-colours", args->no_view_colours,
                "Colour from the cloud, not from the views");
  cmd->callback([args] { RunMesh(*args); });
}

struct MeasureArgs {
  std::string input;                   // mesh file or specimen folder
  std::string landmarks;               // landmarks JSON
  std::string model;                   // reconstruction for pixel landmarks
  std::string json;                    // output JSON
  TriangulationOptions triangulation;  // defaults of pixel landmarks
};

void RunMeasure(const MeasureArgs& args) {
  std::string error;
  Require<OptionError>(args.triangulation.Check(&error), error);
  const fs::path input(args.input);
  std::error_code ec;
  const bool is_folder = fs::is_directory(input, ec);
  const fs::path mesh_path = is_folder ? input / "mesh" / "mesh.ply" : input;
  Require<FileError>(fs::is_regular_file(mesh_path, ec), mesh_path.string(),
                     ": not found; run `ento3d mesh` first or give a mesh "
                     "(.ply, .obj, .stl, .glb)");
  const TriangleMesh mesh = ReadMeshFile(mesh_path);
  MeshMeasurements measurements = MeasureMesh(mesh, mesh_path.string());
  if (!args.landmarks.empty()) {
    Reconstruction reconstruction;
    const fs::path model =
        FindModel(is_folder ? input : fs::path(), args.model);
    if (!model.empty()) reconstruction = ReadModel(model);
    AddLandmarkDistances(
        ReadLandmarks(args.landmarks, model.empty() ? nullptr : &reconstruction,
                      args.triangulation),
        &measurements);
  }
  std::fputs(measurements.Table().c_str(), stdout);
  const fs::path json = !args.json.empty()
                            ? fs::path(args.json)
                            : mesh_path.parent_path() / "measurements.json";
  // The source relative to the JSON's folder, so a folder that moves (or a
  // resumed run in a copy) keeps the same file.
  measurements.source =
      fs::absolute(mesh_path)
          .lexically_relative(fs::absolute(json).parent_path())
          .generic_string();
  WriteFileAtomically(json, measurements.Json());
  std::printf("wrote %s\n", json.string().c_str());
}

void AddMeasureCommand(CLI::App& app) {
  auto args = std::make_shared<MeasureArgs>();
  CLI::App* cmd = app.add_subcommand(
      "measure",
      "Measure a mesh in mm: bounding box, principal axes, area, volume "
      "(closed meshes only), landmark distances with uncertainty");
  cmd->add_option("input", args->input,
                  "Mesh file (.ply, .obj, .stl, .glb) or specimen folder "
                  "(reads mesh/mesh.ply)")
      ->required();
  cmd->add_option("--landmarks", args->landmarks,
                  "Landmarks JSON: 3D points or pixels in 2+ views (see "
                  "mesh/landmarks.h)");
  cmd->add_option("--model", args->model,
                  "COLMAP model for pixel landmarks (default FOLDER/sparse)");
  AddOptionFlags(cmd, &args->triangulation, "Landmark options");
  cmd->add_option("--json", args->json,
                  "Write the measurements here (default measurements.json "
                  "beside the mesh)");
  cmd->callback([args] { RunMeasure(*args); });
}

}  // namespace

void AddMeshCommands(CLI::App& app) {
  AddMeshCommand(app);
  AddMeasureCommand(app);
}

}  // namespace ento3d::cli
