#include "sfm/image_queue_sfm.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <set>

#include <ceres/ceres.h>
#include <ceres/product_manifold.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "core/error.h"
#include "core/logging.h"
#include "sfm/bundle_costs.h"
#include "sfm/feature_tracks.h"
#include "sfm/solver_setup.h"

namespace ento3d {
namespace {

constexpr double kDegree = M_PI / 180.0;
// Parts smaller than this are only adjusted locally until they end.
constexpr int kMinImagesForGlobal = 8;

// Angle between the rays from two centres to a point.
double RayAngle(const Eigen::Vector3d& c1, const Eigen::Vector3d& c2,
                const Eigen::Vector3d& x) {
  const Eigen::Vector3d a = (x - c1).normalized(), b = (x - c2).normalized();
  return std::acos(std::clamp(a.dot(b), -1.0, 1.0));
}

// Linear (DLT) triangulation from normalised coordinates of two poses.
Eigen::Vector3d TriangulateTwo(const Rigid3& p1, const Eigen::Vector2d& u1,
                               const Rigid3& p2, const Eigen::Vector2d& u2) {
  const Eigen::Matrix<double, 3, 4> m1 = p1.ToMatrix(), m2 = p2.ToMatrix();
  Eigen::Matrix4d a;
  a.row(0) = u1.x() * m1.row(2) - m1.row(0);
  a.row(1) = u1.y() * m1.row(2) - m1.row(1);
  a.row(2) = u2.x() * m2.row(2) - m2.row(0);
  a.row(3) = u2.y() * m2.row(2) - m2.row(1);
  const Eigen::Vector4d h =
      Eigen::JacobiSVD<Eigen::Matrix4d>(a, Eigen::ComputeFullV)
          .matrixV()
          .col(3);
  return h.head<3>() / h[3];
}

// A pose as one parameter block: quaternion (x, y, z, w, Eigen's storage
// order) then translation. One block per image, rather than a quaternion
// and a translation apart, halves the blocks the Schur elimination pairs up
// per point and lets Ceres use its specialised 2x3x6 kernels.
struct PoseBlock {
  double v[7];
  double* q() { return v; }
  const double* q() const { return v; }
  double* t() { return v + 4; }
  const double* t() const { return v + 4; }
};
using PoseManifold = ceres::ProductManifold<ceres::EigenQuaternionManifold,
                                            ceres::EuclideanManifold<3>>;

// The state of one part under construction.
class PartBuilder {
 public:
  PartBuilder(const Camera& camera, const std::vector<SfmView>& views,
              const std::vector<std::vector<Eigen::Vector2d>>& normalised,
              const FeatureTracks& tracks,
              const std::map<std::pair<int, int>, const SfmPairMatches*>& pairs,
              const ImageQueueSfmOptions& options)
      : camera_(camera),
        views_(views),
        normalised_(normalised),
        tracks_(tracks),
        pairs_(pairs),
        options_(options),
        points_(tracks.tracks.size()),
        has_point_(tracks.tracks.size(), false) {}

  // Tries initial pairs (start, b) for available b > start; true when one
  // worked.
  bool Initialise(int start, const std::vector<bool>& available) {
    int best_other = -1;
    long best_count = 0;
    Rigid3 best_pose;
    int partners = 0;
    for (auto it = pairs_.lower_bound({start, 0});
         it != pairs_.end() && it->first.first == start &&
         partners < options_.init_max_partners;
         ++it) {
      const int d = it->first.second - start;
      if (!available[start + d]) continue;
      ++partners;
      const auto& matches = it->second->matches;
      if (static_cast<int>(matches.size()) < options_.min_common_points)
        continue;
      std::vector<cv::Point2d> a, b;
      for (const auto& [i, j] : matches) {
        a.emplace_back(normalised_[start][i].x(), normalised_[start][i].y());
        b.emplace_back(normalised_[start + d][j].x(),
                       normalised_[start + d][j].y());
      }
      cv::Mat mask;
      const double threshold = options_.init_max_error_px / Focal();
      cv::Mat e = cv::findEssentialMat(a, b, 1.0, cv::Point2d(0, 0), cv::RANSAC,
                                       0.999, threshold, mask);
      if (e.rows != 3 || e.cols != 3) {
        if (e.rows < 3) continue;
        e = e.rowRange(0, 3);
      }
      cv::Mat r, t;
      const int good =
          cv::recoverPose(e, a, b, r, t, 1.0, cv::Point2d(0, 0), mask);
      if (good < options_.min_common_points) continue;
      Eigen::Matrix3d rotation;
      Eigen::Vector3d translation;
      cv::cv2eigen(r, rotation);
      cv::cv2eigen(t, translation);
      const Rigid3 pose(Eigen::Quaterniond(rotation), translation.normalized());
      // Median triangulation angle of the inliers.
      std::vector<double> angles;
      for (size_t k = 0; k < matches.size(); ++k) {
        if (!mask.at<uchar>(static_cast<int>(k))) continue;
        const Eigen::Vector3d x =
            TriangulateTwo(Rigid3(), normalised_[start][matches[k].first], pose,
                           normalised_[start + d][matches[k].second]);
        if (!x.allFinite()) continue;
        angles.push_back(RayAngle(Eigen::Vector3d::Zero(), pose.Centre(), x));
      }
      if (angles.empty()) continue;
      std::nth_element(angles.begin(), angles.begin() + angles.size() / 2,
                       angles.end());
      if (angles[angles.size() / 2] < options_.init_min_angle_deg * kDegree)
        continue;
      if (good > best_count) {
        best_count = good;
        best_other = start + d;
        best_pose = pose;
      }
    }
    if (best_other < 0) return false;
    LogDebug("sfm: initial pair ", views_[start].name, " ",
             views_[best_other].name, " with ", best_count, " points");
    poses_[start] = Rigid3();
    poses_[best_other] = best_pose;
    order_ = {start, best_other};
    TriangulateView(best_other);
    if (CountPoints() < options_.min_common_points) {
      poses_.clear();
      order_.clear();
      std::fill(has_point_.begin(), has_point_.end(), false);
      return false;
    }
    Adjust(order_, false, options_.local_iterations,
           options_.intermediate_function_tolerance);
    return true;
  }

  // PnP from the reconstructed points this view sees.
  bool Register(int view) {
    std::vector<cv::Point3d> object;
    std::vector<cv::Point2d> image;
    for (size_t p = 0; p < normalised_[view].size(); ++p) {
      const int track = tracks_.track_of[view][p];
      if (track < 0 || !has_point_[track]) continue;
      const Eigen::Vector3d& x = points_[track];
      object.emplace_back(x.x(), x.y(), x.z());
      image.emplace_back(normalised_[view][p].x(), normalised_[view][p].y());
    }
    if (static_cast<int>(object.size()) < options_.min_common_points) {
      LogDebug("sfm: ", views_[view].name, " sees ", object.size(),
               " reconstructed points, fewer than ",
               options_.min_common_points);
      return false;
    }
    cv::Mat rvec, tvec, inliers;
    const cv::Mat identity = cv::Mat::eye(3, 3, CV_64F);
    const bool ok = cv::solvePnPRansac(
        object, image, identity, cv::noArray(), rvec, tvec, false, 500,
        static_cast<float>(options_.registration_max_error_px / Focal()), 0.999,
        inliers, cv::SOLVEPNP_EPNP);
    if (!ok || inliers.rows < options_.min_common_points) {
      LogDebug("sfm: ", views_[view].name, ": PnP found ", inliers.rows,
               " inliers among ", object.size(), " points");
      return false;
    }
    cv::Mat r;
    cv::Rodrigues(rvec, r);
    Eigen::Matrix3d rotation;
    Eigen::Vector3d translation;
    cv::cv2eigen(r, rotation);
    cv::cv2eigen(tvec, translation);
    poses_[view] = Rigid3(Eigen::Quaterniond(rotation), translation);
    LogDebug("sfm: registered ", views_[view].name, " from ", inliers.rows,
             " of ", object.size(), " points");
    order_.push_back(view);
    TriangulateView(view);
    ++since_adjustment_;
    if (options_.global_growth_ratio > 0 &&
        NumRegistered() >= kMinImagesForGlobal &&
        NumRegistered() >=
            options_.global_growth_ratio * registered_at_last_global_) {
      // The model grew by the ratio: adjust all of it with the intrinsics
      // (as COLMAP's mapper does), before a bad starting focal length
      // bends the rest of the sequence.
      AdjustAll(1, options_.intermediate_function_tolerance);
      since_adjustment_ = 0;
    } else if (since_adjustment_ >= options_.queue_step) {
      const int m = std::min<int>(options_.queue_size, order_.size());
      std::vector<int> queue(order_.end() - m, order_.end());
      Adjust(queue, false, options_.local_iterations,
             options_.intermediate_function_tolerance);
      ++local_adjustments;
      since_adjustment_ = 0;
    }
    return true;
  }

  // `rounds` of a global adjustment followed by triangulating the points
  // that can be (again) with the refined poses and intrinsics.
  void AdjustAll(int rounds, double function_tolerance) {
    for (int round = 0; round < rounds; ++round) {
      Adjust(order_, true, options_.global_iterations, function_tolerance);
      ++global_adjustments;
      for (const int view : order_) TriangulateView(view);
    }
    registered_at_last_global_ = NumRegistered();
  }

  // Reconstructed points `view` sees.
  int VisiblePoints(int view) const {
    int count = 0;
    for (const int track : tracks_.track_of[view])
      count += track >= 0 && has_point_[track];
    return count;
  }

  int NumRegistered() const { return static_cast<int>(order_.size()); }
  bool IsRegistered(int view) const { return poses_.count(view) > 0; }

  Reconstruction ToReconstruction() const {
    Reconstruction reconstruction;
    Camera camera = camera_;
    camera.camera_id = 1;
    reconstruction.AddCamera(camera);
    for (const auto& [view, pose] : poses_) {
      Image image;
      image.image_id = static_cast<image_t>(view + 1);
      image.name = views_[view].name;
      image.camera_id = 1;
      image.cam_from_world = pose;
      for (const Eigen::Vector2d& xy : views_[view].keypoints)
        image.points2D.push_back({xy, kInvalidPoint3DId});
      reconstruction.AddImage(image);
    }
    for (size_t t = 0; t < tracks_.tracks.size(); ++t) {
      if (!has_point_[t]) continue;
      Point3D point;
      point.xyz = points_[t];
      Eigen::Vector3i colour = Eigen::Vector3i::Zero();
      for (const TrackObservation& o : tracks_.tracks[t]) {
        if (!IsUsed(t, o)) continue;
        point.track.push_back({static_cast<image_t>(o.view + 1),
                               static_cast<point2D_t>(o.point)});
        colour += views_[o.view].colors.empty()
                      ? Eigen::Vector3i(128, 128, 128)
                      : views_[o.view].colors[o.point].cast<int>();
      }
      if (point.track.size() < 2) continue;
      point.color =
          (colour / static_cast<int>(point.track.size())).cast<unsigned char>();
      reconstruction.AddPoint3D(point);
    }
    reconstruction.UpdateReprojectionErrors();
    return reconstruction;
  }

  int local_adjustments = 0;
  int global_adjustments = 0;
  long solver_iterations = 0;
  double solver_seconds = 0;

 private:
  double Focal() const { return camera_.MeanFocalLength(); }

  double PixelError(size_t track, const TrackObservation& o) const {
    const Eigen::Vector3d in_cam = poses_.at(o.view) * points_[track];
    Eigen::Vector2d xy;
    if (!camera_.Project(in_cam, &xy)) return HUGE_VAL;
    return (xy - views_[o.view].keypoints[o.point]).norm();
  }

  // An observation counts when its view is in the part and it reprojects
  // within the threshold.
  bool IsUsed(size_t track, const TrackObservation& o) const {
    return poses_.count(o.view) > 0 &&
           PixelError(track, o) <= options_.max_reprojection_px;
  }

  int UsedObservations(size_t track) const {
    int used = 0;
    for (const TrackObservation& o : tracks_.tracks[track])
      used += IsUsed(track, o);
    return used;
  }

  long CountPoints() const {
    return std::count(has_point_.begin(), has_point_.end(), true);
  }

  // Triangulates the tracks of `view` that have no point yet, from the
  // registered observation with the widest angle.
  void TriangulateView(int view) {
    const Rigid3& pose = poses_.at(view);
    const Eigen::Vector3d centre = pose.Centre();
    for (size_t p = 0; p < normalised_[view].size(); ++p) {
      const int track = tracks_.track_of[view][p];
      if (track < 0 || has_point_[track]) continue;
      double best_angle = 0;
      Eigen::Vector3d best_x = Eigen::Vector3d::Zero();
      for (const TrackObservation& o : tracks_.tracks[track]) {
        if (o.view == view || !IsRegistered(o.view)) continue;
        const Rigid3& other = poses_.at(o.view);
        const Eigen::Vector3d x = TriangulateTwo(
            pose, normalised_[view][p], other, normalised_[o.view][o.point]);
        if (!x.allFinite()) continue;
        if ((pose * x).z() <= 0 || (other * x).z() <= 0) continue;
        const double angle = RayAngle(centre, other.Centre(), x);
        if (angle > best_angle) {
          best_angle = angle;
          best_x = x;
        }
      }
      if (best_angle < options_.min_triangulation_angle_deg * kDegree) continue;
      points_[track] = best_x;
      has_point_[track] = UsedObservations(track) >= 2;
    }
  }

  double Weight(const TrackObservation& o) const {
    const auto& scales = views_[o.view].scales;
    return scales.empty() ? 1.0
                          : std::pow(std::max(1.0, scales[o.point]),
                                     -options_.scale_weight_exponent);
  }

  // Bundle adjustment of the poses in `variable` (the first pose of the
  // part stays fixed as the gauge) and of every point they see; other
  // registered views that see those points are held fixed.
  void Adjust(const std::vector<int>& variable, bool refine_camera,
              int iterations, double function_tolerance) {
    std::set<int> variable_views(variable.begin(), variable.end());
    std::map<int, PoseBlock> blocks;
    for (const auto& [view, pose] : poses_) {
      PoseBlock b;
      const Eigen::Quaterniond q = pose.rotation.normalized();
      b.q()[0] = q.x(), b.q()[1] = q.y(), b.q()[2] = q.z(), b.q()[3] = q.w();
      for (int k = 0; k < 3; ++k) b.t()[k] = pose.translation[k];
      blocks[view] = b;
    }
    std::vector<size_t> adjusted_tracks;
    for (const int view : variable) {
      for (const int track : tracks_.track_of[view])
        if (track >= 0 && has_point_[track]) adjusted_tracks.push_back(track);
    }
    std::sort(adjusted_tracks.begin(), adjusted_tracks.end());
    adjusted_tracks.erase(
        std::unique(adjusted_tracks.begin(), adjusted_tracks.end()),
        adjusted_tracks.end());
    Camera camera = camera_;
    ceres::Problem problem;
    for (const size_t track : adjusted_tracks) {
      for (const TrackObservation& o : tracks_.tracks[track]) {
        if (!IsUsed(track, o)) continue;
        PoseBlock& pose = blocks[o.view];
        VisitCameraModel(camera.model_id, [&](auto m) {
          using Model = decltype(m);
          using Cost = PoseReprojectionCost<Model>;
          problem.AddResidualBlock(
              new ceres::AutoDiffCostFunction<Cost, 2, 7, Model::kNumParams, 3>(
                  new Cost(views_[o.view].keypoints[o.point], Weight(o))),
              MakeLoss(options_.loss, options_.loss_scale_px), pose.v,
              camera.params.data(), points_[track].data());
        });
      }
    }
    if (problem.NumResidualBlocks() == 0) return;
    for (auto& [view, block] : blocks) {
      if (!problem.HasParameterBlock(block.v)) continue;
      if (!variable_views.count(view) || view == order_.front())
        problem.SetParameterBlockConstant(block.v);
      else
        problem.SetManifold(block.v, new PoseManifold);
    }
    HoldParameters(
        &problem, camera.params.data(), static_cast<int>(camera.params.size()),
        FixedCameraParams(camera, refine_camera && options_.refine_focal_length,
                          false,
                          refine_camera && options_.refine_extra_params));
    AdjustmentReport report;
    const long points_before = CountPoints();
    if (!SolveAndRecord(iterations, options_.num_threads, &problem, &report,
                        function_tolerance)) {
      LogWarning("bundle adjustment did not converge (", report.termination,
                 "); keeping its last values");
    }
    solver_iterations += report.iterations;
    solver_seconds += report.solve_seconds;
    std::string error;
    if (refine_camera && camera.Check(&error) && camera.MeanFocalLength() > 0 &&
        camera.params != camera_.params) {
      camera_ = camera;
      for (size_t v = 0; v < views_.size(); ++v)
        for (size_t p = 0; p < views_[v].keypoints.size(); ++p)
          normalised_[v][p] = camera_.CamFromImg(views_[v].keypoints[p]);
    }
    for (const int view : variable) {
      const PoseBlock& b = blocks[view];
      poses_[view] =
          Rigid3(Eigen::Quaterniond(b.q()[3], b.q()[0], b.q()[1], b.q()[2]),
                 Eigen::Vector3d(b.t()[0], b.t()[1], b.t()[2]));
    }
    // Points left with fewer than two usable observations are dropped (and
    // may be triangulated again later).
    for (const size_t track : adjusted_tracks)
      if (!points_[track].allFinite() || UsedObservations(track) < 2)
        has_point_[track] = false;
    LogDebug("sfm: adjusted ", variable.size(), " of ", order_.size(),
             " images, ", problem.NumResidualBlocks(), " residuals, ",
             report.iterations, " iterations in ", report.solve_seconds, " s (",
             report.termination, "); ", points_before, " -> ", CountPoints(),
             " points");
  }

  Camera camera_;
  const std::vector<SfmView>& views_;
  // Keypoints in normalised camera coordinates for the current intrinsics:
  // refreshed whenever an adjustment refines them, so that PnP and
  // triangulation do not keep working with the starting guess.
  std::vector<std::vector<Eigen::Vector2d>> normalised_;
  int registered_at_last_global_ = 0;
  const FeatureTracks& tracks_;
  const std::map<std::pair<int, int>, const SfmPairMatches*>& pairs_;
  const ImageQueueSfmOptions& options_;
  std::map<int, Rigid3> poses_;
  std::vector<int> order_;               // registration order
  std::vector<Eigen::Vector3d> points_;  // per track
  std::vector<bool> has_point_;
  int since_adjustment_ = 0;
};

}  // namespace

void DescribeOptions(OptionSet<ImageQueueSfmOptions>* set) {
  using O = ImageQueueSfmOptions;
  set->Add("queue", &O::queue_size, "m: images in the local adjustment's queue")
      .AtLeast(2);
  set->Add("step", &O::queue_step, "k: new images between local adjustments")
      .AtLeast(1);
  set->Add("min-common", &O::min_common_points,
           "Fewest reconstructed points to register an image")
      .AtLeast(6);
  set->Add("init-max-partners", &O::init_max_partners,
           "Next images tried as the initial pair's partner")
      .AtLeast(1);
  set->Add("init-min-angle-deg", &O::init_min_angle_deg,
           "Median triangulation angle the initial pair needs, degrees")
      .AtLeast(0);
  set->Add("init-max-error-px", &O::init_max_error_px,
           "RANSAC threshold of the initial pair's essential matrix, pixels")
      .Above(0);
  set->Add("max-error", &O::max_reprojection_px,
           "Observations reprojecting farther are not used, pixels")
      .Above(0);
  set->Add("pnp-error", &O::registration_max_error_px,
           "RANSAC threshold of each new image's PnP, pixels")
      .Above(0);
  set->Add("min-triangulation-angle-deg", &O::min_triangulation_angle_deg,
           "Points seen under a smaller angle are not triangulated, degrees")
      .AtLeast(0);
  set->Add("candidates-per-round", &O::candidates_per_round,
           "Candidate images tried in a round before the part ends")
      .AtLeast(1);
  set->Add("refine-focal-length", &O::refine_focal_length,
           "Refine the focal length in the global adjustment");
  set->Add("refine-extra-params", &O::refine_extra_params,
           "Refine the distortion in the global adjustment");
  set->Add("scale-weight-exponent", &O::scale_weight_exponent,
           "Residuals are weighted by their feature's scale to the power "
           "-this (0: all the same)")
      .Range(0, 2);
  set->Add("loss", &O::loss,
           "Robust loss of the adjustments: cauchy, huber or none");
  set->Add("loss-scale-px", &O::loss_scale_px,
           "Scale of the robust loss, pixels")
      .Above(0);
  set->Add("global-growth-ratio", &O::global_growth_ratio,
           "A global adjustment runs whenever the part has grown by this "
           "factor (0: only at the end; else > 1)")
      .AtLeast(0)
      .AtMost(100);
  set->Add("final-rounds", &O::final_rounds,
           "Rounds of global adjustment and triangulation that end a part")
      .Range(1, 10);
  set->Add("intermediate-function-tolerance",
           &O::intermediate_function_tolerance,
           "Local and growing global adjustments stop below this relative "
           "cost change")
      .Above(0)
      .Below(1);
  set->Add("final-function-tolerance", &O::final_function_tolerance,
           "The final adjustments stop below this relative cost change")
      .Above(0)
      .Below(1);
  set->Add("local-iterations", &O::local_iterations,
           "Solver iterations of a local adjustment")
      .AtLeast(1);
  set->Add("global-iterations", &O::global_iterations,
           "Solver iterations of a global adjustment")
      .AtLeast(1);
  set->Add("threads", &O::num_threads, "Ceres threads").AtLeast(1);
  set->Add("min-part-images", &O::min_part_images,
           "Parts with fewer registered images are dropped")
      .AtLeast(2);
}

bool ImageQueueSfmOptions::Check(std::string* error) const {
  if (!CheckDeclaredRanges(*this, error)) return false;
  if (queue_step > queue_size) {
    *error = StrCat("step = ", queue_step, ", queue = ", queue_size,
                    ": the step must be <= the queue");
    return false;
  }
  if (!IsKnownLoss(loss)) {
    *error = StrCat("loss = ", loss, ": use cauchy, huber or none");
    return false;
  }
  if (global_growth_ratio != 0 && !(global_growth_ratio > 1)) {
    *error = StrCat("global-growth-ratio = ", global_growth_ratio,
                    ": must be 0 (off) or > 1");
    return false;
  }
  return true;
}

ImageQueueSfmSummary RunImageQueueSfm(const Camera& camera,
                                      const std::vector<SfmView>& views,
                                      const std::vector<SfmPairMatches>& pairs,
                                      const ImageQueueSfmOptions& options) {
  const auto start_time = std::chrono::steady_clock::now();
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  camera.CheckOrThrow("sfm camera");
  const int num_views = static_cast<int>(views.size());
  Require(num_views >= 2, "structure from motion needs at least 2 images, got ",
          num_views);
  std::vector<int> points_per_view;
  std::vector<std::vector<Eigen::Vector2d>> normalised(num_views);
  for (int v = 0; v < num_views; ++v) {
    const SfmView& view = views[v];
    Require(view.scales.empty() || view.scales.size() == view.keypoints.size(),
            "view ", view.name, ": ", view.scales.size(), " scales for ",
            view.keypoints.size(), " points");
    Require(view.colors.empty() || view.colors.size() == view.keypoints.size(),
            "view ", view.name, ": ", view.colors.size(), " colours for ",
            view.keypoints.size(), " points");
    points_per_view.push_back(static_cast<int>(view.keypoints.size()));
    for (const Eigen::Vector2d& xy : view.keypoints)
      normalised[v].push_back(camera.CamFromImg(xy));
  }
  std::vector<TrackMatches> track_pairs;
  std::map<std::pair<int, int>, const SfmPairMatches*> pair_index;
  for (const SfmPairMatches& pair : pairs) {
    Require(pair.a >= 0 && pair.a < pair.b && pair.b < num_views,
            "matches between views ", pair.a, " and ", pair.b,
            ": need 0 <= a < b < ", num_views);
    track_pairs.push_back({pair.a, pair.b, &pair.matches});
    pair_index[{pair.a, pair.b}] = &pair;
  }
  const FeatureTracks tracks = BuildFeatureTracks(points_per_view, track_pairs);

  ImageQueueSfmSummary summary;
  summary.tracks = static_cast<long>(tracks.tracks.size());
  summary.refused_track_matches = tracks.refused_matches;
  LogDebug("sfm: ", tracks.tracks.size(), " tracks; ", tracks.refused_matches,
           " matches refused that would join two points of an image");
  // available[v]: not in a part yet and not failed as a start.
  std::vector<bool> available(num_views, true);
  std::vector<bool> in_part(num_views, false);
  for (int start = 0; start < num_views - 1; ++start) {
    if (!available[start]) continue;
    PartBuilder part(camera, views, normalised, tracks, pair_index, options);
    if (!part.Initialise(start, available)) continue;
    while (true) {
      std::vector<std::pair<int, int>> candidates;  // (-visible, view)
      for (int view = start + 1; view < num_views; ++view) {
        if (!available[view] || part.IsRegistered(view)) continue;
        const int visible = part.VisiblePoints(view);
        if (visible >= options.min_common_points)
          candidates.emplace_back(-visible, view);
      }
      std::sort(candidates.begin(), candidates.end());
      if (static_cast<int>(candidates.size()) > options.candidates_per_round)
        candidates.resize(options.candidates_per_round);
      bool registered = false;
      for (const auto& [unused, view] : candidates)
        if ((registered = part.Register(view))) break;
      if (!registered) break;
    }
    part.AdjustAll(options.final_rounds, options.final_function_tolerance);
    // Images that failed may register against the adjusted structure.
    bool added = false;
    for (int view = start + 1; view < num_views; ++view)
      if (available[view] && !part.IsRegistered(view) &&
          part.VisiblePoints(view) >= options.min_common_points &&
          part.Register(view))
        added = true;
    if (added)
      part.AdjustAll(options.final_rounds, options.final_function_tolerance);
    summary.local_adjustments += part.local_adjustments;
    summary.global_adjustments += part.global_adjustments;
    summary.solver_iterations += part.solver_iterations;
    summary.adjustment_seconds += part.solver_seconds;
    if (part.NumRegistered() < options.min_part_images) continue;
    SfmPart result;
    result.name = std::to_string(summary.parts.size());
    result.reconstruction = part.ToReconstruction();
    const auto& images = result.reconstruction.images();
    result.first_image = images.begin()->second.name;
    result.last_image = images.rbegin()->second.name;
    for (const auto& [id, image] : images) {
      in_part[id - 1] = true;
      available[id - 1] = false;
    }
    LogInfo("sfm part ", result.name, ": ", images.size(), " images (",
            result.first_image, " .. ", result.last_image, "), ",
            result.reconstruction.points3D().size(), " points");
    std::string members;
    for (const auto& [id, image] : images) members += " " + image.name;
    LogDebug("sfm part ", result.name, ":", members);
    summary.parts.push_back(std::move(result));
  }
  for (int v = 0; v < num_views; ++v)
    if (!in_part[v]) summary.unregistered.push_back(views[v].name);
  summary.seconds = std::chrono::duration<double>(
                        std::chrono::steady_clock::now() - start_time)
                        .count();
  return summary;
}

}  // namespace ento3d
