#include "synth/render_defocus.h"

#include <algorithm>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/rig_model.h"
#include "synth/render_view.h"
#include "synth/scene_rig.h"

namespace ento3d {
namespace {

// Mean absolute second difference (green) over a region, optionally only
// where `mask` is set: falls as blur grows.
double Sharpness(const cv::Mat& rgb, const cv::Rect& region,
                 const cv::Mat& mask = cv::Mat()) {
  double sum = 0;
  int count = 0;
  for (int y = region.y; y < region.y + region.height; ++y) {
    for (int x = region.x + 1; x + 1 < region.x + region.width; ++x) {
      if (!mask.empty() && !mask.at<uint8_t>(y, x)) continue;
      const float l = rgb.at<cv::Vec3f>(y, x - 1)[1];
      const float c = rgb.at<cv::Vec3f>(y, x)[1];
      const float r = rgb.at<cv::Vec3f>(y, x + 1)[1];
      sum += std::abs(2 * c - l - r);
      ++count;
    }
  }
  return count ? sum / count : 0;
}

cv::Mat Checkerboard(int width, int height, int square) {
  cv::Mat image(height, width, CV_32FC3);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const float v = ((x / square + y / square) % 2) ? 0.9f : 0.1f;
      image.at<cv::Vec3f>(y, x) = {v, v, v};
    }
  }
  return image;
}

TEST(DefocusTest, CircleOfConfusionFollowsTheThinLens) {
  DefocusOptions o;
  o.focus_distance_mm = 100;
  EXPECT_NEAR(CircleOfConfusionPx(100, 1000, o), 0.0, 1e-12);
  // 1000 px * (65 / 8) mm * |1/100 - 1/200| = 40.625 px.
  EXPECT_NEAR(CircleOfConfusionPx(200, 1000, o), 40.625, 1e-9);
  EXPECT_GT(CircleOfConfusionPx(90, 1000, o), CircleOfConfusionPx(95, 1000, o));
  o.f_number = 16;  // half the aperture, half the blur
  EXPECT_NEAR(CircleOfConfusionPx(200, 1000, o), 40.625 / 2, 1e-9);
}

TEST(DefocusTest, BlurGrowsWithDistanceFromTheFocalPlane) {
  const int width = 180, height = 60;
  const cv::Mat sharp = Checkerboard(width, height, 3);
  // Three strips: in focus, 5 mm and 15 mm behind the focal plane (circles
  // of 3.9 and 10.6 px).
  cv::Mat depth(height, width, CV_32F);
  for (int x = 0; x < width; ++x) {
    depth.col(x).setTo(x < 60 ? 100.0f : (x < 120 ? 105.0f : 115.0f));
  }
  DefocusOptions o;
  o.focus_distance_mm = 100;
  const cv::Mat blurred =
      ApplyDefocus(sharp, depth, 1000, o, {0.5f, 0.5f, 0.5f});
  const double s0 = Sharpness(blurred, {10, 10, 40, 40});
  const double s1 = Sharpness(blurred, {70, 10, 40, 40});
  const double s5 = Sharpness(blurred, {130, 10, 40, 40});
  EXPECT_NEAR(s0, Sharpness(sharp, {10, 10, 40, 40}), 1e-6);  // untouched
  EXPECT_LT(s1, 0.6 * s0);
  EXPECT_LT(s5, 0.6 * s1);
  // Blur keeps the mean brightness.
  EXPECT_NEAR(cv::mean(blurred(cv::Rect(130, 10, 40, 40)))[0],
              cv::mean(sharp(cv::Rect(130, 10, 40, 40)))[0], 0.03);
}

TEST(DefocusTest, SharpForegroundHidesBlurredBackground) {
  const int size = 80;
  cv::Mat sharp(size, size, CV_32FC3, cv::Scalar(0.9, 0.9, 0.9));
  cv::Mat depth(size, size, CV_32F, cv::Scalar(130.0f));  // far, blurred
  const cv::Rect square(20, 20, 40, 40);
  sharp(square).setTo(cv::Scalar(0.1, 0.1, 0.1));
  depth(square).setTo(100.0f);  // in focus
  DefocusOptions o;
  o.focus_distance_mm = 100;
  const cv::Mat blurred =
      ApplyDefocus(sharp, depth, 1000, o, {0.5f, 0.5f, 0.5f});
  // The in-focus square is unchanged up to its very edge: the bright
  // background behind it does not bleed over it.
  for (int y = square.y; y < square.y + square.height; ++y) {
    EXPECT_NEAR(blurred.at<cv::Vec3f>(y, square.x)[0], 0.1f, 1e-5);
    EXPECT_NEAR(blurred.at<cv::Vec3f>(y, square.x + square.width - 1)[0], 0.1f,
                1e-5);
  }
}

TEST(DefocusTest, DefocusedSlantedSurfaceKeepsItsColour) {
  // A uniform surface filling the frame, slanted (depth rising along x) and
  // far out of focus: blur must not change its colour. The neighbours just
  // behind each pixel are attenuated by the occlusion rule; that share of
  // the light is the surface's, not the (black) background's, which used
  // to fill it and brighten or darken every defocused surface.
  const int size = 96;
  cv::Mat sharp(size, size, CV_32FC3, cv::Scalar(0.2, 0.4, 0.6));
  cv::Mat depth(size, size, CV_32F);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) depth.at<float>(y, x) = 110.0f + 0.05f * x;
  }
  DefocusOptions o;
  o.focus_distance_mm = 100;  // circles of confusion 7-8 px wide
  const cv::Mat blurred = ApplyDefocus(sharp, depth, 1000, o, {0, 0, 0});
  ASSERT_GT(CircleOfConfusionPx(110, 1000, o), 6.0);
  for (int y = 0; y < size; y += 7) {
    for (int x = 0; x < size; x += 7) {
      const cv::Vec3f c = blurred.at<cv::Vec3f>(y, x);
      EXPECT_NEAR(c[0], 0.2f, 1e-4) << x << "," << y;
      EXPECT_NEAR(c[2], 0.6f, 1e-4) << x << "," << y;
    }
  }
  // Next to the silhouette of a defocused square, the background does show
  // through (the cone of rays of its edge pixels passes beside it).
  cv::Mat square_depth(size, size, CV_32F, cv::Scalar(0.0f));
  square_depth(cv::Rect(24, 24, 48, 48)).setTo(110.0f);
  const cv::Mat edge = ApplyDefocus(sharp, square_depth, 1000, o, {0, 0, 0});
  EXPECT_LT(edge.at<cv::Vec3f>(48, 24)[2], 0.5f);          // on the edge
  EXPECT_NEAR(edge.at<cv::Vec3f>(48, 48)[2], 0.6f, 1e-4);  // inside
  EXPECT_GT(edge.at<cv::Vec3f>(48, 22)[2], 0.05f);         // spread outside
}

TEST(DefocusTest, RenderedSpecimenBlursAwayFromTheFocalPlane) {
  const Specimen specimen = MakeSpecimen({});
  const SpecimenRenderer renderer(specimen, {});
  SynthRigOptions rig_options;
  rig_options.width = 640;
  rig_options.height = 480;
  const RigModel rig(MakeSynthRig(rig_options));
  const Camera camera = rig.MakeCamera();
  const RenderedView view =
      renderer.Render(camera, rig.CamFromWorld(rig.views()[25]));
  const double distance = rig.config().geometry.distance_mm;
  const cv::Rect all(0, 0, view.color.cols, view.color.rows);
  // The body's interior, away from silhouettes (texture, not edges).
  cv::Mat body = view.labels == static_cast<int>(SpecimenPart::kBody);
  cv::erode(body, body, cv::Mat::ones(9, 9, CV_8U));
  ASSERT_GT(cv::countNonZero(body), 500);
  // Focus on the body's median depth, then ever farther from it.
  std::vector<float> depths;
  for (int y = 0; y < body.rows; ++y) {
    for (int x = 0; x < body.cols; ++x) {
      if (body.at<uint8_t>(y, x)) depths.push_back(view.depth.at<float>(y, x));
    }
  }
  std::nth_element(depths.begin(), depths.begin() + depths.size() / 2,
                   depths.end());
  const double body_depth = depths[depths.size() / 2];
  auto sharpness_at = [&](double offset) {
    DefocusOptions o;
    o.focus_distance_mm = body_depth + offset;
    return Sharpness(
        ApplyDefocus(view.color, view.depth, camera.MeanFocalLength(), o,
                     {0.78f, 0.8f, 0.84f}),
        all, body);
  };
  const double s0 = sharpness_at(0), s5 = sharpness_at(5),
               s12 = sharpness_at(12);
  EXPECT_LT(s5, 0.8 * s0);
  EXPECT_LT(s12, 0.8 * s5);
  EXPECT_LT(sharpness_at(-12), 0.8 * s5);
  EXPECT_GT(distance, body_depth);  // the body's near side faces the camera
}

TEST(DefocusTest, RejectsBadInput) {
  DefocusOptions o;
  std::string error;
  EXPECT_TRUE(o.Check(&error));
  o.f_number = 0;
  EXPECT_FALSE(o.Check(&error));
  EXPECT_NE(error.find("f_number"), std::string::npos);
  o = DefocusOptions{};
  o.focus_distance_mm = -1;
  EXPECT_FALSE(o.Check(&error));
  const cv::Mat image(10, 10, CV_32FC3, cv::Scalar::all(0));
  const cv::Mat depth(12, 10, CV_32F, cv::Scalar(1.0f));
  EXPECT_THROW(ApplyDefocus(image, depth, 100, DefocusOptions{}, {0, 0, 0}),
               OptionError);
}

}  // namespace
}  // namespace ento3d
