// Labelled thumbnail grids for reports: all views of a specimen folder, or
// the focus slices of one view beside its all-in-focus image.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace ento3d {

class ContactSheet {
 public:
  // `columns` thumbnails per row, each `thumb_width` pixels wide (height
  // keeps the images' aspect).
  ContactSheet(int columns, int thumb_width);

  // Adds a thumbnail of `bgr` (CV_8UC3) with a caption.
  void Add(const cv::Mat& bgr, const std::string& label);
  // The grid (CV_8UC3); an empty Mat when nothing was added.
  cv::Mat Compose() const;
  size_t size() const { return thumbs_.size(); }

 private:
  int columns_;
  int thumb_width_;
  std::vector<cv::Mat> thumbs_;
};

}  // namespace ento3d
