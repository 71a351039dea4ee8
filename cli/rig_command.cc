// ento3d rig: validate a rig.yaml, print the rig and its view plan, or write
// a documented default rig.yaml to start from.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli/commands.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/rig_config_io.h"
#include "core/rig_model.h"
#include "rigctl/hardware_config.h"

namespace fs = std::filesystem;

namespace ento3d::cli {
namespace {

struct RigCommandOptions {
  std::string path;           // rig.yaml or a specimen folder holding one
  bool print_poses = false;   // also list every view's pose
  std::string write_default;  // write a default rig.yaml here and stop
};

fs::path RigYamlPath(const std::string& path) {
  const fs::path p(path);
  std::error_code ec;
  if (fs::is_directory(p, ec)) return p / "rig.yaml";
  return p;
}

void RunRigCommand(const RigCommandOptions& options) {
  if (!options.write_default.empty()) {
    const fs::path out(options.write_default);
    std::error_code ec;
    Require<FileError>(!fs::exists(out, ec), out.string(),
                       ": already exists; not overwriting it");
    // The hardware section (rigctl's) documents the rig's ports and axes.
    WriteFileAtomically(out, RigConfigToYaml(RigConfig{}) +
                                 HardwareConfigToYaml(HardwareConfig{}));
    std::printf("wrote %s\n", out.string().c_str());
    return;
  }
  Require<OptionError>(
      !options.path.empty(),
      "rig: give a rig.yaml or a specimen folder (or --write-default)");
  const fs::path yaml = RigYamlPath(options.path);
  const RigModel rig(LoadRigConfig(yaml));
  const Camera camera = rig.MakeCamera();
  const RigConfig& c = rig.config();
  std::printf("%s: valid\n", yaml.string().c_str());
  std::printf("camera    %s %dx%d, f = %.3f mm / %.5f mm = %.2f px\n",
              camera.ModelName().c_str(), camera.width, camera.height,
              c.camera.focal_length_mm, c.camera.pixel_size_mm,
              camera.FocalLengthX());
  const double footprint = c.geometry.distance_mm / camera.FocalLengthX();
  std::printf(
      "distance  %.3f mm (ground pixel %.4f mm, field %.1f x %.1f mm)\n",
      c.geometry.distance_mm, footprint, footprint * camera.width,
      footprint * camera.height);
  std::printf(
      "views     %zu = %zu tilts x %d pans, %d focus slices (%.3f mm apart)\n",
      rig.views().size(), c.acquisition.tilts_deg.size(),
      c.acquisition.pan_count, c.acquisition.focus_slices,
      c.geometry.rail_step_mm);
  if (!options.print_poses) return;
  std::printf("%-8s %8s %8s %10s %10s %10s  %s\n", "view", "tilt", "pan",
              "cx_mm", "cy_mm", "cz_mm", "qw qx qy qz (cam_from_world)");
  for (const RigView& view : rig.views()) {
    const Rigid3 pose = rig.CamFromWorld(view);
    const Eigen::Vector3d centre = pose.Centre();
    const Eigen::Quaterniond& q = pose.rotation;
    std::printf("%-8s %8.2f %8.2f %10.4f %10.4f %10.4f  %.6f %.6f %.6f %.6f\n",
                view.name.c_str(), view.tilt_deg, view.pan_deg, centre.x(),
                centre.y(), centre.z(), q.w(), q.x(), q.y(), q.z());
  }
}

}  // namespace

void AddRigCommand(CLI::App& app) {
  auto options = std::make_shared<RigCommandOptions>();
  CLI::App* cmd = app.add_subcommand("rig",
                                     "Check a rig.yaml and print the rig, its "
                                     "view plan and (with --poses) every pose");
  cmd->add_option("path", options->path,
                  "rig.yaml, or a specimen folder that holds one");
  cmd->add_flag("--poses", options->print_poses,
                "List each view's camera centre and rotation");
  cmd->add_option("--write-default", options->write_default,
                  "Write a documented default rig.yaml to this path and stop");
  cmd->callback([options] { RunRigCommand(*options); });
}

}  // namespace ento3d::cli
