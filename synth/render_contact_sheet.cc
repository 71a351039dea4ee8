#include "synth/render_contact_sheet.h"

#include <algorithm>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace ento3d {

ContactSheet::ContactSheet(int columns, int thumb_width)
    : columns_(columns), thumb_width_(thumb_width) {
  Require<OptionError>(columns > 0 && thumb_width >= 16,
                       "contact sheet: needs columns > 0 and thumbnails at "
                       "least 16 px wide");
}

void ContactSheet::Add(const cv::Mat& bgr, const std::string& label) {
  Require<OptionError>(bgr.type() == CV_8UC3 && !bgr.empty(),
                       "contact sheet: expects a non-empty 8-bit BGR image");
  const int height = std::max(
      1,
      static_cast<int>(std::lround(1.0 * thumb_width_ * bgr.rows / bgr.cols)));
  cv::Mat thumb;
  cv::resize(bgr, thumb, {thumb_width_, height}, 0, 0, cv::INTER_AREA);
  const double font = std::max(0.35, thumb_width_ / 400.0);
  const cv::Point at(4, static_cast<int>(16 * font / 0.5));
  // Dark outline under a white caption: readable on any background.
  cv::putText(thumb, label, at, cv::FONT_HERSHEY_SIMPLEX, font, {0, 0, 0}, 3,
              cv::LINE_AA);
  cv::putText(thumb, label, at, cv::FONT_HERSHEY_SIMPLEX, font, {255, 255, 255},
              1, cv::LINE_AA);
  thumbs_.push_back(thumb);
}

cv::Mat ContactSheet::Compose() const {
  if (thumbs_.empty()) return {};
  const int gap = 2;
  int cell_height = 0;
  for (const cv::Mat& t : thumbs_) cell_height = std::max(cell_height, t.rows);
  const int n = static_cast<int>(thumbs_.size());
  const int columns = std::min(columns_, n);
  const int rows = (n + columns - 1) / columns;
  cv::Mat sheet(rows * (cell_height + gap) + gap,
                columns * (thumb_width_ + gap) + gap, CV_8UC3,
                cv::Scalar(40, 40, 40));
  for (int i = 0; i < n; ++i) {
    const int x = gap + (i % columns) * (thumb_width_ + gap);
    const int y = gap + (i / columns) * (cell_height + gap);
    thumbs_[i].copyTo(sheet(cv::Rect(x, y, thumbs_[i].cols, thumbs_[i].rows)));
  }
  return sheet;
}

}  // namespace ento3d
