#include "sfm/feature_repeatability.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace ento3d {
namespace {

cv::Point2d Apply(const cv::Matx33d& h, const cv::Point2d& p) {
  const cv::Vec3d q = h * cv::Vec3d(p.x, p.y, 1.0);
  return {q[0] / q[2], q[1] / q[2]};
}

bool Inside(const cv::Point2d& p, cv::Size size, double border) {
  return p.x >= border && p.y >= border && p.x <= size.width - 1 - border &&
         p.y <= size.height - 1 - border;
}

// The points of `features` (in their own image of `size`) that lie in the
// common part: inside their own frame and, mapped by `to_other`, inside the
// other image's frame, both by `border`. Returns their indices; `in_original`
// gets their positions in the original image's pixels.
std::vector<int> CommonPoints(const ImageFeatures& features, cv::Size size,
                              const cv::Matx33d& to_other, cv::Size other_size,
                              const cv::Matx33d& to_original, double border,
                              std::vector<cv::Point2d>* in_original) {
  std::vector<int> kept;
  in_original->clear();
  for (size_t i = 0; i < features.keypoints.size(); ++i) {
    const cv::Point2d p(features.keypoints[i].pt);
    if (!Inside(p, size, border) ||
        !Inside(Apply(to_other, p), other_size, border)) {
      continue;
    }
    kept.push_back(static_cast<int>(i));
    in_original->push_back(Apply(to_original, p));
  }
  return kept;
}

}  // namespace

ImageChange ParseImageChange(const std::string& name) {
  if (name == "scale") return ImageChange::kScale;
  if (name == "rotation") return ImageChange::kRotation;
  if (name == "blur") return ImageChange::kBlur;
  throw OptionError("image change " + name + ": use scale, rotation or blur");
}

std::string ImageChangeName(ImageChange change) {
  switch (change) {
    case ImageChange::kScale:
      return "scale";
    case ImageChange::kRotation:
      return "rotation";
    case ImageChange::kBlur:
      return "blur";
  }
  return "?";
}

ChangedImage ChangeImage(const cv::Mat& image, ImageChange change,
                         double amount) {
  Require(!image.empty(), "ChangeImage: empty image");
  ChangedImage out;
  switch (change) {
    case ImageChange::kScale: {
      Require<OptionError>(amount > 0 && amount <= 8, "scale ", amount,
                           ": use a factor in (0, 8]");
      const cv::Size size(std::max(1, cvRound(image.cols * amount)),
                          std::max(1, cvRound(image.rows * amount)));
      cv::resize(image, out.image, size, 0, 0,
                 amount < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
      // resize maps pixel centres: x' + 0.5 = (x + 0.5) * sx.
      const double sx = static_cast<double>(size.width) / image.cols;
      const double sy = static_cast<double>(size.height) / image.rows;
      out.changed_from_original =
          cv::Matx33d(sx, 0, 0.5 * sx - 0.5, 0, sy, 0.5 * sy - 0.5, 0, 0, 1);
      break;
    }
    case ImageChange::kRotation: {
      const cv::Point2f centre(0.5f * (image.cols - 1),
                               0.5f * (image.rows - 1));
      const cv::Mat m = cv::getRotationMatrix2D(centre, amount, 1.0);
      cv::warpAffine(image, out.image, m, image.size(), cv::INTER_LINEAR,
                     cv::BORDER_CONSTANT, cv::Scalar::all(0));
      out.changed_from_original = cv::Matx33d(
          m.at<double>(0, 0), m.at<double>(0, 1), m.at<double>(0, 2),
          m.at<double>(1, 0), m.at<double>(1, 1), m.at<double>(1, 2), 0, 0, 1);
      break;
    }
    case ImageChange::kBlur:
      Require<OptionError>(amount >= 0 && amount <= 50, "blur sigma ", amount,
                           ": use 0 to 50 pixels");
      if (amount > 0) {
        cv::GaussianBlur(image, out.image, cv::Size(), amount, amount);
      } else {
        out.image = image.clone();
      }
      break;
  }
  return out;
}

bool RepeatabilityOptions::Check(std::string* error) const {
  if (!(tolerance_px > 0 && tolerance_px <= 20) ||
      !(border_px >= 0 && border_px <= 200)) {
    *error = StrCat("repeatability: tolerance ", tolerance_px, " px, border ",
                    border_px,
                    " px: use a tolerance in (0, 20] and a border "
                    "in [0, 200]");
    return false;
  }
  return matching.Check(error);
}

RepeatabilityScores MeasureRepeatability(
    const ImageFeatures& original, cv::Size original_size,
    const ImageFeatures& changed, cv::Size changed_size,
    const cv::Matx33d& changed_from_original,
    const RepeatabilityOptions& options) {
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  const cv::Matx33d original_from_changed = changed_from_original.inv();
  std::vector<cv::Point2d> a, b;
  const std::vector<int> common_a =
      CommonPoints(original, original_size, changed_from_original, changed_size,
                   cv::Matx33d::eye(), options.border_px, &a);
  const std::vector<int> common_b =
      CommonPoints(changed, changed_size, original_from_changed, original_size,
                   original_from_changed, options.border_px, &b);
  RepeatabilityScores scores;
  scores.original_points = static_cast<int>(a.size());
  scores.changed_points = static_cast<int>(b.size());
  const double mean = 0.5 * (a.size() + b.size());
  if (mean == 0) return scores;
  scores.correspondences =
      static_cast<int>(MatchNearestPoints(a, b, options.tolerance_px).size());
  scores.repeatability = scores.correspondences / mean;

  if (original.descriptors.empty() || changed.descriptors.empty()) {
    return scores;
  }
  cv::Mat da(static_cast<int>(common_a.size()), original.descriptors.cols,
             original.descriptors.type());
  cv::Mat db(static_cast<int>(common_b.size()), changed.descriptors.cols,
             changed.descriptors.type());
  for (size_t i = 0; i < common_a.size(); ++i) {
    original.descriptors.row(common_a[i]).copyTo(da.row(static_cast<int>(i)));
  }
  for (size_t j = 0; j < common_b.size(); ++j) {
    changed.descriptors.row(common_b[j]).copyTo(db.row(static_cast<int>(j)));
  }
  const auto matches = MatchDescriptors(da, db, options.matching);
  scores.matches = static_cast<int>(matches.size());
  for (const auto& [i, j] : matches) {
    scores.correct_matches += cv::norm(a[i] - b[j]) <= options.tolerance_px;
  }
  scores.matching_score = scores.correct_matches / mean;
  return scores;
}

}  // namespace ento3d
