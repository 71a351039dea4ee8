#include "sfm/sequence_sfm.h"

#include <chrono>
#include <cmath>
#include <exception>
#include <functional>
#include <map>
#include <numeric>
#include <set>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/image_io.h"
#include "core/logging.h"
#include "core/progress.h"

namespace ento3d {
namespace {

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since)
      .count();
}

size_t PixelHash(const cv::Mat& image) {
  size_t hash = std::hash<int>()(image.rows * 31 + image.cols);
  for (int r = 0; r < image.rows; ++r) {
    const std::string_view row(reinterpret_cast<const char*>(image.ptr(r)),
                               image.cols * image.elemSize());
    hash ^= std::hash<std::string_view>()(row) + 0x9e3779b9 + (hash << 6) +
            (hash >> 2);
  }
  return hash;
}

// Features of gray[k] for each k of `which`. VLFeat's SIFT runs on one
// thread (OpenCV's detectors use all), so its images are detected in
// parallel; the first error, in image order, is rethrown.
std::vector<ImageFeatures> DetectEach(const std::vector<cv::Mat>& gray,
                                      const std::vector<int>& which,
                                      const FeatureOptions& options) {
  std::vector<ImageFeatures> features(which.size());
  Progress progress("sfm features", static_cast<long>(which.size()));
  const bool parallel = options.detector == FeatureDetector::kVlfeatSift;
  std::vector<std::exception_ptr> errors(which.size());
#pragma omp parallel for schedule(dynamic) if (parallel)
  for (size_t i = 0; i < which.size(); ++i) {
    try {
      features[i] = DetectFeatures(gray[which[i]], options);
    } catch (...) {
      errors[i] = std::current_exception();
    }
    progress.Advance();
  }
  for (const std::exception_ptr& error : errors)
    if (error) std::rethrow_exception(error);
  return features;
}

// Rotation from a's camera frame to b's of a verified pair, from its
// essential matrix (estimated here from the normalised inliers when the
// pair was verified by a fundamental matrix).
Eigen::Matrix3d RotationOfPair(const std::vector<Eigen::Vector2d>& a,
                               const std::vector<Eigen::Vector2d>& b,
                               const VerifiedPair& pair, bool essential,
                               double threshold) {
  std::vector<cv::Point2d> pa, pb;
  for (const auto& [i, j] : pair.inliers) {
    pa.emplace_back(a[i].x(), a[i].y());
    pb.emplace_back(b[j].x(), b[j].y());
  }
  cv::Mat e;
  if (essential) {
    cv::eigen2cv(pair.model, e);
  } else {
    e = cv::findEssentialMat(pa, pb, 1.0, cv::Point2d(0, 0), cv::RANSAC, 0.999,
                             threshold);
    if (e.rows < 3) return Eigen::Matrix3d::Identity();
    e = e.rowRange(0, 3);
  }
  cv::Mat r, t;
  cv::recoverPose(e, pa, pb, r, t);
  Eigen::Matrix3d rotation;
  cv::cv2eigen(r, rotation);
  return rotation;
}

}  // namespace

void DescribeOptions(OptionSet<SequenceSfmOptions>* set) {
  using O = SequenceSfmOptions;
  set->Include("", &O::features);
  set->Include("match", &O::matching);
  set->Add("klt", &O::track_consecutive,
           "Match consecutive images by KLT tracking (video-like sequences "
           "with small motion)");
  set->Include("klt", &O::klt);
  set->Add("blocks", &O::block_match_consecutive,
           "Match consecutive images by block matching (SAD of zero-mean "
           "blocks around the keypoints, short baselines) instead of "
           "descriptors; not with --klt");
  set->Include("blocks", &O::blocks);
  set->Include("verify", &O::verify);
  set->Include("", &O::sfm);
  set->Add("key-images", &O::select_key_images,
           "Select key images first (dense sequences)");
  set->Include("key", &O::key_images);
  set->Include("pcp", &O::pcp);
  set->Include("", &O::pairs);
  set->Add("check-pair-loops", &O::check_pair_loops,
           "Drop verified pairs whose relative rotation no loop of pairs "
           "confirms");
  set->Include("pair-loops", &O::pair_loops);
  set->Add("reconnect-partners", &O::reconnect_partners,
           "When the sequence breaks into parts, match each image with this "
           "many best partners and build the parts again (0: off)")
      .AtLeast(0);
  set->Add("focal-guess-factor", &O::focal_guess_factor,
           "Focal length guess without a camera, times the larger image "
           "side (ratio)")
      .Above(0.1)
      .Below(10);
}

bool SequenceSfmOptions::Check(std::string* error) const {
  if (!CheckDeclaredRanges(*this, error)) return false;
  // What the declared ranges cannot say (odd sizes, the loss's name, ...).
  if (!features.Check(error) || !matching.Check(error) || !klt.Check(error) ||
      !verify.Check(error) || !sfm.Check(error) || !key_images.Check(error) ||
      !pcp.Check(error) || !blocks.Check(error) || !pairs.Check(error) ||
      !pair_loops.Check(error))
    return false;
  if (track_consecutive && block_match_consecutive) {
    *error =
        "klt = true, blocks = true: consecutive images are matched by "
        "tracking or by blocks, not both";
    return false;
  }
  return true;
}

SequenceSfmSummary RunSequenceSfm(
    const std::vector<std::filesystem::path>& images,
    const std::filesystem::path& image_root, const Camera* camera,
    const SequenceSfmOptions& options) {
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  Require(images.size() >= 2, "structure from motion needs at least 2 images, ",
          "got ", images.size(), "; put the sequence's photos in one folder");
  SequenceSfmSummary summary;

  // Load, check sizes, drop exact duplicates.
  std::vector<cv::Mat> colour, gray;
  std::vector<std::string> names;
  std::map<size_t, std::string> seen;
  for (const std::filesystem::path& path : images) {
    cv::Mat image = ReadImage(path, ImageReadMode::kColor);
    const std::string name =
        path.lexically_relative(image_root).generic_string();
    if (!colour.empty() && image.size() != colour.front().size()) {
      throw Error(StrCat("images of different sizes: ", names.front(), " is ",
                         colour.front().cols, "x", colour.front().rows, ", ",
                         name, " is ", image.cols, "x", image.rows,
                         "; one sequence needs one camera and one size "
                         "(split the folder or resize the images)"));
    }
    const size_t hash = PixelHash(image);
    auto [it, inserted] = seen.emplace(hash, name);
    if (!inserted) {
      LogWarning("skipping ", name, ": identical to ", it->second);
      summary.duplicate_images.push_back(name);
      continue;
    }
    cv::Mat g;
    cv::cvtColor(image, g, cv::COLOR_BGR2GRAY);
    colour.push_back(image);
    gray.push_back(g);
    names.push_back(name);
  }
  Require(names.size() >= 2, "structure from motion needs at least 2 distinct ",
          "images; after dropping ", summary.duplicate_images.size(),
          " duplicates ", names.size(), " remain");

  std::vector<int> keys;
  // Every frame's features, when the key images are chosen from them.
  std::vector<ImageFeatures> frame_features;
  if (options.select_key_images) {
    auto clock = std::chrono::steady_clock::now();
    KeyImageSelection selection;
    if (options.key_images.method ==
        KeyImageMethod::kPrincipalComponentPoints) {
      std::vector<int> every(gray.size());
      std::iota(every.begin(), every.end(), 0);
      frame_features = DetectEach(gray, every, options.features);
      summary.feature_seconds = Seconds(clock);
      clock = std::chrono::steady_clock::now();
      selection = SelectKeyImagesByPcp(frame_features,
                                       std::hypot(gray[0].cols, gray[0].rows),
                                       options.key_images, options.pcp);
    } else {
      selection = SelectKeyImages(gray, options.key_images);
    }
    summary.key_image_seconds = Seconds(clock);
    keys = selection.keys;
    for (const int s : selection.skipped)
      summary.skipped_images.push_back(names[s]);
  } else {
    for (size_t i = 0; i < names.size(); ++i)
      keys.push_back(static_cast<int>(i));
  }
  for (const int k : keys) summary.key_images.push_back(names[k]);

  Camera start_camera;
  if (camera) {
    start_camera = *camera;
    Require<OptionError>(start_camera.width == colour[0].cols &&
                             start_camera.height == colour[0].rows,
                         "the given camera is ", start_camera.width, "x",
                         start_camera.height, " but the images are ",
                         colour[0].cols, "x", colour[0].rows);
  } else {
    const double focal =
        options.focal_guess_factor * std::max(colour[0].cols, colour[0].rows);
    start_camera = Camera::FromFocalLength(CameraModelId::kSimpleRadial, focal,
                                           colour[0].cols, colour[0].rows);
  }
  start_camera.camera_id = 1;
  start_camera.CheckOrThrow("sfm camera");

  // Features of the key images.
  auto clock = std::chrono::steady_clock::now();
  std::vector<ImageFeatures> features;
  std::vector<SfmView> views(keys.size());
  {
    if (frame_features.empty()) {
      features = DetectEach(gray, keys, options.features);
    } else {
      for (const int k : keys) features.push_back(std::move(frame_features[k]));
    }
    for (size_t i = 0; i < keys.size(); ++i) {
      SfmView& view = views[i];
      view.name = names[keys[i]];
      float smallest = HUGE_VALF;
      for (const cv::KeyPoint& kp : features[i].keypoints)
        smallest = std::min(smallest, kp.size);
      for (const cv::KeyPoint& kp : features[i].keypoints) {
        // OpenCV's pixel centres are at integers, COLMAP's at +0.5.
        view.keypoints.emplace_back(kp.pt.x + 0.5, kp.pt.y + 0.5);
        view.scales.push_back(kp.size / smallest);
        const cv::Vec3b bgr = colour[keys[i]].at<cv::Vec3b>(
            std::clamp(static_cast<int>(kp.pt.y), 0, colour[0].rows - 1),
            std::clamp(static_cast<int>(kp.pt.x), 0, colour[0].cols - 1));
        view.colors.emplace_back(bgr[2], bgr[1], bgr[0]);
      }
      summary.features += static_cast<long>(view.keypoints.size());
    }
  }
  summary.feature_seconds += Seconds(clock);

  // Match nearby key images (and, for rings, the ends with each other).
  clock = std::chrono::steady_clock::now();
  const int n = static_cast<int>(keys.size());
  std::vector<std::vector<Eigen::Vector2d>> normalised(n);
  for (int i = 0; i < n; ++i)
    for (const Eigen::Vector2d& xy : views[i].keypoints)
      normalised[i].push_back(start_camera.CamFromImg(xy));
  // Every verified pair so far, with its rotation for the loop check.
  std::vector<SfmPairMatches> all_verified;
  std::vector<PairGeometry> geometry;
  std::set<std::pair<int, int>> tried;
  auto match_pairs = [&](const std::vector<std::pair<int, int>>& selected,
                         const char* label) {
    std::vector<std::pair<int, int>> pair_list;  // those not tried yet
    for (const auto& pair : selected)
      if (tried.insert(pair).second) pair_list.push_back(pair);
    if (pair_list.empty()) return;
    Progress progress(label, static_cast<long>(pair_list.size()));
    for (const auto& [a, b] : pair_list) {
      // Consecutive key images of a dense sequence: tracked or block
      // matched, unless too few points match (then by descriptors after
      // all).
      std::vector<std::pair<int, int>> matches;
      if (options.track_consecutive && b == a + 1) {
        matches =
            MatchByTracking(gray[keys[a]], features[a].keypoints, gray[keys[b]],
                            features[b].keypoints, options.klt);
      } else if (options.block_match_consecutive && b == a + 1) {
        matches =
            MatchByBlocks(gray[keys[a]], features[a].keypoints, gray[keys[b]],
                          features[b].keypoints, options.blocks);
      }
      if (static_cast<int>(matches.size()) < options.verify.min_inliers) {
        matches = MatchDescriptors(features[a].descriptors,
                                   features[b].descriptors, options.matching);
      }
      const VerifiedPair verified =
          options.verify.model == VerificationModel::kEssential
              ? VerifyMatches(normalised[a], normalised[b], matches,
                              start_camera.MeanFocalLength(), options.verify)
              : VerifyMatches(views[a].keypoints, views[b].keypoints, matches,
                              start_camera.MeanFocalLength(), options.verify);
      ++summary.tried_pairs;
      LogDebug("sfm: pair ", views[a].name, " ", views[b].name, ": ",
               matches.size(), " matches, ", verified.inliers.size(),
               " inliers");
      if (verified.verified) {
        all_verified.push_back({a, b, verified.inliers});
        geometry.push_back(
            {a, b, static_cast<int>(verified.inliers.size()),
             options.check_pair_loops
                 ? RotationOfPair(
                       normalised[a], normalised[b], verified,
                       options.verify.model == VerificationModel::kEssential,
                       options.verify.max_error_px /
                           start_camera.MeanFocalLength())
                 : Eigen::Matrix3d::Identity()});
      }
      progress.Advance();
    }
  };
  // The verified pairs that the loop check keeps; sets the summary's counts.
  auto trusted_pairs = [&]() {
    const std::vector<bool> keep =
        options.check_pair_loops ? ConsistentPairs(geometry, options.pair_loops)
                                 : std::vector<bool>(geometry.size(), true);
    std::vector<SfmPairMatches> kept;
    summary.verified_pairs = 0;
    summary.verified_matches = 0;
    summary.inconsistent_pairs = 0;
    for (size_t k = 0; k < all_verified.size(); ++k) {
      const SfmPairMatches& pair = all_verified[k];
      if (!keep[k]) {
        ++summary.inconsistent_pairs;
        LogDebug("sfm: dropping pair ", views[pair.a].name, " ",
                 views[pair.b].name, " (", pair.matches.size(),
                 " inliers): no loop of pairs confirms its rotation");
        continue;
      }
      ++summary.verified_pairs;
      summary.verified_matches += static_cast<long>(pair.matches.size());
      kept.push_back(pair);
    }
    if (summary.inconsistent_pairs > 0)
      LogInfo("sfm: dropped ", summary.inconsistent_pairs, " of ",
              all_verified.size(), " verified pairs that no loop confirms");
    return kept;
  };
  match_pairs(SelectPairs(features, options.pairs), "sfm matching");
  std::vector<SfmPairMatches> pairs = trusted_pairs();
  summary.matching_seconds = Seconds(clock);

  clock = std::chrono::steady_clock::now();
  summary.sfm = RunImageQueueSfm(start_camera, views, pairs, options.sfm);
  summary.sfm_seconds = Seconds(clock);

  // A break in sequence order may be none in space (images shot out of
  // order, a revisit): match each image with its best partners among all
  // images, found cheaply, and build the parts again.
  const bool broken =
      summary.sfm.parts.size() > 1 || !summary.sfm.unregistered.empty();
  if (broken && options.reconnect_partners > 0 &&
      options.pairs.preselect_partners == 0) {
    clock = std::chrono::steady_clock::now();
    PairSelectionOptions partners = options.pairs;
    partners.window = 0;
    partners.close_loop = false;
    partners.preselect_partners = options.reconnect_partners;
    const long before = summary.tried_pairs;
    match_pairs(SelectPairs(features, partners), "sfm reconnecting");
    if (summary.tried_pairs > before) {
      pairs = trusted_pairs();
      summary.matching_seconds += Seconds(clock);
      clock = std::chrono::steady_clock::now();
      ImageQueueSfmSummary again =
          RunImageQueueSfm(start_camera, views, pairs, options.sfm);
      summary.sfm_seconds += Seconds(clock);
      LogInfo("sfm: the sequence broke into ", summary.sfm.parts.size(),
              " part(s) (", summary.sfm.unregistered.size(),
              " images left out); matching each image with its ",
              options.reconnect_partners, " best partners (",
              summary.tried_pairs - before, " new pairs) gives ",
              again.parts.size(), " part(s) (", again.unregistered.size(),
              " left out)");
      // Keep the new parts when they leave fewer images out, or as many in
      // fewer parts.
      const size_t left_out = summary.sfm.unregistered.size();
      if (again.unregistered.size() < left_out ||
          (again.unregistered.size() == left_out &&
           again.parts.size() < summary.sfm.parts.size())) {
        again.local_adjustments += summary.sfm.local_adjustments;
        again.global_adjustments += summary.sfm.global_adjustments;
        summary.sfm = std::move(again);
      }
    }
  }
  return summary;
}

}  // namespace ento3d
