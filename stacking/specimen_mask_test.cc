#include "stacking/specimen_mask.h"

#include <cstdio>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace ento3d {
namespace {

const cv::Size kSize(240, 180);

// A background whose colour drifts across the frame (bluer to the right,
// warmer at the top) under 15 % vignetting.
cv::Mat Background() {
  cv::Mat f(kSize, CV_32FC3);
  for (int y = 0; y < kSize.height; ++y) {
    for (int x = 0; x < kSize.width; ++x) {
      const double u = (x - 120.0) / 120, v = (y - 90.0) / 120;
      const double vignette = 1 - 0.15 * (u * u + v * v);
      f.at<cv::Vec3f>(y, x) =
          cv::Vec3f(static_cast<float>((190 + 20 * u) * vignette),
                    static_cast<float>((195 - 5 * v) * vignette),
                    static_cast<float>((200 - 15 * u + 10 * v) * vignette));
    }
  }
  return f;
}

cv::Mat Finish(const cv::Mat& f) {
  cv::Mat noise(kSize, CV_32FC3), out;
  cv::RNG rng(3);
  rng.fill(noise, cv::RNG::NORMAL, 0, 1.5);
  cv::Mat(f + noise).convertTo(out, CV_8UC3);
  return out;
}

// A textured body, a 1-pixel leg, a faint 1-pixel antenna, a translucent
// wing outlined by a vein, and a soft shadow beside the body.
struct Scene {
  cv::Mat image;
  cv::Mat body, leg, antenna, wing, shadow;  // CV_8U truth regions
};

Scene MakeScene() {
  Scene s;
  cv::Mat f = Background();
  for (cv::Mat* m : {&s.body, &s.leg, &s.antenna, &s.wing, &s.shadow}) {
    *m = cv::Mat::zeros(kSize, CV_8U);
  }
  cv::Mat shade(kSize, CV_32F, cv::Scalar(0));
  cv::ellipse(shade, cv::Point(150, 132), cv::Size(40, 12), 0, 0, 360, 1.0,
              cv::FILLED);
  cv::GaussianBlur(shade, shade, cv::Size(), 4);
  for (int y = 0; y < kSize.height; ++y) {
    for (int x = 0; x < kSize.width; ++x) {
      f.at<cv::Vec3f>(y, x) *= 1 - 0.35f * shade.at<float>(y, x);
    }
  }
  s.shadow = shade > 0.3f;

  // Wing membrane: 8 % darker and a little brown, inside a dark vein.
  cv::ellipse(s.wing, cv::Point(75, 60), cv::Size(38, 16), -20, 0, 360, 255,
              cv::FILLED);
  cv::Mat tinted = f.mul(cv::Scalar(0.88, 0.92, 0.95));
  tinted.copyTo(f, s.wing);
  cv::ellipse(f, cv::Point(75, 60), cv::Size(38, 16), -20, 0, 360,
              cv::Scalar(60, 60, 70), 1, cv::LINE_8);

  // Body with texture.
  cv::ellipse(s.body, cv::Point(120, 95), cv::Size(28, 18), 10, 0, 360, 255,
              cv::FILLED);
  cv::Mat texture(kSize, CV_32FC3);
  cv::RNG rng(5);
  rng.fill(texture, cv::RNG::UNIFORM, -25, 25);
  cv::Mat body_colour = texture + cv::Scalar(40, 70, 110);
  body_colour.copyTo(f, s.body);
  // A dark 1-pixel leg and a faint 1-pixel antenna (25 grey levels).
  cv::line(s.leg, cv::Point(140, 105), cv::Point(215, 165), 255, 1, cv::LINE_8);
  cv::line(s.antenna, cv::Point(100, 82), cv::Point(30, 20), 255, 1,
           cv::LINE_8);
  f.setTo(cv::Scalar(50, 60, 70), s.leg);
  cv::Mat faint = f - cv::Scalar(25, 25, 25);
  faint.copyTo(f, s.antenna);
  s.shadow.setTo(0, s.body | s.leg);
  s.image = Finish(f);
  return s;
}

double Recall(const cv::Mat& mask, const cv::Mat& truth) {
  return static_cast<double>(cv::countNonZero(mask & truth)) /
         cv::countNonZero(truth);
}

TEST(SpecimenMask, KeepsThinLegsAntennaeAndTranslucentWings) {
  const Scene s = MakeScene();
  const MaskResult r =
      ComputeSpecimenMask(s.image, cv::Mat(), cv::Mat(), MaskOptions());
  EXPECT_GT(Recall(r.mask, s.body), 0.99);
  EXPECT_GT(Recall(r.mask, s.leg), 0.9);
  EXPECT_GT(Recall(r.mask, s.antenna), 0.9);
  EXPECT_GT(Recall(r.mask, s.wing), 0.9);
}

// A dark speck of dust on the backdrop is specimen by its colour; with
// min_part_px it is dropped and every part of the specimen stays.
TEST(SpecimenMask, DustIsDroppedByPartSizeWhenAsked) {
  Scene s = MakeScene();
  const cv::Rect dust(20, 160, 3, 3);
  s.image(dust).setTo(cv::Scalar(50, 60, 70));
  MaskOptions options;
  const MaskResult kept =
      ComputeSpecimenMask(s.image, cv::Mat(), cv::Mat(), options);
  EXPECT_GT(cv::countNonZero(kept.mask(dust)), 4);
  EXPECT_EQ(kept.parts_dropped, 0);
  options.min_part_px = 40;
  const MaskResult r =
      ComputeSpecimenMask(s.image, cv::Mat(), cv::Mat(), options);
  EXPECT_EQ(cv::countNonZero(r.mask(cv::Rect(15, 155, 13, 13))), 0);
  EXPECT_GE(r.parts_dropped, 1);
  EXPECT_GT(Recall(r.mask, s.body), 0.99);
  EXPECT_GT(Recall(r.mask, s.leg), 0.9);
  EXPECT_GT(Recall(r.mask, s.antenna), 0.9);
  EXPECT_GT(Recall(r.mask, s.wing), 0.9);
}

// A wing seen flat: veins every 3 pixels leave cells two pixels wide,
// too narrow to measure their tint away from their outline. Beside it, a
// slit of clear background as narrow, closed by dark bars, stays open.
TEST(SpecimenMask, NarrowWingCellsAreFilledAndANarrowClearSlitIsNot) {
  cv::Mat f = Background();
  cv::Mat wing(kSize, CV_8U, cv::Scalar(0));
  const cv::Rect wing_box(30, 40, 80, 31);
  wing(wing_box).setTo(255);
  cv::Mat tinted = f.mul(cv::Scalar(0.88, 0.92, 0.95));
  tinted.copyTo(f, wing);
  cv::rectangle(f, wing_box, cv::Scalar(60, 60, 70), 1, cv::LINE_8);
  for (int y = wing_box.y + 3; y < wing_box.br().y - 1; y += 3) {
    cv::line(f, cv::Point(wing_box.x, y), cv::Point(wing_box.br().x - 1, y),
             cv::Scalar(60, 60, 70), 1, cv::LINE_8);
  }
  // The slit: two 4-pixel bars 2 pixels apart, closed at both ends.
  const cv::Rect slit(150, 60, 60, 2);
  cv::Mat bars(kSize, CV_8U, cv::Scalar(0));
  cv::rectangle(bars, cv::Rect(146, 56, 68, 10), 255, cv::FILLED);
  bars(slit).setTo(0);
  f.setTo(cv::Scalar(50, 60, 70), bars);
  const MaskResult r =
      ComputeSpecimenMask(Finish(f), cv::Mat(), cv::Mat(), MaskOptions());
  EXPECT_GT(Recall(r.mask, wing), 0.95);
  cv::Mat slit_mask(kSize, CV_8U, cv::Scalar(0));
  slit_mask(slit).setTo(255);
  EXPECT_LT(Recall(r.mask, slit_mask), 0.05);
  EXPECT_GT(Recall(r.mask, bars), 0.95);
}

TEST(SpecimenMask, OutlineFollowsPixelCentresNotMixedPixels) {
  // A dark disc and a 3-pixel bar, rendered at 8x and averaged down, then
  // softened like a sensor's low-pass: two rings of mixed pixels around
  // them. The mask keeps a pixel when the shape covers its centre (as the
  // synthetic truth masks are drawn), so each mixed ring must be peeled.
  const int s = 8;
  cv::Mat fine(kSize.height * s, kSize.width * s, CV_32FC3);
  cv::resize(Background(), fine, fine.size(), 0, 0, cv::INTER_LINEAR);
  cv::Mat truth_fine(fine.size(), CV_8U, cv::Scalar(0));
  cv::circle(truth_fine, cv::Point(80 * s, 90 * s), 30 * s, 255, cv::FILLED);
  cv::rectangle(truth_fine, cv::Rect(140 * s + 3, 40 * s + 5, 3 * s, 100 * s),
                255, cv::FILLED);
  fine.setTo(cv::Scalar(40, 60, 80), truth_fine);
  cv::Mat f, truth;
  cv::resize(fine, f, kSize, 0, 0, cv::INTER_AREA);
  cv::GaussianBlur(f, f, cv::Size(), 0.6);
  // Pixel centres: the fine pixel at offset s/2 within each pixel.
  truth.create(kSize, CV_8U);
  for (int y = 0; y < kSize.height; ++y) {
    for (int x = 0; x < kSize.width; ++x) {
      truth.at<uchar>(y, x) =
          truth_fine.at<uchar>(y * s + s / 2, x * s + s / 2);
    }
  }
  const MaskResult r =
      ComputeSpecimenMask(Finish(f), cv::Mat(), cv::Mat(), MaskOptions());
  const double intersection = cv::countNonZero(r.mask & truth);
  const double iou = intersection / cv::countNonZero(r.mask | truth);
  std::printf("IoU %.4f\n", iou);
  EXPECT_GT(iou, 0.97);
  EXPECT_GT(intersection / cv::countNonZero(truth), 0.98);
}

TEST(SpecimenMask, ObjectOnMostOfTheBorderBeforeATwoToneBackground) {
  // As in DTU's photographs: the object runs off the left, top and bottom
  // edges (most of the border), and the background is a bright table below
  // a dark backdrop. Neither a median over the border nor one background
  // colour describes that.
  cv::Mat f(kSize, CV_32FC3, cv::Scalar(225, 228, 230));
  f(cv::Rect(0, 0, kSize.width, 60)).setTo(cv::Scalar(25, 22, 20));
  cv::Mat truth(kSize, CV_8U, cv::Scalar(0));
  const cv::Rect object(0, 0, 150, kSize.height);
  truth(object).setTo(255);
  cv::Mat texture(object.size(), CV_32FC3);
  cv::RNG(5).fill(texture, cv::RNG::UNIFORM, 60, 170);
  cv::GaussianBlur(texture, texture, cv::Size(), 1.0);
  texture.copyTo(f(object));
  const MaskResult r =
      ComputeSpecimenMask(Finish(f), cv::Mat(), cv::Mat(), MaskOptions());
  const double iou = static_cast<double>(cv::countNonZero(r.mask & truth)) /
                     cv::countNonZero(r.mask | truth);
  EXPECT_GT(iou, 0.97);
}

TEST(SpecimenMask, RejectsShadowAndBackgroundDrift) {
  const Scene s = MakeScene();
  const MaskResult r =
      ComputeSpecimenMask(s.image, cv::Mat(), cv::Mat(), MaskOptions());
  // Shadow pixels more than 3 pixels from the body and leg.
  cv::Mat near;
  cv::dilate(s.body | s.leg, near, cv::Mat(), cv::Point(-1, -1), 3);
  const cv::Mat shadow = s.shadow & ~near;
  ASSERT_GT(cv::countNonZero(shadow), 300);
  EXPECT_LT(Recall(r.mask, shadow), 0.1);
  // Background away from every part.
  cv::Mat specimen = s.body | s.leg | s.antenna | s.wing;
  cv::dilate(specimen, specimen, cv::Mat(), cv::Point(-1, -1), 3);
  const cv::Mat background = ~specimen & ~s.shadow;
  EXPECT_LT(Recall(r.mask, background), 0.005);
}

// A fused view keeps some of a part's defocus blur around it where another
// part stood close at another depth (no slice was free of both). The
// stacking knows that some slice showed those pixels as plain background:
// its cleanest-slice map turns the haze back into background, while the
// body and a thin leg, which no slice shows as background, stay.
TEST(SpecimenMask, HazeThatSomeSliceShowsAsBackgroundIsCut) {
  cv::Mat f = Background();
  cv::Mat body(kSize, CV_8U, cv::Scalar(0)), leg(kSize, CV_8U, cv::Scalar(0));
  cv::circle(body, cv::Point(100, 90), 30, 255, cv::FILLED);
  cv::line(leg, cv::Point(125, 105), cv::Point(220, 160), 255, 1, cv::LINE_8);
  // The haze: the body's blur (sigma 5 px), up to 40 grey levels, outside it.
  cv::Mat blur;
  body.convertTo(blur, CV_32F, 40.0 / 255);
  cv::GaussianBlur(blur, blur, cv::Size(), 5);
  for (int y = 0; y < kSize.height; ++y)
    for (int x = 0; x < kSize.width; ++x)
      f.at<cv::Vec3f>(y, x) -= cv::Vec3f::all(blur.at<float>(y, x));
  f.setTo(cv::Scalar(40, 60, 80), body);
  f.setTo(cv::Scalar(50, 60, 70), leg);
  const cv::Mat haze = (blur > 10.0f) & ~body & ~leg;
  ASSERT_GT(cv::countNonZero(haze), 300);
  // Cleanest slice: background within a grey level, except the parts (a
  // thin leg washes out in far slices, but not down to the background).
  cv::Mat clean(kSize, CV_32F, cv::Scalar(0.8));
  clean.setTo(120, body);
  clean.setTo(25, leg);

  const cv::Mat image = Finish(f);
  const MaskResult plain =
      ComputeSpecimenMask(image, cv::Mat(), cv::Mat(), MaskOptions());
  EXPECT_GT(Recall(plain.mask, haze), 0.5);  // the haze joins the body
  const MaskResult cut =
      ComputeSpecimenMask(image, cv::Mat(), cv::Mat(), MaskOptions(), clean);
  EXPECT_LT(Recall(cut.mask, haze), 0.05);
  EXPECT_GT(cut.haze_pixels, 300);
  EXPECT_GT(Recall(cut.mask, body), 0.99);
  EXPECT_GT(Recall(cut.mask, leg), 0.9);
  MaskOptions off;
  off.clean_background_distance = 0;
  const MaskResult kept =
      ComputeSpecimenMask(image, cv::Mat(), cv::Mat(), off, clean);
  EXPECT_EQ(cv::countNonZero(kept.mask != plain.mask), 0);
  EXPECT_THROW(ComputeSpecimenMask(image, cv::Mat(), cv::Mat(), MaskOptions(),
                                   cv::Mat(10, 10, CV_32F)),
               Error);
}

// Two legs below a body, at depths 10 slices apart, with the blur of both
// over the gap between them: every slice keeps one leg's blur there, so
// the cleanest-slice map cannot cut it (beside one leg alone the slice in
// focus shows the background clean, and that test cuts it). The slice map
// says the parts that outshine the gap lie at different depths.
TEST(SpecimenMask, HazeBetweenPartsAtDifferentDepthsIsPeeled) {
  cv::Mat f = Background();
  cv::Mat body(kSize, CV_8U, cv::Scalar(0));
  cv::Mat leg_a(kSize, CV_8U, cv::Scalar(0)), leg_b = leg_a.clone();
  cv::circle(body, cv::Point(120, 45), 25, 255, cv::FILLED);
  const cv::Point a0(114, 68), a1(110, 175), b0(126, 68), b1(130, 175);
  cv::line(leg_a, a0, a1, 255, 3);
  cv::line(leg_b, b0, b1, 255, 3);
  const cv::Mat legs = leg_a | leg_b;
  cv::Mat blur;
  legs.convertTo(blur, CV_32F, 1.0 / 255);
  cv::GaussianBlur(blur, blur, cv::Size(), 3);
  double peak = 0;
  cv::minMaxLoc(blur, nullptr, &peak);
  const cv::Mat haze_level = blur * (45.0 / peak);  // grey levels
  for (int y = 0; y < kSize.height; ++y)
    for (int x = 0; x < kSize.width; ++x)
      f.at<cv::Vec3f>(y, x) -= cv::Vec3f::all(haze_level.at<float>(y, x));
  f.setTo(cv::Scalar(40, 60, 80), body);
  f.setTo(cv::Scalar(50, 60, 70), legs);
  // The haze that no slice clears: within 8 pixels of both legs.
  cv::Mat to_a, to_b;
  cv::distanceTransform(~leg_a, to_a, cv::DIST_L2, 5);
  cv::distanceTransform(~leg_b, to_b, cv::DIST_L2, 5);
  const cv::Mat haze = (haze_level > 10.0f) & ~legs & ~body;
  const cv::Mat gap = haze & (to_a <= 8.0f) & (to_b <= 8.0f);
  ASSERT_GT(cv::countNonZero(gap), 200);
  // Cleanest slice: the gap's haze stays (80 %); beside one leg it is gone.
  cv::Mat clean(kSize, CV_32F, cv::Scalar(0.8));
  cv::Mat gap_clean = haze_level * 0.8;
  gap_clean.copyTo(clean, gap);
  clean.setTo(120, body);
  clean.setTo(40, legs);
  cv::Mat depth(kSize, CV_32F, cv::Scalar(9));  // filled in by the fusion
  depth.setTo(10, body);
  depth.setTo(4, leg_a);
  depth.setTo(14, leg_b);

  const cv::Mat image = Finish(f);
  const MaskOptions options;
  const MaskResult plain =
      ComputeSpecimenMask(image, cv::Mat(), cv::Mat(), options, clean);
  EXPECT_GT(Recall(plain.mask, gap), 0.5);  // the gap joins the legs
  EXPECT_LT(Recall(plain.mask, haze & ~gap), 0.1);
  const MaskResult cut =
      ComputeSpecimenMask(image, cv::Mat(), cv::Mat(), options, clean, depth);
  EXPECT_LT(Recall(cut.mask, gap), 0.1);
  EXPECT_GT(cut.depth_haze_pixels, cv::countNonZero(gap) / 2);
  EXPECT_GT(Recall(cut.mask, legs), 0.98);
  EXPECT_GT(Recall(cut.mask, body), 0.99);
  // Feet joined, and the gap between the legs darker (a third part's blur
  // too): it is a tinted hole, filled, and peeled from inside.
  cv::Mat between(kSize, CV_8U, cv::Scalar(0));
  const std::vector<cv::Point> quad = {a0, b0, b1, a1};
  cv::fillConvexPoly(between, quad, 255);
  between &= ~legs & ~body;
  cv::Mat joined = f.clone(), joined_clean = clean.clone();
  for (int y = 0; y < kSize.height; ++y)
    for (int x = 0; x < kSize.width; ++x)
      if (between.at<uchar>(y, x)) {
        joined.at<cv::Vec3f>(y, x) -= cv::Vec3f::all(12);
        joined_clean.at<float>(y, x) = 0.8f * (haze_level.at<float>(y, x) + 12);
      }
  const cv::Point foot(0, 3);
  cv::line(joined, a1 - foot, b1 - foot, cv::Scalar(50, 60, 70), 3);
  cv::line(joined_clean, a1 - foot, b1 - foot, cv::Scalar(40), 3);
  cv::Mat joined_depth = depth.clone();
  cv::line(joined_depth, a1 - foot, b1 - foot, cv::Scalar(14), 3);
  const cv::Mat closed_gap = between & (to_a <= 8.0f) & (to_b <= 8.0f);
  const MaskResult closed =
      ComputeSpecimenMask(Finish(joined), cv::Mat(), cv::Mat(), options,
                          joined_clean, joined_depth);
  EXPECT_GT(closed.holes_filled, 0);
  EXPECT_LT(Recall(closed.mask, closed_gap), 0.1);
  EXPECT_GT(Recall(closed.mask, legs), 0.98);
  // The same parts at one depth: then the gap is not haze.
  const MaskResult flat =
      ComputeSpecimenMask(image, cv::Mat(), cv::Mat(), options, clean,
                          cv::Mat(kSize, CV_32F, cv::Scalar(10)));
  EXPECT_GT(Recall(flat.mask, gap), 0.5);
  EXPECT_THROW(ComputeSpecimenMask(image, cv::Mat(), cv::Mat(), options, clean,
                                   cv::Mat(10, 10, CV_32F)),
               Error);
}

// A faint membrane (7 grey levels) between veins: its cleanest slice is
// within the haze test's 8 grey levels of the background, so without depth
// it is cut as haze. Veins all at one depth cannot haze the cells between
// them (the slice in focus would show a gap clean): a membrane.
TEST(SpecimenMask, FaintMembraneBetweenVeinsAtOneDepthStays) {
  cv::Mat f = Background();
  cv::Mat wing(kSize, CV_8U, cv::Scalar(0)), veins = wing.clone();
  const cv::Point centre(120, 90);
  const cv::Size axes(50, 25);
  cv::ellipse(wing, centre, axes, 0, 0, 360, 255, cv::FILLED);
  cv::ellipse(veins, centre, axes, 0, 0, 360, 255, 1, cv::LINE_8);
  for (int x = 84; x <= 156; x += 18) {
    cv::line(veins, cv::Point(x, 60), cv::Point(x, 120), 255, 1);
  }
  cv::line(veins, cv::Point(65, 90), cv::Point(175, 90), 255, 1);
  veins &= wing;
  const cv::Mat membrane = wing & ~veins;
  cv::Mat tinted = f - cv::Scalar(7, 7, 7);
  tinted.copyTo(f, membrane);
  f.setTo(cv::Scalar(70, 75, 85), veins);
  cv::Mat clean(kSize, CV_32F, cv::Scalar(0.8));
  clean.setTo(4, membrane);
  clean.setTo(30, veins);

  const cv::Mat image = Finish(f);
  const MaskResult no_depth =
      ComputeSpecimenMask(image, cv::Mat(), cv::Mat(), MaskOptions(), clean);
  EXPECT_LT(Recall(no_depth.mask, membrane), 0.3);
  const MaskResult with_depth =
      ComputeSpecimenMask(image, cv::Mat(), cv::Mat(), MaskOptions(), clean,
                          cv::Mat(kSize, CV_32F, cv::Scalar(10)));
  EXPECT_GT(Recall(with_depth.mask, membrane), 0.95);
  EXPECT_GT(Recall(with_depth.mask, veins), 0.95);
  EXPECT_LT(Recall(with_depth.mask, ~wing), 0.005);
}

TEST(SpecimenMask, EmptyBackgroundShotAlsoWorks) {
  const Scene s = MakeScene();
  const cv::Mat empty = Finish(Background() * 1.05);  // brighter exposure
  const MaskResult r =
      ComputeSpecimenMask(s.image, cv::Mat(), empty, MaskOptions());
  EXPECT_GT(Recall(r.mask, s.leg), 0.9);
  EXPECT_GT(Recall(r.mask, s.body), 0.99);
}

TEST(SpecimenMask, AnAllBackgroundViewIsAnError) {
  const cv::Mat empty = Finish(Background());
  EXPECT_THROW(ComputeSpecimenMask(empty, cv::Mat(), cv::Mat(), MaskOptions()),
               Error);
}

TEST(SpecimenMask, RejectsBadOptionsAndMismatchedFocusMaps) {
  MaskOptions options;
  options.grow_distance = 10;  // above seed_distance
  std::string error;
  EXPECT_FALSE(options.Check(&error));
  EXPECT_NE(error.find("grow-distance"), std::string::npos);
  const Scene s = MakeScene();
  EXPECT_THROW(ComputeSpecimenMask(s.image, cv::Mat(10, 10, CV_32F), cv::Mat(),
                                   MaskOptions()),
               Error);
}

}  // namespace
}  // namespace ento3d
