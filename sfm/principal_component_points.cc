#include "sfm/principal_component_points.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "core/error.h"

namespace ento3d {

std::array<Eigen::Vector2d, 3> ComputePrincipalComponentPoints(
    const std::vector<cv::KeyPoint>& keypoints) {
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const cv::KeyPoint& k : keypoints)
    centroid += Eigen::Vector2d(k.pt.x, k.pt.y);
  if (!keypoints.empty()) centroid /= static_cast<double>(keypoints.size());
  std::array<Eigen::Vector2d, 3> pcps = {centroid, centroid, centroid};
  if (keypoints.size() < 3) return pcps;
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
  for (const cv::KeyPoint& k : keypoints) {
    const Eigen::Vector2d d = Eigen::Vector2d(k.pt.x, k.pt.y) - centroid;
    covariance += d * d.transpose();
  }
  covariance /= static_cast<double>(keypoints.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(covariance);
  // Eigen sorts eigenvalues ascending: column 1 is the main axis.
  for (int axis = 0; axis < 2; ++axis) {
    const int column = 1 - axis;
    const double spread = std::sqrt(std::max(0.0, eigen.eigenvalues()(column)));
    pcps[1 + axis] = centroid + spread * eigen.eigenvectors().col(column);
  }
  return pcps;
}

void DescribeOptions(OptionSet<PcpFlowOptions>* set) {
  using O = PcpFlowOptions;
  set->Add("points-per-pcp", &O::points_per_pcp,
           "Keypoints nearest to each principal component point that "
           "represent it")
      .Range(1, 1000);
  set->Add("all-points", &O::all_points,
           "Match every keypoint (plain matching) instead of the PCPs'");
  set->Include("match", &O::matching);
}

bool PcpFlowOptions::Check(std::string* error) const {
  return CheckDeclaredRanges(*this, error);
}

KeyFlow MeasurePcpFlow(const ImageFeatures& from, const ImageFeatures& to,
                       const PcpFlowOptions& options) {
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  const int n = static_cast<int>(from.keypoints.size());
  if (n == 0 || to.keypoints.empty()) return {};
  // The points standing for the PCPs (or all of them).
  std::vector<int> chosen;
  if (options.all_points) {
    chosen.resize(n);
    for (int i = 0; i < n; ++i) chosen[i] = i;
  } else {
    const int k = std::min(options.points_per_pcp, n);
    std::vector<std::pair<double, int>> by_distance(n);
    for (const Eigen::Vector2d& pcp :
         ComputePrincipalComponentPoints(from.keypoints)) {
      for (int i = 0; i < n; ++i) {
        const cv::Point2f& p = from.keypoints[i].pt;
        by_distance[i] = {(Eigen::Vector2d(p.x, p.y) - pcp).squaredNorm(), i};
      }
      std::partial_sort(by_distance.begin(), by_distance.begin() + k,
                        by_distance.end());
      for (int j = 0; j < k; ++j) chosen.push_back(by_distance[j].second);
    }
    // The PCPs' neighbourhoods may overlap (few points).
    std::sort(chosen.begin(), chosen.end());
    chosen.erase(std::unique(chosen.begin(), chosen.end()), chosen.end());
  }
  cv::Mat descriptors(static_cast<int>(chosen.size()), from.descriptors.cols,
                      from.descriptors.type());
  for (size_t i = 0; i < chosen.size(); ++i)
    from.descriptors.row(chosen[i]).copyTo(
        descriptors.row(static_cast<int>(i)));
  MatchOptions matching = options.matching;
  // A handful of points matched back against all of `to` says nothing.
  if (!options.all_points) matching.mutual = false;
  const std::vector<std::pair<int, int>> matches =
      MatchDescriptors(descriptors, to.descriptors, matching);
  std::vector<double> lengths;
  lengths.reserve(matches.size());
  for (const auto& [i, j] : matches)
    lengths.push_back(
        cv::norm(to.keypoints[j].pt - from.keypoints[chosen[i]].pt));
  return FlowFromLengths(std::move(lengths), chosen.size());
}

KeyImageSelection SelectKeyImagesByPcp(
    const std::vector<ImageFeatures>& features, double diagonal_px,
    const KeyImageOptions& options, const PcpFlowOptions& pcp) {
  std::string error;
  Require<OptionError>(options.Check(&error) && pcp.Check(&error), error);
  return WalkKeyImages(static_cast<int>(features.size()), diagonal_px, options,
                       [&](int key, int frame) {
                         return MeasurePcpFlow(features[key], features[frame],
                                               pcp);
                       });
}

}  // namespace ento3d
