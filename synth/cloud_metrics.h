// A reconstructed point cloud scored against the true mesh, as in the DTU
// and Tanks-and-Temples protocols: accuracy (cloud -> surface distances),
// completeness (surface samples -> cloud distances), and precision,
// completeness share and F-score at thresholds tau. Reported for the whole
// specimen, for each part label of the true mesh and for the thin parts
// (legs, antennae, wings) together. Everything in millimetres.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/point_cloud.h"
#include "core/reconstruction.h"
#include "synth/metric_stats.h"
#include "synth/surface_sampling.h"

namespace ento3d {

struct CloudMetricsOptions {
  // Thresholds tau in millimetres (about 2.5 ground pixels of the reference
  // rig: 150 mm away, 65 mm lens, 8.22 um pixels).
  std::vector<double> thresholds_mm = {0.05};
  // Samples of the true surface for completeness.
  SurfaceSamplingOptions sampling;
  // Also score each part label of the true mesh and the thin parts.
  bool per_part = true;

  bool Check(std::string* error) const;
};

// The scores of one part (or of the whole specimen).
struct CloudPartMetrics {
  std::string name;         // "all", "body", "legs", ..., "thin"
  std::vector<int> labels;  // the face labels it covers; empty for "all"
  ErrorStats accuracy;      // cloud points -> true surface, mm
  ErrorStats completeness;  // true surface samples -> cloud, mm
  std::vector<ThresholdScores> scores;  // one per threshold
};

struct CloudMetrics {
  size_t num_points = 0;                // finite cloud points scored
  size_t num_surface_samples = 0;       // true surface samples
  double surface_area_mm2 = 0.0;        // of the true mesh
  double samples_per_mm2 = 0.0;         // sampling density used
  std::vector<CloudPartMetrics> parts;  // "all" first
  double seconds = 0.0;                 // wall time of the evaluation
};

// Throws OptionError for bad options and Error when the true mesh has no
// faces or is inconsistent. An empty cloud scores zero, it does not throw.
CloudMetrics EvaluateCloud(const PointCloud& cloud, const TriangleMesh& truth,
                           const CloudMetricsOptions& options);

// The ground footprint of one pixel at the specimen, in mm: the mean over
// the images of (distance from the camera centre to `specimen_centre`)
// divided by the camera's mean focal length in pixels. Throws Error when
// the reconstruction has no images.
double GroundPixelMm(const Reconstruction& truth,
                     const Eigen::Vector3d& specimen_centre);

// The centre of a mesh's bounding box (the specimen centre for the above).
Eigen::Vector3d BoundingBoxCentre(const TriangleMesh& mesh);

}  // namespace ento3d
