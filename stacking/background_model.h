// The background's colour across the frame: a smooth polynomial per channel
// fitted robustly first to the flat pixels of the image border that have
// its dominant colour (where the specimen is not, even when it touches the
// frame), then to every pixel that this fit calls background, so that
// colour drift and vignetting across the frame are modelled, not mistaken
// for the specimen. A second flat border colour gets a field of its own.
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "core/option_set.h"

namespace ento3d {

struct BackgroundModelOptions {
  // Total degree of the polynomial in x and y (2: a tilt and a bowl; 4 also
  // follows a lens's vignetting falloff).
  int degree = 4;
  // Width of the border band the first fit uses, as a fraction of the short
  // side.
  double border_fraction = 0.08;
  // Width of the down-sampled image the fit runs on, in pixels.
  int fit_width = 256;
  // Refits on the whole frame's background pixels.
  int refits = 2;
  // The background is seeded from the flat border pixels of its dominant
  // colour; a second colour holding at least this share of them (a table
  // before a dark backdrop) gets a field of its own, and each pixel is
  // compared with the nearer field.
  double second_mode_share = 0.2;

  bool Check(std::string* error) const;
};

// Its fields, declared once (core/option_set.h): the flags of `ento3d
// mask`, its rig.yaml keys and its ranges.
void DescribeOptions(OptionSet<BackgroundModelOptions>* set);

struct BackgroundModel {
  cv::Mat colour;         // CV_32FC3 background colour per pixel (full size)
  cv::Vec3d noise_sigma;  // per channel residual sigma at full resolution
  double background_fraction = 0;  // pixels used by the last fit
};

// `image`: CV_8UC3. `empty_shot`: optional CV_8UC3 photograph of the empty
// background (same size), used in place of the polynomial after matching
// its gain to the image's border. Throws Error for mismatched sizes.
BackgroundModel FitBackgroundModel(const cv::Mat& image,
                                   const cv::Mat& empty_shot,
                                   const BackgroundModelOptions& options);

}  // namespace ento3d
