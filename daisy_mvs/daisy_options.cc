#include "daisy_mvs/daisy_options.h"

#include <algorithm>
#include <cmath>

namespace ento3d {

int DaisyOptions::KernelRadius(double sigma) const {
  if (sigma <= 0) return 0;
  return std::max(1, static_cast<int>(std::ceil(kernel_truncation * sigma)));
}

int DaisyOptions::SupportRadius() const {
  // Ring offset + smoothing kernel + the central-difference gradient +
  // pre-smoothing.
  return radius + KernelRadius(RingSigma(rings)) + 1 +
         KernelRadius(pre_smoothing_sigma);
}

void DescribeOptions(OptionSet<DaisyOptions>* set) {
  using O = DaisyOptions;
  set->Add("radius", &O::radius,
           "Radius of the DAISY descriptor's outermost ring, in pixels")
      .AtLeast(1);
  set->Add("rings", &O::rings, "Rings of histograms around the centre (Q)")
      .AtLeast(1);
  set->Add("ring-samples", &O::ring_samples, "Histograms on each ring (T)")
      .AtLeast(1);
  set->Add("orientations", &O::orientations,
           "Gradient orientation bins of each histogram (H)")
      .Range(2, 32);
  set->Add("pre-smoothing-sigma", &O::pre_smoothing_sigma,
           "Sigma of the Gaussian blur before the gradients, in pixels (0 = "
           "off)")
      .AtLeast(0);
  set->Add("kernel-truncation", &O::kernel_truncation,
           "Gaussian kernels are cut off at this many sigmas")
      .AtLeast(1);
  set->Add("min-histogram-norm", &O::min_histogram_norm,
           "Histograms with a smaller L2 norm are left at zero (flat regions)")
      .AtLeast(0);
  set->Add("tile-size", &O::tile_size,
           "Side of the square tiles dense descriptors are computed in, in "
           "pixels (bounds memory)")
      .AtLeast(16);
}

bool DaisyOptions::Check(std::string* error) const {
  return CheckDeclaredRanges(*this, error);
}

}  // namespace ento3d
