// Step 1-5 of the reference method for one (reference, neighbour) pair: for
// every reference pixel, walk the epipolar line in the neighbour at about one
// pixel per depth sample, compare DAISY descriptors, keep the best depth if
// it is unambiguous (best/second-best score ratio), refine it to sub-sample
// precision.
#pragma once

#include <opencv2/core.hpp>

#include "daisy_mvs/daisy_descriptor.h"
#include "daisy_mvs/mvs_options.h"
#include "daisy_mvs/mvs_view.h"

namespace ento3d {

// Maps at the reference's strided resolution: map pixel (c, r) is image
// pixel (c * stride, r * stride), whose centre is at (+0.5, +0.5).
struct PairDepth {
  cv::Mat depth;  // CV_32F, depth along the reference's optical axis; 0 = none
  cv::Mat ratio;  // CV_32F, best / second-best score where depth > 0
};

struct PairMatchStats {
  long pixels = 0;           // reference pixels tried
  long pixels_in_range = 0;  // of which the depth range was not empty
  long accepted = 0;         // with an unambiguous best depth
  long samples = 0;          // descriptor comparisons
  long carved = 0;           // samples outside the hull, not compared
};

// The visual hull as a bound on the depth search: views far from the
// reference (about 90 degrees) whose dilated masks a sample's point must
// project into, all but `allowed_misses` of them. A point off the image of
// a view counts as inside (the view says nothing there). A thin part's
// true depth is inside every mask; most of a ray's samples are not, and a
// wrong match there can neither win nor, as the second best, veto the
// right one.
// A view's dilated mask pooled to at most kHullMaskMaxWidth pixels wide
// (a coarse pixel is inside where any of its pixels is): looser by a few
// pixels, and small enough to stay in cache, since every depth sample looks
// it up in each carving view.
constexpr int kHullMaskMaxWidth = 700;
cv::Mat HullMask(const cv::Mat& dilated_mask);

struct SearchCarving {
  struct View {
    const MvsView* view = nullptr;
    const cv::Mat* mask = nullptr;    // HullMask of the view
    double scale_x = 1, scale_y = 1;  // image pixels to mask pixels
    bool linear = false;              // no distortion: mask pixels from k
    Eigen::Matrix3d k = Eigen::Matrix3d::Identity();  // scale included
  };
  std::vector<View> views;
  int allowed_misses = 0;

  // `hull_mask`: the view's HullMask (kept by the caller).
  void Add(const MvsView& view, const cv::Mat& hull_mask);

  // One reference ray (origin + depth * direction, world) in every view:
  // for a distortion-free camera its homogeneous pixel is linear in depth,
  // so a sample costs three multiply-adds and a division per view.
  struct Ray {
    Eigen::Vector3d origin, direction;
    std::vector<Eigen::Vector3d> pixel_origin, pixel_direction;
  };

  bool empty() const { return views.empty(); }
  void Prepare(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
               Ray* ray) const;
  bool Inside(const Ray& ray, double depth) const;
  bool Inside(const Eigen::Vector3d& world_point) const;
};

// `ref_mask` (CV_8UC1, the reference image's size, dilated) selects the
// pixels to match; `ref_desc` must hold their descriptors and `nbr_desc`
// those of the neighbour's dilated mask; `carving` may be empty.
PairDepth MatchPair(const MvsView& ref, const DenseDaisy& ref_desc,
                    const cv::Mat& ref_mask, const MvsView& neighbour,
                    const DenseDaisy& nbr_desc, const BoundingSphere& sphere,
                    const SearchCarving& carving,
                    const DaisyMvsOptions& options, PairMatchStats* stats);

// The depth range [near, far] of a ray from `centre` along `direction`
// (whose camera-z component is 1, so the parameter is depth) through the
// sphere; false when it misses or lies behind.
bool RayDepthRange(const Eigen::Vector3d& centre,
                   const Eigen::Vector3d& direction,
                   const BoundingSphere& sphere, double* near_depth,
                   double* far_depth);

// Vertex of the parabola through three equally spaced values, in units of
// their spacing from the middle one, within [-0.5, 0.5]; 0 when flat.
double ParabolaOffset(double before, double middle, double after);

}  // namespace ento3d
