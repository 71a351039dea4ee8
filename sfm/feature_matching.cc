#include "sfm/feature_matching.h"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <unordered_map>

#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>

#include "core/error.h"

namespace ento3d {
namespace {

// For each row of `query`, its nearest row of `train` when it passes the
// ratio test, else -1.
std::vector<int> RatioNearest(const cv::Mat& query, const cv::Mat& train,
                              double ratio) {
  std::vector<int> nearest(query.rows, -1);
  if (train.rows < 2) return nearest;
  cv::BFMatcher matcher(cv::NORM_L2);
  std::vector<std::vector<cv::DMatch>> knn;
  matcher.knnMatch(query, train, knn, 2);
  for (const auto& pair : knn) {
    if (pair.size() < 2) continue;
    if (pair[0].distance < ratio * pair[1].distance)
      nearest[pair[0].queryIdx] = pair[0].trainIdx;
  }
  return nearest;
}

}  // namespace

std::vector<std::pair<int, int>> MatchNearestPoints(
    const std::vector<cv::Point2d>& a, const std::vector<cv::Point2d>& b,
    double tolerance) {
  // b's points in cells of the tolerance's size: candidates lie in the
  // 3 x 3 cells around a point.
  auto cell = [tolerance](const cv::Point2d& p) {
    return std::make_pair(static_cast<long>(std::floor(p.x / tolerance)),
                          static_cast<long>(std::floor(p.y / tolerance)));
  };
  auto key = [](long x, long y) { return (x << 32) ^ (y & 0xffffffffL); };
  std::unordered_map<long, std::vector<int>> cells;
  for (size_t j = 0; j < b.size(); ++j) {
    const auto [x, y] = cell(b[j]);
    cells[key(x, y)].push_back(static_cast<int>(j));
  }
  std::vector<std::tuple<double, int, int>> candidates;
  for (size_t i = 0; i < a.size(); ++i) {
    const auto [x, y] = cell(a[i]);
    for (long dy = -1; dy <= 1; ++dy) {
      for (long dx = -1; dx <= 1; ++dx) {
        const auto found = cells.find(key(x + dx, y + dy));
        if (found == cells.end()) continue;
        for (int j : found->second) {
          const double d = cv::norm(a[i] - b[j]);
          if (d <= tolerance) {
            candidates.emplace_back(d, static_cast<int>(i), j);
          }
        }
      }
    }
  }
  std::sort(candidates.begin(), candidates.end());
  std::vector<bool> used_a(a.size(), false), used_b(b.size(), false);
  std::vector<std::pair<int, int>> pairs;
  for (const auto& [d, i, j] : candidates) {
    if (used_a[i] || used_b[j]) continue;
    used_a[i] = used_b[j] = true;
    pairs.emplace_back(i, j);
  }
  return pairs;
}

bool MatchOptions::Check(std::string* error) const {
  if (!(ratio > 0 && ratio <= 1)) {
    *error = StrCat("match ratio ", ratio, " must be in (0, 1]");
    return false;
  }
  return true;
}

bool VerifyOptions::Check(std::string* error) const {
  if (!(max_error_px > 0) || !std::isfinite(max_error_px)) {
    *error = StrCat("verification error ", max_error_px, " px must be > 0");
    return false;
  }
  if (!(confidence > 0 && confidence < 1)) {
    *error = StrCat("RANSAC confidence ", confidence, " must be in (0, 1)");
    return false;
  }
  if (min_inliers < 8) {
    *error = StrCat("minimum inliers ", min_inliers, " must be >= 8");
    return false;
  }
  return true;
}

std::vector<std::pair<int, int>> MatchDescriptors(const cv::Mat& a,
                                                  const cv::Mat& b,
                                                  const MatchOptions& options) {
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  std::vector<std::pair<int, int>> matches;
  if (a.empty() || b.empty()) return matches;
  Require(a.cols == b.cols && a.type() == CV_32F && b.type() == CV_32F,
          "descriptors to match differ in width (", a.cols, " vs ", b.cols,
          ") or are not float");
  const std::vector<int> forward = RatioNearest(a, b, options.ratio);
  std::vector<int> backward;
  if (options.mutual) {
    // The mutual check only needs b's nearest neighbour, not its ratio.
    backward = RatioNearest(b, a, 1.0);
  }
  for (int i = 0; i < a.rows; ++i) {
    const int j = forward[i];
    if (j < 0) continue;
    if (options.mutual && backward[j] != i) continue;
    matches.emplace_back(i, j);
  }
  return matches;
}

VerifiedPair VerifyMatches(const std::vector<Eigen::Vector2d>& points_a,
                           const std::vector<Eigen::Vector2d>& points_b,
                           const std::vector<std::pair<int, int>>& matches,
                           double focal_px, const VerifyOptions& options) {
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  Require<OptionError>(focal_px > 0, "focal length ", focal_px,
                       " px must be > 0");
  VerifiedPair result;
  if (static_cast<int>(matches.size()) < options.min_inliers) return result;
  std::vector<cv::Point2d> a, b;
  for (const auto& [i, j] : matches) {
    a.emplace_back(points_a[i].x(), points_a[i].y());
    b.emplace_back(points_b[j].x(), points_b[j].y());
  }
  cv::Mat mask, model;
  if (options.model == VerificationModel::kEssential) {
    model = cv::findEssentialMat(a, b, 1.0, cv::Point2d(0, 0), cv::RANSAC,
                                 options.confidence,
                                 options.max_error_px / focal_px, mask);
  } else {
    model = cv::findFundamentalMat(a, b, cv::FM_RANSAC, options.max_error_px,
                                   options.confidence, mask);
  }
  // Several solutions may be stacked; the first is the best.
  if (model.rows < 3 || mask.empty()) return result;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) result.model(r, c) = model.at<double>(r, c);
  for (size_t k = 0; k < matches.size(); ++k)
    if (mask.at<uchar>(static_cast<int>(k)))
      result.inliers.push_back(matches[k]);
  result.verified =
      static_cast<int>(result.inliers.size()) >= options.min_inliers;
  return result;
}

}  // namespace ento3d
