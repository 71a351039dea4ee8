// report/index.html: one self-contained page (works from file:// and from
// any static server) that shows what each step of a specimen folder did -
// views, mask overlays, a focus stack and its fusion, camera poses before
// and after refinement, reprojection errors, depth maps, the cloud and the
// mesh in a three.js viewer, measurements, step timings and truth scores.
// Pictures and models are inlined as base64; the viewer script is the
// esbuild bundle of viewer/src (three.js from npm) made at build time.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/option_set.h"

namespace ento3d {

// A camera to draw: its centre and viewing direction in world coordinates.
struct ReportCamera {
  std::string name;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
};

// What the report needs that only other modules can read (the cli fills it:
// COLMAP models are colmap_bridge's business).
struct ReportInputs {
  std::vector<ReportCamera> cameras_before;  // the rig's prior poses
  std::vector<ReportCamera> cameras_after;   // the refined poses (sparse/)
  std::string before_source;                 // where they came from
  std::string after_source;
  std::vector<double> reprojection_errors;  // px, one per observation
};

struct ReportOptions {
  // Width of a view's thumbnail in the contact sheet, pixels.
  int thumbnail_width = 200;
  // Most views shown in the contact sheet and mask overlays (evenly spaced).
  int max_views = 60;
  // Most cloud points sent to the viewer (evenly subsampled).
  int max_cloud_points = 150000;
  // Largest mesh.glb inlined, in MB (10^6 bytes); larger ones are left out.
  double max_mesh_mb = 16.0;
  // JPEG quality of the pictures (1-100).
  int jpeg_quality = 85;
  // The viewer bundle; "" finds it (see FindViewerBundle).
  std::string viewer_js;

  bool Check(std::string* error) const;
};

// Its fields, declared once (core/option_set.h): the flags of `ento3d
// report` and its rig.yaml keys.
void DescribeOptions(OptionSet<ReportOptions>* set);

struct ReportSummary {
  std::filesystem::path path;  // report/index.html
  size_t bytes = 0;
  int views = 0;
  int mask_overlays = 0;
  int depth_maps = 0;
  size_t cloud_points = 0;  // sent to the viewer
  bool mesh = false;
  bool viewer = false;             // the three.js bundle was found and inlined
  std::vector<std::string> notes;  // sections left out, and why

  std::string Report() const;
};

// Writes FOLDER/report/index.html atomically. Sections whose inputs are
// missing say so on the page. Throws FileError when it cannot be written.
ReportSummary WriteReport(const std::filesystem::path& folder,
                          const ReportInputs& inputs,
                          const ReportOptions& options);

// The viewer bundle: $ENTO3D_VIEWER_JS, else share/ento3d/ento3d_viewer.js
// beside the executable's bin/ folder; "" when neither exists.
std::filesystem::path FindViewerBundle();

}  // namespace ento3d
