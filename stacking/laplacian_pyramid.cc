#include "stacking/laplacian_pyramid.h"

#include <algorithm>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace ento3d {

int PyramidLevelsFor(cv::Size size, int max_levels, int min_size) {
  int levels = 1;
  int short_side = std::min(size.width, size.height);
  while (levels < max_levels && (short_side + 1) / 2 >= min_size) {
    short_side = (short_side + 1) / 2;
    ++levels;
  }
  return levels;
}

Pyramid BuildGaussianPyramid(const cv::Mat& image, int levels) {
  Require(image.depth() == CV_32F && levels >= 1,
          "BuildGaussianPyramid: needs a CV_32F image and >= 1 level");
  Pyramid pyramid(levels);
  pyramid[0] = image;
  for (int l = 1; l < levels; ++l) {
    cv::pyrDown(pyramid[l - 1], pyramid[l]);
  }
  return pyramid;
}

void BuildGaussianPyramidInto(const cv::Mat& image, int levels,
                              Pyramid* pyramid) {
  Require(image.depth() == CV_32F && levels >= 1,
          "BuildGaussianPyramid: needs a CV_32F image and >= 1 level");
  pyramid->resize(levels);
  image.copyTo((*pyramid)[0]);
  for (int l = 1; l < levels; ++l) {
    cv::pyrDown((*pyramid)[l - 1], (*pyramid)[l]);
  }
}

void BuildLaplacianPyramidInto(const cv::Mat& image, int levels,
                               Pyramid* pyramid, Pyramid* scratch) {
  BuildGaussianPyramidInto(image, levels, pyramid);
  scratch->resize(levels);
  for (int l = 0; l + 1 < levels; ++l) {
    cv::Mat& up = (*scratch)[l];
    cv::pyrUp((*pyramid)[l + 1], up, (*pyramid)[l].size());
    cv::subtract((*pyramid)[l], up, (*pyramid)[l]);
  }
}

Pyramid BuildLaplacianPyramid(const cv::Mat& image, int levels) {
  Pyramid pyramid = BuildGaussianPyramid(image, levels);
  cv::Mat up;
  for (int l = 0; l + 1 < levels; ++l) {
    cv::pyrUp(pyramid[l + 1], up, pyramid[l].size());
    // The caller's image must not be modified: level 0 aliases it.
    if (l == 0) pyramid[0] = pyramid[0].clone();
    pyramid[l] -= up;
  }
  return pyramid;
}

cv::Mat CollapseLaplacianPyramid(const Pyramid& pyramid) {
  Require(!pyramid.empty(), "CollapseLaplacianPyramid: empty pyramid");
  cv::Mat image = pyramid.back().clone();
  cv::Mat up;
  for (int l = static_cast<int>(pyramid.size()) - 2; l >= 0; --l) {
    cv::pyrUp(image, up, pyramid[l].size());
    image = up + pyramid[l];
  }
  return image;
}

}  // namespace ento3d
