#include "bench/mesh_quality_truth.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>

#include <opencv2/core.hpp>

#include "core/error.h"
#include "core/image_io.h"
#include "core/mesh_topology.h"
#include "core/ply_io.h"
#include "synth/cloud_metrics.h"
#include "synth/mesh_distance.h"
#include "synth/mesh_metrics.h"
#include "synth/render_bvh.h"
#include "synth/surface_sampling.h"
#include "synth/truth_io.h"

namespace fs = std::filesystem;

namespace ento3d::bench {
namespace {

constexpr int kWing = static_cast<int>(SpecimenPart::kWing);

// A direction off every axis, so grid rays do not run along mesh edges.
const Eigen::Vector3f kRayDirection =
    Eigen::Vector3f(0.000123f, 0.000217f, 1.0f).normalized();

// The faces with (or without) the wing label.
TriangleMesh WingFaces(const TriangleMesh& mesh, bool wings) {
  TriangleMesh out;
  out.vertices = mesh.vertices;
  for (size_t f = 0; f < mesh.faces.size(); ++f)
    if ((mesh.face_labels[f] == kWing) == wings)
      out.faces.push_back(mesh.faces[f]);
  return out;
}

Eigen::Vector3f UnnormalisedNormal(const TriangleMesh& mesh, int face) {
  const Eigen::Vector3i& f = mesh.faces[face];
  return (mesh.vertices[f[1]] - mesh.vertices[f[0]])
      .cross(mesh.vertices[f[2]] - mesh.vertices[f[0]]);
}

// All crossings of the ray origin + t * kRayDirection (t > 0) with the
// closed parts: t and +1 (leaving a primitive) or -1 (entering one).
void Crossings(const RayBvh& bvh, const TriangleMesh& closed,
               const Eigen::Vector3f& origin,
               std::vector<std::pair<float, int>>* crossings) {
  crossings->clear();
  float t = 0.0f;
  RayHit hit;
  while (bvh.Intersect(origin, kRayDirection, t, 1e9f, &hit)) {
    const float side =
        UnnormalisedNormal(closed, hit.triangle).dot(kRayDirection);
    crossings->emplace_back(hit.t, side > 0 ? 1 : -1);
    t = hit.t + 1e-6f;
  }
}

// How many closed primitives contain `point` (its winding number).
int Winding(const RayBvh& bvh, const TriangleMesh& closed,
            const Eigen::Vector3f& point) {
  std::vector<std::pair<float, int>> crossings;
  Crossings(bvh, closed, point, &crossings);
  int winding = 0;
  for (const auto& c : crossings) winding += c.second;
  return winding;
}

// Volume of the union of the closed parts: along each ray of a grid over
// the bounding box, the length where the winding number is positive.
void UnionVolume(const RayBvh& bvh, const TriangleMesh& closed, double step,
                 TruthSurface* truth) {
  Eigen::AlignedBox3f box;
  for (const Eigen::Vector3i& f : closed.faces)
    for (int k = 0; k < 3; ++k) box.extend(closed.vertices[f[k]]);
  const int nx = static_cast<int>(std::ceil(box.sizes().x() / step));
  const int ny = static_cast<int>(std::ceil(box.sizes().y() / step));
  const float z0 = box.min().z() - 1.0f;
  double volume = 0.0;
  size_t rays = 0, dropped = 0;
#pragma omp parallel reduction(+ : volume, rays, dropped)
  {
    std::vector<std::pair<float, int>> crossings;
#pragma omp for schedule(dynamic, 8)
    for (int i = 0; i < nx; ++i) {
      for (int j = 0; j < ny; ++j) {
        const Eigen::Vector3f origin(box.min().x() + (i + 0.5) * step,
                                     box.min().y() + (j + 0.5) * step, z0);
        Crossings(bvh, closed, origin, &crossings);
        ++rays;
        int winding = 0, total = 0;
        for (const auto& c : crossings) total += c.second;
        if (total != 0) {  // a hit on an edge was counted twice or missed
          ++dropped;
          continue;
        }
        double length = 0.0;
        for (size_t k = 0; k < crossings.size(); ++k) {
          // Entering (-1) raises the count of containing primitives.
          const int before = winding;
          winding -= crossings[k].second;
          if (before == 0 && winding > 0) length -= crossings[k].first;
          if (before > 0 && winding == 0) length += crossings[k].first;
        }
        volume += length * kRayDirection.z();  // the ray's z per unit t
      }
    }
  }
  const size_t kept = rays - dropped;
  truth->volume_mm3 =
      kept > 0 ? volume * step * step * double(rays) / double(kept) : 0.0;
  truth->volume_rays = rays;
  truth->volume_rays_dropped = dropped;
}

}  // namespace

const char* PartName(int label) {
  static const char* kNames[kNumParts] = {"background", "body", "legs",
                                          "antennae", "wings"};
  return label >= 0 && label < kNumParts ? kNames[label] : "?";
}

TruthSurface LoadTruthSurface(const fs::path& folder, double samples_per_mm2) {
  const auto start = std::chrono::steady_clock::now();
  TruthSurface truth;
  const fs::path mesh_path = folder / "truth" / "mesh.ply";
  truth.mesh = ReadPlyMesh(mesh_path);
  Require(truth.mesh.face_labels.size() == truth.mesh.faces.size(),
          mesh_path.string(),
          ": has no face labels (write it with ento3d synth)");
  truth.poses = ReadPosesJson(folder / "truth" / "poses.json");
  truth.ground_pixel_mm =
      GroundPixelMm(truth.poses, BoundingBoxCentre(truth.mesh));
  truth.raw_area_mm2 = truth.mesh.SurfaceArea();

  // Wings are zero-thickness sheets in older truths (no volume, two sides
  // to see), closed thin plates in newer ones.
  const TriangleMesh wings = WingFaces(truth.mesh, true);
  const bool sheet_wings =
      !wings.faces.empty() && !AnalyzeTopology(wings, true).IsWatertight();
  const TriangleMesh closed =
      sheet_wings ? WingFaces(truth.mesh, false) : truth.mesh;
  truth.sheet_wings = sheet_wings;
  const RayBvh bvh(closed);
  truth.sum_of_primitive_volumes_mm3 = SignedVolume(closed);
  UnionVolume(bvh, closed, 0.02, &truth);

  SurfaceSamplingOptions sampling;
  sampling.samples_per_mm2 = samples_per_mm2;
  const SurfaceSamples all = SampleSurface(truth.mesh, sampling);
  truth.samples_per_mm2 = all.samples_per_mm2;
  const int64_t n = static_cast<int64_t>(all.points.size());
  std::vector<char> exterior(n, 0);
#pragma omp parallel for schedule(dynamic, 1024)
  for (int64_t i = 0; i < n; ++i) {
    const int face = all.faces[i];
    const Eigen::Vector3f normal = FaceNormal(truth.mesh, face);
    // Just outside its own primitive; inside another one means hidden.
    const Eigen::Vector3f probe =
        sheet_wings && truth.mesh.face_labels[face] == kWing
            ? all.points[i]
            : all.points[i] + 1e-4f * normal;
    exterior[i] = Winding(bvh, closed, probe) <= 0;
  }
  std::array<size_t, kNumParts> counts{};
  for (int64_t i = 0; i < n; ++i) {
    if (!exterior[i]) continue;
    const int face = all.faces[i];
    const int label =
        std::clamp(truth.mesh.face_labels[face], 0, kNumParts - 1);
    truth.samples.push_back(all.points[i]);
    truth.sample_normals.push_back(FaceNormal(truth.mesh, face));
    truth.sample_labels.push_back(label);
    ++counts[label];
  }
  for (int label = 0; label < kNumParts; ++label) {
    const double sides = sheet_wings && label == kWing ? 2.0 : 1.0;
    truth.part_area_mm2[label] = sides * counts[label] / all.samples_per_mm2;
    truth.area_mm2 += truth.part_area_mm2[label];
  }
  truth.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  return truth;
}

MeshScores ScoreMesh(const TriangleMesh& mesh, const TruthSurface& truth,
                     double tau_mm) {
  MeshScores s;
  s.tau_mm = tau_mm;
  const MeshTopology topology = AnalyzeTopology(mesh);
  s.watertight = topology.IsWatertight();
  s.components = topology.components;
  s.welded_non_manifold_edges = AnalyzeTopology(mesh, true).non_manifold_edges;
  s.area_mm2 = mesh.SurfaceArea();
  s.volume_mm3 = SignedVolume(mesh);

  // Truth -> mesh: completeness, per part from the samples' labels.
  const TriangleBvh mesh_bvh(mesh);
  std::vector<float> to_mesh;
  ClosestDistances(mesh_bvh, truth.samples, &to_mesh, nullptr);
  // Mesh -> truth: accuracy, attributed to the nearest true face's part.
  SurfaceSamplingOptions sampling;
  sampling.samples_per_mm2 = truth.samples_per_mm2;
  sampling.seed = 7;
  const SurfaceSamples mine = SampleSurface(mesh, sampling);
  const TriangleBvh truth_bvh(truth.mesh);
  std::vector<float> to_truth;
  std::vector<int32_t> nearest;
  ClosestDistances(truth_bvh, mine.points, &to_truth, &nearest);

  double sum = 0.0, max_completeness = 0.0;
  std::array<size_t, kNumParts> hit{}, total{}, inverted{};
  std::array<double, kNumParts> offset_sum{}, offset_all{};
  for (size_t i = 0; i < to_mesh.size(); ++i) {
    sum += to_mesh[i];
    max_completeness = std::max<double>(max_completeness, to_mesh[i]);
    const int label = truth.sample_labels[i];
    ++total[label];
    if (to_mesh[i] <= tau_mm) ++hit[label];
  }
  s.completeness_mean_mm = to_mesh.empty() ? 0.0 : sum / to_mesh.size();
  for (int label = 0; label < kNumParts; ++label) {
    s.parts[label].truth_samples = total[label];
    s.parts[label].completeness =
        total[label] ? double(hit[label]) / total[label] : 0.0;
  }

  sum = 0.0;
  double max_accuracy = 0.0, cos_sum = 0.0;
  hit = {};
  total = {};
  for (size_t i = 0; i < to_truth.size(); ++i) {
    sum += to_truth[i];
    max_accuracy = std::max<double>(max_accuracy, to_truth[i]);
    const int label =
        std::clamp(truth.mesh.face_labels[nearest[i]], 0, kNumParts - 1);
    ++total[label];
    const double cos =
        FaceNormal(mesh, mine.faces[i]).dot(FaceNormal(truth.mesh, nearest[i]));
    // Signed distance from the nearest true face's plane.
    const Eigen::Vector3f& corner =
        truth.mesh.vertices[truth.mesh.faces[nearest[i]][0]];
    const double offset =
        (mine.points[i] - corner).dot(FaceNormal(truth.mesh, nearest[i]));
    offset_all[label] += offset;
    if (to_truth[i] <= tau_mm) {
      ++hit[label];
      if (cos < 0.0) ++inverted[label];
      offset_sum[label] += offset;
    }
    cos_sum += std::abs(cos);
  }
  const size_t m = to_truth.size();
  s.accuracy_mean_mm = m ? sum / m : 0.0;
  s.normal_consistency = m ? cos_sum / m : 0.0;
  if (m) {
    std::vector<float> sorted = to_truth;
    std::nth_element(sorted.begin(), sorted.begin() + m * 95 / 100,
                     sorted.end());
    s.accuracy_p95_mm = sorted[m * 95 / 100];
  }
  for (int label = 0; label < kNumParts; ++label) {
    PartScores& part = s.parts[label];
    part.mesh_samples = total[label];
    part.precision = total[label] ? double(hit[label]) / total[label] : 0.0;
    part.inside_out = hit[label] ? double(inverted[label]) / hit[label] : 0.0;
    part.offset_mm = hit[label] ? offset_sum[label] / hit[label] : 0.0;
    part.offset_volume_mm3 = offset_all[label] / mine.samples_per_mm2;
    const double area = double(total[label]) / mine.samples_per_mm2;
    part.area_ratio = truth.part_area_mm2[label] > 0
                          ? area / truth.part_area_mm2[label]
                          : 0.0;
  }
  s.chamfer_mm = 0.5 * (s.accuracy_mean_mm + s.completeness_mean_mm);
  s.hausdorff_mm = std::max(max_accuracy, max_completeness);

  MeshMetricsOptions options;
  options.thresholds_mm = {tau_mm};
  options.sampling.samples_per_mm2 = truth.samples_per_mm2;
  const MeshMetrics official = EvaluateMesh(mesh, truth.mesh, options);
  s.synth_chamfer_mm = official.chamfer_mm;
  s.synth_hausdorff_mm = official.hausdorff_mm;
  s.synth_normal_consistency = official.normal_consistency;
  return s;
}

namespace {

// The normal of the true depth map at pixel (x, y) in camera coordinates,
// from the points of its row and column neighbours (central differences
// where both exist), facing the camera; zero without neighbours (the
// clean-up drops those, as it drops densify's).
Eigen::Vector3d DepthNormal(const Camera& camera, const cv::Mat& depth, int x,
                            int y) {
  auto point = [&](int u, int v, Eigen::Vector3d* p) {
    if (u < 0 || v < 0 || u >= depth.cols || v >= depth.rows) return false;
    const float d = depth.at<float>(v, u);
    if (!(d > 0.0f)) return false;
    *p = camera.RayFromPixel({u + 0.5, v + 0.5}) * d;
    return true;
  };
  auto difference = [&](int dx, int dy, Eigen::Vector3d* out) {
    Eigen::Vector3d a, b, c;
    const bool centre = point(x, y, &c);
    const bool after = point(x + dx, y + dy, &a);
    const bool before = point(x - dx, y - dy, &b);
    if (after && before)
      *out = a - b;
    else if (after && centre)
      *out = a - c;
    else if (before && centre)
      *out = c - b;
    else
      return false;
    return true;
  };
  Eigen::Vector3d row, column, centre;
  if (!point(x, y, &centre) || !difference(1, 0, &row) ||
      !difference(0, 1, &column))
    return Eigen::Vector3d::Zero();
  Eigen::Vector3d n = row.cross(column);
  if (!(n.norm() > 0.0)) return Eigen::Vector3d::Zero();
  n.normalize();
  return n.dot(centre) > 0.0 ? -n : n;
}

}  // namespace

PointCloud CloudFromTrueDepth(const fs::path& folder, const TruthSurface& truth,
                              size_t max_points, double noise_mm,
                              unsigned seed) {
  // First pass: count the valid pixels to set the keep probability.
  struct View {
    const Image* image;
    cv::Mat depth;
  };
  std::vector<View> views;
  size_t valid = 0;
  for (const auto& [id, image] : truth.poses.images()) {
    const fs::path stem = fs::path(image.name).stem();
    View view{&image, ReadFloatMap(folder / "truth" / "depth" /
                                   (stem.string() + ".pfm"))};
    valid += cv::countNonZero(cv::Mat(view.depth > 0.0f));
    views.push_back(std::move(view));
  }
  Require(valid > 0, (folder / "truth" / "depth").string(),
          ": no pixel has a depth");
  const double keep = std::min(1.0, double(max_points) / double(valid));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 1.0);
  PointCloud cloud;
  for (const View& view : views) {
    const Camera& camera = truth.poses.camera(view.image->camera_id);
    const Rigid3 world_from_cam = view.image->cam_from_world.Inverse();
    const fs::path colour_path =
        folder / "truth" / "images" / fs::path(view.image->name).filename();
    std::error_code ec;
    const cv::Mat colour = fs::exists(colour_path, ec)
                               ? ReadImage(colour_path, ImageReadMode::kColor)
                               : cv::Mat();
    for (int y = 0; y < view.depth.rows; ++y) {
      for (int x = 0; x < view.depth.cols; ++x) {
        const float depth = view.depth.at<float>(y, x);
        if (!(depth > 0.0f) || uniform(rng) >= keep) continue;
        const Eigen::Vector3d ray = camera.RayFromPixel({x + 0.5, y + 0.5});
        const double d = depth + noise_mm * noise(rng) / ray.norm();
        cloud.points.push_back((world_from_cam * (ray * d)).cast<float>());
        // As densify gives them: across the depth map, facing the camera
        // (the mesh step tells a wing's two sides by them).
        cloud.normals.push_back(
            (world_from_cam.rotation * DepthNormal(camera, view.depth, x, y))
                .cast<float>());
        if (!colour.empty()) {
          const cv::Vec3b bgr = colour.at<cv::Vec3b>(y, x);
          cloud.colors.emplace_back(bgr[2], bgr[1], bgr[0]);
        }
      }
    }
  }
  if (cloud.colors.size() != cloud.points.size()) cloud.colors.clear();
  return cloud;
}

}  // namespace ento3d::bench
