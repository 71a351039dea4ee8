#include "sfm/feature_matching.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <tuple>
#include <unordered_map>

#include <Eigen/Core>
#include <opencv2/calib3d.hpp>

#include "core/error.h"

namespace ento3d {
namespace {

using RowMatrixXf =
    Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Nearest neighbours both ways from one product of the descriptor matrices
// (|a - b|^2 = |a|^2 + |b|^2 - 2 a.b), in blocks of rows of `a` so memory
// stays bounded: half the work of two nearest-neighbour searches, and the
// product runs in Eigen's blocked, vectorised GEMM.
struct NearestBothWays {
  std::vector<int> forward;   // per row of a: nearest of b passing the ratio
  std::vector<int> backward;  // per row of b: nearest of a
};

NearestBothWays FindNearestBothWays(const cv::Mat& a, const cv::Mat& b,
                                    double ratio, double max_distance,
                                    bool with_backward) {
  NearestBothWays result;
  result.forward.assign(a.rows, -1);
  if (with_backward) result.backward.assign(b.rows, -1);
  const cv::Mat ca = a.isContinuous() ? a : a.clone();
  const cv::Mat cb = b.isContinuous() ? b : b.clone();
  const Eigen::Map<const RowMatrixXf> ma(ca.ptr<float>(), ca.rows, ca.cols);
  const Eigen::Map<const RowMatrixXf> mb(cb.ptr<float>(), cb.rows, cb.cols);
  const Eigen::VectorXf norms_a = ma.rowwise().squaredNorm();
  const Eigen::VectorXf norms_b = mb.rowwise().squaredNorm();
  const float ratio2 = static_cast<float>(ratio * ratio);
  const float max_distance2 =
      max_distance > 0 ? static_cast<float>(max_distance * max_distance)
                       : HUGE_VALF;
  std::vector<float> best_back(b.rows, HUGE_VALF);
  constexpr int kBlock = 1024;
  Eigen::MatrixXf dots;  // b.rows x block: column i holds a-row i's dots
  for (int first = 0; first < a.rows; first += kBlock) {
    const int count = std::min(kBlock, a.rows - first);
    dots.noalias() = mb * ma.middleRows(first, count).transpose();
    for (int c = 0; c < count; ++c) {
      const int i = first + c;
      const float* column = dots.col(c).data();
      float d1 = HUGE_VALF, d2 = HUGE_VALF;
      int j1 = -1;
      for (int j = 0; j < b.rows; ++j) {
        // Clamped: rounding can make the squared distance of equal
        // descriptors slightly negative.
        const float d =
            std::max(0.0f, norms_a[i] + norms_b[j] - 2.0f * column[j]);
        if (d < d1) {
          d2 = d1;
          d1 = d;
          j1 = j;
        } else if (d < d2) {
          d2 = d;
        }
        if (with_backward && d < best_back[j]) {
          best_back[j] = d;
          result.backward[j] = i;
        }
      }
      if (b.rows >= 2 && d1 < ratio2 * d2 && d1 <= max_distance2)
        result.forward[i] = j1;
    }
  }
  return result;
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

void DescribeOptions(OptionSet<MatchOptions>* set) {
  using O = MatchOptions;
  set->Add("ratio", &O::ratio,
           "Lowe's ratio: best descriptor distance below this fraction of "
           "the second best")
      .Above(0)
      .AtMost(1);
  set->Add("mutual", &O::mutual,
           "Keep a match only when each point is the other's nearest "
           "neighbour");
  set->Add("max-distance", &O::max_distance,
           "Largest descriptor distance of a match, L2 (0: any)")
      .AtLeast(0);
}

bool MatchOptions::Check(std::string* error) const {
  return CheckDeclaredRanges(*this, error);
}

void DescribeOptions(OptionSet<VerifyOptions>* set) {
  using O = VerifyOptions;
  set->AddChoice("model", &O::model, {"essential", "fundamental"},
                 "Verification model: essential (normalised coordinates) or "
                 "fundamental (pixels)");
  set->Add("max-error-px", &O::max_error_px,
           "RANSAC inlier threshold (epipolar distance), pixels")
      .Above(0);
  set->Add("confidence", &O::confidence, "RANSAC confidence (probability)")
      .Above(0)
      .Below(1);
  set->Add("min-inliers", &O::min_inliers,
           "Fewest inliers for a pair to count as verified")
      .AtLeast(8);
  set->Add("ransac-seed", &O::ransac_seed,
           "RANSAC sees the matches shuffled by this seed (0: in order)")
      .AtLeast(0);
}

bool VerifyOptions::Check(std::string* error) const {
  return CheckDeclaredRanges(*this, error);
}

std::vector<std::pair<int, int>> MatchDescriptors(const cv::Mat& a,
                                                  const cv::Mat& b,
                                                  const MatchOptions& options) {
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  if (a.empty() || b.empty()) return {};
  Require(a.cols == b.cols && a.type() == CV_32F && b.type() == CV_32F,
          "descriptors to match differ in width (", a.cols, " vs ", b.cols,
          ") or are not float");
  // The mutual check only needs b's nearest neighbour, not its ratio.
  const NearestBothWays nearest = FindNearestBothWays(
      a, b, options.ratio, options.max_distance, options.mutual);
  return CollectMatches(nearest.forward,
                        options.mutual ? &nearest.backward : nullptr);
}

std::vector<std::pair<int, int>> CollectMatches(
    const std::vector<int>& forward, const std::vector<int>* backward) {
  std::vector<std::pair<int, int>> matches;
  for (int i = 0; i < static_cast<int>(forward.size()); ++i) {
    const int j = forward[i];
    if (j < 0) continue;
    if (backward && (*backward)[j] != i) continue;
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
  // order[k]: the match RANSAC sees k-th.
  std::vector<size_t> order(matches.size());
  std::iota(order.begin(), order.end(), size_t{0});
  if (options.ransac_seed != 0) {
    std::mt19937 rng(options.ransac_seed);
    std::shuffle(order.begin(), order.end(), rng);
  }
  std::vector<cv::Point2d> a, b;
  for (const size_t k : order) {
    const auto& [i, j] = matches[k];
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
  std::vector<bool> inlier(matches.size(), false);
  for (size_t k = 0; k < order.size(); ++k)
    inlier[order[k]] = mask.at<uchar>(static_cast<int>(k)) != 0;
  for (size_t k = 0; k < matches.size(); ++k)
    if (inlier[k]) result.inliers.push_back(matches[k]);
  result.verified =
      static_cast<int>(result.inliers.size()) >= options.min_inliers;
  return result;
}

}  // namespace ento3d
