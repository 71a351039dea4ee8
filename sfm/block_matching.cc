#include "sfm/block_matching.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "core/error.h"
#include "sfm/feature_matching.h"

namespace ento3d {
namespace {

// Every keypoint's zero-mean block (scaled by block size, in integers), or
// an empty block where it leaves the image.
struct Blocks {
  int size = 0;  // values per block
  std::vector<int16_t> values;
  std::vector<bool> valid;
  std::vector<cv::Point> centres;

  const int16_t* Block(int i) const { return values.data() + size_t(i) * size; }
};

Blocks ExtractBlocks(const cv::Mat& gray, const std::vector<cv::KeyPoint>& kps,
                     int side) {
  Blocks blocks;
  blocks.size = side * side;
  const int half = side / 2;
  blocks.values.assign(kps.size() * blocks.size, 0);
  blocks.valid.assign(kps.size(), false);
  for (size_t i = 0; i < kps.size(); ++i) {
    const cv::Point c(static_cast<int>(std::lround(kps[i].pt.x)),
                      static_cast<int>(std::lround(kps[i].pt.y)));
    blocks.centres.push_back(c);
    if (c.x < half || c.y < half || c.x + half >= gray.cols ||
        c.y + half >= gray.rows)
      continue;
    blocks.valid[i] = true;
    int16_t* out = blocks.values.data() + i * blocks.size;
    int sum = 0;
    for (int y = -half; y <= half; ++y) {
      const uint8_t* row = gray.ptr<uint8_t>(c.y + y);
      for (int x = -half; x <= half; ++x) sum += row[c.x + x];
    }
    // value * n - sum is the zero-mean block times n, exact in integers;
    // |value * n - sum| <= 255 n, so blocks larger than 11 x 11 are divided
    // by `shift` (the same for every block: SADs still compare) to fit int16.
    const int n = blocks.size;
    const int shift = (255 * n + 32766) / 32767;
    int k = 0;
    for (int y = -half; y <= half; ++y) {
      const uint8_t* row = gray.ptr<uint8_t>(c.y + y);
      for (int x = -half; x <= half; ++x)
        out[k++] = static_cast<int16_t>((row[c.x + x] * n - sum) / shift);
    }
  }
  return blocks;
}

int Sad(const int16_t* a, const int16_t* b, int n) {
  int sum = 0;
  for (int i = 0; i < n; ++i) sum += std::abs(a[i] - b[i]);
  return sum;
}

// Keypoints binned in square cells of the search radius, to find the
// candidates near a point quickly.
class Grid {
 public:
  Grid(const Blocks& blocks, int cell, cv::Size size)
      : cell_(cell),
        cols_(size.width / cell + 1),
        rows_(size.height / cell + 1),
        cells_(static_cast<size_t>(cols_) * rows_) {
    for (size_t i = 0; i < blocks.centres.size(); ++i) {
      if (!blocks.valid[i]) continue;
      const cv::Point& c = blocks.centres[i];
      cells_[Index(c.x / cell_, c.y / cell_)].push_back(static_cast<int>(i));
    }
  }
  template <typename F>
  void ForNear(cv::Point p, F&& f) const {
    const int cx = p.x / cell_, cy = p.y / cell_;
    for (int y = std::max(0, cy - 1); y <= std::min(rows_ - 1, cy + 1); ++y)
      for (int x = std::max(0, cx - 1); x <= std::min(cols_ - 1, cx + 1); ++x)
        for (int i : cells_[Index(x, y)]) f(i);
  }

 private:
  size_t Index(int x, int y) const {
    return static_cast<size_t>(y) * cols_ + x;
  }
  int cell_, cols_, rows_;
  std::vector<std::vector<int>> cells_;
};

// For every valid block of `from`, the best block of `to` within the
// radius when it passes the ratio test (else -1).
std::vector<int> BestBlocks(const Blocks& from, const Blocks& to,
                            const Grid& grid, double radius, double ratio) {
  std::vector<int> best(from.centres.size(), -1);
  const double radius2 = radius * radius;
#pragma omp parallel for schedule(dynamic, 64)
  for (int i = 0; i < static_cast<int>(from.centres.size()); ++i) {
    if (!from.valid[i]) continue;
    const cv::Point p = from.centres[i];
    int first = std::numeric_limits<int>::max(), second = first, index = -1;
    grid.ForNear(p, [&](int j) {
      const cv::Point d = to.centres[j] - p;
      if (d.x * d.x + d.y * d.y > radius2) return;
      const int sad = Sad(from.Block(i), to.Block(j), from.size);
      if (sad < first) {
        second = first;
        first = sad;
        index = j;
      } else if (sad < second) {
        second = sad;
      }
    });
    if (index >= 0 &&
        (second == std::numeric_limits<int>::max() || first < ratio * second))
      best[i] = index;
  }
  return best;
}

}  // namespace

void DescribeOptions(OptionSet<BlockMatchOptions>* set) {
  using O = BlockMatchOptions;
  set->Add("block-px", &O::block_px,
           "Side of the compared blocks, pixels (odd)")
      .Range(3, 51);
  set->Add("max-shift-px", &O::max_shift_px,
           "Largest displacement of a point between the two images, pixels")
      .Range(1, 1000);
  set->Add("ratio", &O::ratio,
           "The best SAD must be below this fraction of the second best")
      .Above(0)
      .AtMost(1);
  set->Add("mutual", &O::mutual,
           "Keep a match only when each point is the other's best block");
}

bool BlockMatchOptions::Check(std::string* error) const {
  if (!CheckDeclaredRanges(*this, error)) return false;
  if (block_px % 2 == 0) {
    *error = StrCat("block-px = ", block_px, ": must be odd");
    return false;
  }
  return true;
}

std::vector<std::pair<int, int>> MatchByBlocks(
    const cv::Mat& gray_a, const std::vector<cv::KeyPoint>& a,
    const cv::Mat& gray_b, const std::vector<cv::KeyPoint>& b,
    const BlockMatchOptions& options) {
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  Require(gray_a.type() == CV_8UC1 && gray_b.type() == CV_8UC1 &&
              gray_a.size() == gray_b.size(),
          "block matching needs two 8-bit grey images of one size");
  if (a.empty() || b.empty()) return {};
  const Blocks blocks_a = ExtractBlocks(gray_a, a, options.block_px);
  const Blocks blocks_b = ExtractBlocks(gray_b, b, options.block_px);
  const int cell =
      std::max(1, static_cast<int>(std::ceil(options.max_shift_px)));
  const Grid grid_b(blocks_b, cell, gray_b.size());
  const std::vector<int> forward = BestBlocks(
      blocks_a, blocks_b, grid_b, options.max_shift_px, options.ratio);
  if (!options.mutual) return CollectMatches(forward, nullptr);
  const Grid grid_a(blocks_a, cell, gray_a.size());
  // The mutual check only needs the best block back, not its ratio.
  const std::vector<int> backward =
      BestBlocks(blocks_b, blocks_a, grid_a, options.max_shift_px, 1.0);
  return CollectMatches(forward, &backward);
}

}  // namespace ento3d
