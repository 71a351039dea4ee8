// ento3d report / ento3d view: the folder's report page, and a local server
// for it. The page is written by viewer/; this file reads the COLMAP models
// (colmap_bridge) for the camera plots and reprojection errors.
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "cli/option_flags.h"
#include "colmap_bridge/model_io.h"
#include "core/error.h"
#include "core/logging.h"
#include "viewer/report_writer.h"
#include "viewer/static_server.h"

namespace fs = std::filesystem;

namespace ento3d::cli {
namespace {

std::vector<ReportCamera> Cameras(const Reconstruction& model) {
  std::vector<ReportCamera> cameras;
  for (const auto& [id, image] : model.images())
    cameras.push_back(
        {image.name, image.ProjectionCentre(), image.ViewingDirection()});
  return cameras;
}

// Every observation's reprojection error in pixels.
std::vector<double> ReprojectionErrors(const Reconstruction& model) {
  std::vector<double> errors;
  for (const auto& [id, image] : model.images()) {
    const Camera& camera = model.camera(image.camera_id);
    for (const Point2D& point : image.points2D) {
      if (!point.HasPoint3D()) continue;
      Eigen::Vector2d xy;
      if (camera.Project(
              image.cam_from_world * model.point3D(point.point3D_id).xyz, &xy))
        errors.push_back((xy - point.xy).norm());
    }
  }
  return errors;
}

// The model in `folder` (or its 0/), or false when there is none or it is
// unreadable (the report says so; it never fails for a missing picture).
bool ReadModelIfAny(const fs::path& folder, Reconstruction* model,
                    std::string* source) {
  for (const fs::path& candidate : {folder, folder / "0"}) {
    if (!IsModelFolder(candidate)) continue;
    try {
      *model = ReadModel(candidate);
      *source = candidate.string();
      return true;
    } catch (const Error& e) {
      LogWarning("report: ", e.what());
    }
  }
  return false;
}

void RunReport(const std::string& folder_text, const ReportOptions& options) {
  const fs::path folder(folder_text);
  ReportInputs inputs;
  Reconstruction before, after;
  if (ReadModelIfAny(folder / "colmap" / "sparse", &before,
                     &inputs.before_source))
    inputs.cameras_before = Cameras(before);
  if (ReadModelIfAny(folder / "sparse", &after, &inputs.after_source)) {
    inputs.cameras_after = Cameras(after);
    inputs.reprojection_errors = ReprojectionErrors(after);
  }
  const ReportSummary summary = WriteReport(folder, inputs, options);
  std::fputs(summary.Report().c_str(), stdout);
}

void AddReport(CLI::App& app) {
  auto folder = std::make_shared<std::string>();
  auto options = std::make_shared<ReportOptions>();
  CLI::App* cmd = app.add_subcommand(
      "report",
      "Write FOLDER/report/index.html: one self-contained page with the "
      "views, masks, a focus stack, camera poses, reprojection errors, depth "
      "maps, the cloud and mesh in a 3D viewer, measurements, step timings "
      "and truth scores");
  cmd->add_option("folder", *folder, "Specimen folder")->required();
  AddOptionFlags(cmd, options.get(), "Report options");
  cmd->callback([folder, options] { RunReport(*folder, *options); });
}

std::atomic<bool> g_stop{false};
extern "C" void StopServing(int) { g_stop = true; }

void AddView(CLI::App& app) {
  auto folder = std::make_shared<std::string>();
  auto options = std::make_shared<StaticServerOptions>();
  CLI::App* cmd = app.add_subcommand(
      "view",
      "Serve FOLDER/report/ over HTTP on this machine (127.0.0.1) and print "
      "its URL; Ctrl-C stops");
  cmd->add_option("folder", *folder, "Specimen folder")->required();
  cmd->add_option("--port", options->port, "TCP port (0: any free one)")
      ->capture_default_str();
  cmd->add_option("--address", options->address,
                  "Interface to listen on (another than 127.0.0.1 shows the "
                  "report to the network)")
      ->capture_default_str();
  cmd->callback([folder, options] {
    const fs::path root = fs::path(*folder) / "report";
    std::error_code ec;
    Require<FileError>(fs::exists(root / "index.html", ec),
                       (root / "index.html").string(),
                       ": not found; run `ento3d report ", *folder,
                       "` (or `ento3d run`) first");
    StaticServer server(root, *options);
    std::signal(SIGINT, StopServing);
    std::signal(SIGTERM, StopServing);
    std::printf("serving %s at %s (Ctrl-C stops)\n", root.string().c_str(),
                server.Url().c_str());
    std::fflush(stdout);
    server.Serve(g_stop);
  });
}

}  // namespace

void AddReportCommands(CLI::App& app) {
  AddReport(app);
  AddView(app);
}

}  // namespace ento3d::cli
