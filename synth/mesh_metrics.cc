#include "synth/mesh_metrics.h"

#include <chrono>
#include <cmath>

#include "core/error.h"
#include "synth/mesh_distance.h"

namespace ento3d {

bool MeshMetricsOptions::Check(std::string* error) const {
  if (thresholds_mm.empty()) {
    *error = "thresholds_mm is empty: give at least one threshold";
    return false;
  }
  for (const double tau : thresholds_mm) {
    if (!(tau > 0.0) || !std::isfinite(tau)) {
      *error = StrCat("threshold ", tau, " mm: must be a positive number");
      return false;
    }
  }
  return sampling.Check(error);
}

MeshShape DescribeMeshShape(const TriangleMesh& mesh,
                            bool weld_identical_vertices) {
  MeshShape shape;
  shape.topology = AnalyzeTopology(mesh, weld_identical_vertices);
  shape.area_mm2 = mesh.SurfaceArea();
  shape.signed_volume_mm3 = SignedVolume(mesh);
  return shape;
}

MeshMetrics EvaluateMesh(const TriangleMesh& estimate,
                         const TriangleMesh& truth,
                         const MeshMetricsOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  std::string why;
  Require<OptionError>(options.Check(&why), "mesh metrics: ", why);
  Require(!estimate.faces.empty(), "mesh metrics: the mesh has no faces");
  Require(!truth.faces.empty(), "mesh metrics: the true mesh has no faces");
  MeshMetrics metrics;
  metrics.estimate =
      DescribeMeshShape(estimate, options.merge_duplicate_vertices);
  metrics.truth = DescribeMeshShape(truth, options.merge_duplicate_vertices);

  const SurfaceSamples estimate_samples =
      SampleSurface(estimate, options.sampling);
  const SurfaceSamples truth_samples = SampleSurface(truth, options.sampling);
  metrics.estimate_samples = estimate_samples.points.size();
  metrics.truth_samples = truth_samples.points.size();

  std::vector<float> accuracy, completeness;
  std::vector<int32_t> nearest_true_face;
  ClosestDistances(TriangleBvh(truth), estimate_samples.points, &accuracy,
                   &nearest_true_face);
  ClosestDistances(TriangleBvh(estimate), truth_samples.points, &completeness,
                   nullptr);
  metrics.accuracy = Summarize(accuracy);
  metrics.completeness = Summarize(completeness);
  metrics.chamfer_mm =
      0.5 * (metrics.accuracy.mean + metrics.completeness.mean);
  metrics.hausdorff_mm =
      std::max(metrics.accuracy.max, metrics.completeness.max);
  for (const double tau : options.thresholds_mm) {
    metrics.scores.push_back(ScoreAtThreshold(accuracy, completeness, tau));
  }

  double cos_sum = 0.0;
  size_t cos_count = 0;
  for (size_t i = 0; i < estimate_samples.points.size(); ++i) {
    if (nearest_true_face[i] < 0) continue;
    const Eigen::Vector3f n = FaceNormal(estimate, estimate_samples.faces[i]);
    const Eigen::Vector3f m = FaceNormal(truth, nearest_true_face[i]);
    cos_sum += std::abs(n.dot(m));
    ++cos_count;
  }
  metrics.normal_consistency =
      cos_count > 0 ? cos_sum / cos_count : std::nan("");
  metrics.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  return metrics;
}

}  // namespace ento3d
