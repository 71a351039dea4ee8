// A reconstructed mesh scored against the true mesh: two-sided (chamfer)
// and Hausdorff distances from area-weighted samples of both surfaces,
// normal consistency, precision / completeness / F-score at thresholds, and
// the topology, area and volume of both meshes. Millimetres throughout.
#pragma once

#include <string>
#include <vector>

#include "core/mesh_topology.h"
#include "core/point_cloud.h"
#include "synth/metric_stats.h"
#include "synth/surface_sampling.h"

namespace ento3d {

// A mesh's topology with its area and signed volume (a volume only when
// the topology is watertight; positive when the faces point outward).
struct MeshShape {
  MeshTopology topology;
  double area_mm2 = 0.0;
  double signed_volume_mm3 = 0.0;
};

// With `weld_identical_vertices` for triangle soups (see AnalyzeTopology).
MeshShape DescribeMeshShape(const TriangleMesh& mesh,
                            bool weld_identical_vertices);

struct MeshMetricsOptions {
  // Thresholds tau in millimetres for precision / completeness / F-score.
  std::vector<double> thresholds_mm = {0.05};
  // Samples of both surfaces (same density and seed for each).
  SurfaceSamplingOptions sampling;
  // Merge vertices at identical positions before the topology checks.
  bool merge_duplicate_vertices = true;

  bool Check(std::string* error) const;
};

struct MeshMetrics {
  ErrorStats accuracy;        // estimate samples -> true surface, mm
  ErrorStats completeness;    // true samples -> estimated surface, mm
  double chamfer_mm = 0.0;    // mean of the two mean distances
  double hausdorff_mm = 0.0;  // larger of the two maxima (over samples)
  // Mean |cos| between each estimate sample's face normal and the normal of
  // the nearest true face (1: parallel everywhere).
  double normal_consistency = 0.0;
  std::vector<ThresholdScores> scores;  // one per threshold
  size_t estimate_samples = 0;
  size_t truth_samples = 0;
  MeshShape estimate;    // of the reconstructed mesh
  MeshShape truth;       // of the true mesh
  double seconds = 0.0;  // wall time
};

// Throws OptionError for bad options and Error when either mesh has no
// faces or is inconsistent.
MeshMetrics EvaluateMesh(const TriangleMesh& estimate,
                         const TriangleMesh& truth,
                         const MeshMetricsOptions& options);

}  // namespace ento3d
