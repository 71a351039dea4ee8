#include "stacking/focus_fusion.h"

#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "stacking/laplacian_pyramid.h"
#include "stacking/stack_view.h"
#include "stacking/synthetic_stack.h"

namespace ento3d {
namespace {

double Psnr(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask = {}) {
  cv::Mat da, db;
  a.convertTo(da, CV_32F);
  b.convertTo(db, CV_32F);
  cv::Mat diff = da - db;
  diff = diff.mul(diff);
  const cv::Scalar sum =
      cv::sum(mask.empty() ? diff : diff.setTo(0, mask == 0));
  const double pixels = mask.empty() ? a.total() : cv::countNonZero(mask);
  const double mse = (sum[0] + sum[1] + sum[2]) / (3 * pixels);
  return 10 * std::log10(255.0 * 255.0 / std::max(mse, 1e-10));
}

// Pixels at least `border` from the frame's edge (magnified slices do not
// see the reference frame's rim).
cv::Mat Interior(cv::Size size, int border) {
  cv::Mat m(size, CV_8U, cv::Scalar(0));
  m(cv::Rect(border, border, size.width - 2 * border, size.height - 2 * border))
      .setTo(255);
  return m;
}

StackViewResult Stack(const SyntheticStack& stack, bool cache) {
  StackViewOptions options;
  options.cache_slices = cache;
  return StackSlices(
      static_cast<int>(stack.slices.size()),
      [&](int k) { return stack.slices[k].clone(); }, options);
}

TEST(LaplacianPyramid, CollapseInvertsBuild) {
  cv::Mat image(37, 53, CV_32FC3);
  cv::randu(image, 0, 255);
  const Pyramid pyramid = BuildLaplacianPyramid(image, 4);
  ASSERT_EQ(pyramid.size(), 4u);
  EXPECT_LT(cv::norm(CollapseLaplacianPyramid(pyramid), image, cv::NORM_INF),
            1e-3);
}

TEST(FocusFusion, FusedStackBeatsEverySliceAndIsCloseToTheTruth) {
  const SyntheticStack stack = MakeSyntheticStack(SyntheticStackOptions());
  const StackViewResult result = Stack(stack, true);
  const cv::Mat interior = Interior(stack.truth.size(), 12);
  const double fused = Psnr(result.fusion.image, stack.truth, interior);
  for (size_t k = 0; k < stack.slices.size(); ++k) {
    // Each slice put into the reference frame by its true transform.
    cv::Mat aligned;
    cv::warpAffine(stack.slices[k], aligned, stack.slice_from_ref[k],
                   stack.truth.size(), cv::INTER_CUBIC | cv::WARP_INVERSE_MAP,
                   cv::BORDER_REPLICATE);
    const double single = Psnr(aligned, stack.truth, interior);
    std::printf("slice %zu: %.2f dB (fused %.2f dB)\n", k, single, fused);
    EXPECT_GT(fused, single + 1.5) << "slice " << k;
  }
  EXPECT_GT(fused, 32.0);
}

TEST(FocusFusion, IndexMapMatchesTheSliceInFocus) {
  const SyntheticStack stack = MakeSyntheticStack(SyntheticStackOptions());
  const StackViewResult result = Stack(stack, true);
  const cv::Mat& index = result.fusion.index;
  ASSERT_EQ(index.type(), CV_16U);
  int close = 0, counted = 0;
  for (int y = 12; y < index.rows - 12; ++y) {
    for (int x = 12; x < index.cols - 12; ++x) {
      ++counted;
      close += std::abs(index.at<uint16_t>(y, x) -
                        stack.focus_slice.at<float>(y, x)) <= 1.0;
    }
  }
  EXPECT_GT(static_cast<double>(close) / counted, 0.9);
}

TEST(FocusFusion, SubSlicePeakFollowsTheDepthBetweenTheSlices) {
  // The synthetic scene is a tilted plane: its slice in focus changes
  // continuously across the frame, which whole slices follow in steps.
  const SyntheticStack stack = MakeSyntheticStack(SyntheticStackOptions());
  auto mean_error = [&](bool sub_slice) {
    StackViewOptions options;
    options.fusion.sub_slice_peak = sub_slice;
    const StackViewResult result = StackSlices(
        static_cast<int>(stack.slices.size()),
        [&](int k) { return stack.slices[k].clone(); }, options);
    const cv::Mat& map = result.fusion.slice_map;
    double sum = 0;
    int counted = 0;
    for (int y = 12; y < map.rows - 12; ++y) {
      for (int x = 12; x < map.cols - 12; ++x) {
        sum +=
            std::abs(map.at<float>(y, x) - stack.focus_slice.at<float>(y, x));
        ++counted;
      }
    }
    return sum / counted;
  };
  const double whole = mean_error(false), sub = mean_error(true);
  std::printf("mean |map - slice in focus|: %.3f slices (%.3f whole slices)\n",
              sub, whole);
  EXPECT_LT(sub, 0.8 * whole);
}

TEST(FocusFusion, RereadingSlicesGivesTheSameResultAsCachingThem) {
  const SyntheticStack stack = MakeSyntheticStack(SyntheticStackOptions());
  const StackViewResult cached = Stack(stack, true);
  const StackViewResult streamed = Stack(stack, false);
  EXPECT_EQ(cv::norm(cached.fusion.image, streamed.fusion.image, cv::NORM_INF),
            0.0);
  EXPECT_EQ(cv::norm(cached.fusion.index, streamed.fusion.index, cv::NORM_INF),
            0.0);
}

TEST(FocusFusion, FlatAreasAreFilledFromConfidentPixels) {
  cv::Mat values(64, 64, CV_32F, cv::Scalar(0)), weights = values.clone();
  values(cv::Rect(0, 0, 8, 64)).setTo(5);
  weights(cv::Rect(0, 0, 8, 64)).setTo(1);
  const cv::Mat filled = FillByConfidence(values, weights, 0);
  EXPECT_NEAR(filled.at<float>(32, 4), 5, 0.01);
  EXPECT_NEAR(filled.at<float>(32, 60), 5, 0.5);
}

// A dark textured patch over a plain background, sharp or blurred (its
// light and its coverage spread alike, as defocus does).
void AddPatch(const cv::Rect& rect, double blur_sigma, uint64_t seed,
              cv::Mat* image) {
  cv::Mat colour(image->size(), CV_32FC3, cv::Scalar(0, 0, 0));
  cv::Mat alpha(image->size(), CV_32F, cv::Scalar(0));
  cv::Mat texture(rect.size(), CV_32FC3);
  cv::RNG rng(seed);
  rng.fill(texture, cv::RNG::UNIFORM, 30, 110);
  texture.copyTo(colour(rect));
  alpha(rect).setTo(1.0f);
  if (blur_sigma > 0) {
    cv::GaussianBlur(colour, colour, cv::Size(), blur_sigma);
    cv::GaussianBlur(alpha, alpha, cv::Size(), blur_sigma);
  }
  cv::Mat alpha3;
  cv::merge(std::vector<cv::Mat>{alpha, alpha, alpha}, alpha3);
  *image = image->mul(cv::Scalar(1, 1, 1) - alpha3) + colour;
}

TEST(FocusFusion, BackgroundNextToTheSpecimenHasNoHaloOfOtherSlices) {
  // Slice 0 has the small patch P in focus and the large patch Q blurred;
  // slice 1 the reverse. Right of P, the background is clean in slice 0
  // but darkened by P's blur in slice 1, which Q's many confident pixels
  // would otherwise make the slice of the whole gap.
  const cv::Size size(160, 100);
  const cv::Rect p(30, 40, 20, 20), q(80, 10, 60, 80);
  std::vector<cv::Mat> slices(2);
  for (int k = 0; k < 2; ++k) {
    slices[k] = cv::Mat(size, CV_32FC3, cv::Scalar(200, 200, 200));
    AddPatch(p, k == 0 ? 0 : 5, 1, &slices[k]);
    AddPatch(q, k == 1 ? 0 : 5, 2, &slices[k]);
    cv::Mat noise(size, CV_32FC3);
    cv::RNG(10 + k).fill(noise, cv::RNG::NORMAL, 0, 1.0);
    slices[k] += noise;
  }
  SliceSource source;
  source.count = 2;
  source.size = size;
  source.get = [&](int k, cv::Mat* image, cv::Mat* valid) {
    *image = slices[k].clone();
    valid->release();
  };
  const cv::Rect gap(53, 40, 10, 20);  // 3 to 13 pixels right of P
  auto gap_error = [&](const FusionOptions& options) {
    const FusionResult fused = FuseStack(source, options);
    cv::Mat image;
    fused.image(gap).convertTo(image, CV_32FC3);
    return cv::norm(image - cv::Scalar(200, 200, 200), cv::NORM_L1) /
           (3.0 * gap.area());
  };
  FusionOptions options;
  const double with = gap_error(options);
  options.background_distance = 0;  // halo suppression off
  const double without = gap_error(options);
  std::printf("gap error %.2f grey levels (%.2f without halo suppression)\n",
              with, without);
  EXPECT_LT(with, 2.0);
  EXPECT_GT(without, 2 * with);
}

TEST(FocusFusion, RejectsBadOptions) {
  FusionOptions options;
  options.median_size = 4;
  std::string error;
  EXPECT_FALSE(options.Check(&error));
  EXPECT_NE(error.find("median-size"), std::string::npos);
}

}  // namespace
}  // namespace ento3d
