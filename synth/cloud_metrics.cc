#include "synth/cloud_metrics.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>

#include "core/error.h"
#include "core/progress.h"
#include "synth/mesh_distance.h"
#include "synth/point_kd_tree.h"
#include "synth/truth_io.h"

namespace ento3d {
namespace {

// The parts to report: every label of the true mesh, then the thin ones.
std::vector<CloudPartMetrics> PartsOf(const TriangleMesh& truth) {
  std::vector<CloudPartMetrics> parts(1);
  parts[0].name = "all";
  const std::set<int> labels(truth.face_labels.begin(),
                             truth.face_labels.end());
  CloudPartMetrics thin;
  thin.name = "thin";
  for (const int label : labels) {
    CloudPartMetrics part;
    part.name = PartLabelName(label);
    part.labels = {label};
    parts.push_back(part);
    if (IsThinPart(static_cast<SpecimenPart>(label)))
      thin.labels.push_back(label);
  }
  if (!thin.labels.empty()) parts.push_back(thin);
  return parts;
}

// The distances whose face label is one of `labels`.
std::vector<float> Select(const std::vector<float>& distances,
                          const std::vector<int32_t>& faces,
                          const std::vector<int32_t>& face_labels,
                          const std::vector<int>& labels) {
  std::vector<float> selected;
  for (size_t i = 0; i < distances.size(); ++i) {
    const int32_t face = faces[i];
    if (face < 0) continue;
    if (std::find(labels.begin(), labels.end(), face_labels[face]) !=
        labels.end()) {
      selected.push_back(distances[i]);
    }
  }
  return selected;
}

void Score(const std::vector<float>& accuracy,
           const std::vector<float>& completeness,
           const std::vector<double>& thresholds, CloudPartMetrics* part) {
  part->accuracy = Summarize(accuracy);
  part->completeness = Summarize(completeness);
  for (const double tau : thresholds) {
    part->scores.push_back(ScoreAtThreshold(accuracy, completeness, tau));
  }
}

}  // namespace

bool CloudMetricsOptions::Check(std::string* error) const {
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

CloudMetrics EvaluateCloud(const PointCloud& cloud, const TriangleMesh& truth,
                           const CloudMetricsOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  std::string why;
  Require<OptionError>(options.Check(&why), "cloud metrics: ", why);
  Require(!truth.faces.empty(), "cloud metrics: the true mesh has no faces");
  Progress progress("score cloud", 4);
  std::vector<Eigen::Vector3f> points;
  points.reserve(cloud.points.size());
  for (const Eigen::Vector3f& p : cloud.points) {
    if (p.allFinite()) points.push_back(p);
  }
  CloudMetrics metrics;
  metrics.num_points = points.size();

  // Accuracy: each cloud point to the true surface, with its nearest face.
  const TriangleBvh bvh(truth);
  progress.Advance();
  std::vector<float> accuracy;
  std::vector<int32_t> point_faces;
  ClosestDistances(bvh, points, &accuracy, &point_faces);
  progress.Advance();

  // Completeness: each true surface sample to the cloud.
  const SurfaceSamples samples = SampleSurface(truth, options.sampling);
  metrics.num_surface_samples = samples.points.size();
  metrics.surface_area_mm2 = samples.area_mm2;
  metrics.samples_per_mm2 = samples.samples_per_mm2;
  const PointKdTree tree(points);
  progress.Advance();
  std::vector<float> completeness;
  NearestDistances(tree, samples.points, &completeness);
  progress.Advance();

  metrics.parts =
      options.per_part ? PartsOf(truth) : std::vector<CloudPartMetrics>(1);
  metrics.parts[0].name = "all";
  Score(accuracy, completeness, options.thresholds_mm, &metrics.parts[0]);
  for (size_t k = 1; k < metrics.parts.size(); ++k) {
    CloudPartMetrics& part = metrics.parts[k];
    Score(Select(accuracy, point_faces, truth.face_labels, part.labels),
          Select(completeness, samples.faces, truth.face_labels, part.labels),
          options.thresholds_mm, &part);
  }
  progress.Finish();
  metrics.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  return metrics;
}

double GroundPixelMm(const Reconstruction& truth,
                     const Eigen::Vector3d& specimen_centre) {
  Require(!truth.images().empty(),
          "ground pixel: the reconstruction has no images");
  double sum = 0.0;
  for (const auto& [id, image] : truth.images()) {
    const Camera& camera = truth.camera(image.camera_id);
    const double distance = (image.ProjectionCentre() - specimen_centre).norm();
    sum += distance / camera.MeanFocalLength();
  }
  return sum / truth.images().size();
}

Eigen::Vector3d BoundingBoxCentre(const TriangleMesh& mesh) {
  Require(!mesh.vertices.empty(), "bounding box: the mesh has no vertices");
  Eigen::Vector3f lo = mesh.vertices[0], hi = lo;
  for (const Eigen::Vector3f& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return (0.5f * (lo + hi)).cast<double>();
}

}  // namespace ento3d
