#include "sfm/vlfeat_sift.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

extern "C" {
#include <vl/sift.h>
}

#include "core/error.h"

namespace ento3d {

bool VlfeatSiftOptions::Check(std::string* error) const {
  if (!(peak_threshold >= 0 && peak_threshold < 1)) {
    *error = StrCat("VLFeat SIFT peak threshold ", peak_threshold,
                    " must be in [0, 1)");
    return false;
  }
  if (!(edge_threshold >= 1) || !std::isfinite(edge_threshold)) {
    *error =
        StrCat("VLFeat SIFT edge threshold ", edge_threshold, " must be >= 1");
    return false;
  }
  if (octaves < 1) {
    *error = StrCat("VLFeat SIFT octaves ", octaves, " must be >= 1");
    return false;
  }
  if (max_orientations < 1 || max_orientations > 4) {
    *error = StrCat("VLFeat SIFT orientations per point ", max_orientations,
                    " must be in 1..4");
    return false;
  }
  if (max_upsampled_side < 0) {
    *error = StrCat("VLFeat SIFT largest upsampled side ", max_upsampled_side,
                    " must be >= 0");
    return false;
  }
  return true;
}

void DetectVlfeatSift(const cv::Mat& gray, const VlfeatSiftOptions& options,
                      std::vector<cv::KeyPoint>* keypoints,
                      cv::Mat* descriptors) {
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  Require(!gray.empty() && gray.type() == CV_8UC1,
          "VLFeat SIFT needs a non-empty 8-bit grey image");
  cv::Mat image;
  gray.convertTo(image, CV_32F, 1.0 / 255);  // continuous, row-major
  const int first_octave =
      std::max(gray.cols, gray.rows) <= options.max_upsampled_side ? -1 : 0;
  std::unique_ptr<VlSiftFilt, decltype(&vl_sift_delete)> filter(
      vl_sift_new(gray.cols, gray.rows, options.octaves, 3, first_octave),
      &vl_sift_delete);
  Require(filter != nullptr, "VLFeat SIFT: out of memory for a ", gray.cols,
          "x", gray.rows, " image");
  VlSiftFilt* sift = filter.get();
  vl_sift_set_peak_thresh(sift, options.peak_threshold);
  vl_sift_set_edge_thresh(sift, options.edge_threshold);
  keypoints->clear();
  std::vector<float> values;
  float descriptor[128];
  for (int status = vl_sift_process_first_octave(sift, image.ptr<float>());
       status != VL_ERR_EOF; status = vl_sift_process_next_octave(sift)) {
    vl_sift_detect(sift);
    const VlSiftKeypoint* found = vl_sift_get_keypoints(sift);
    const int width = vl_sift_get_octave_width(sift);
    for (int k = 0; k < vl_sift_get_nkeypoints(sift); ++k) {
      const VlSiftKeypoint& point = found[k];
      double angles[4];
      const int orientations =
          std::min(vl_sift_calc_keypoint_orientations(sift, angles, &point),
                   options.max_orientations);
      // The difference of Gaussians at the point's sample (VLFeat keeps no
      // score), for ordering points by strength.
      const int at = point.iy * width + point.ix;
      const float response =
          std::abs(vl_sift_get_octave(sift, point.is + 1)[at] -
                   vl_sift_get_octave(sift, point.is)[at]);
      for (int o = 0; o < orientations; ++o) {
        vl_sift_calc_keypoint_descriptor(sift, descriptor, &point, angles[o]);
        values.insert(values.end(), descriptor, descriptor + 128);
        // VLFeat's angle is clockwise on screen (y down); OpenCV's SIFT
        // reports 360 degrees minus it.
        float degrees = 360.0f - static_cast<float>(angles[o] * 180.0 / M_PI);
        if (degrees >= 360.0f) degrees -= 360.0f;
        keypoints->emplace_back(point.x, point.y, 2.0f * point.sigma, degrees,
                                response, point.o);
      }
    }
  }
  *descriptors = cv::Mat(static_cast<int>(keypoints->size()), 128, CV_32F);
  if (!values.empty())
    std::copy(values.begin(), values.end(), descriptors->ptr<float>());
}

}  // namespace ento3d
