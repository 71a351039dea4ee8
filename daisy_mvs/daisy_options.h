// Parameters of the DAISY descriptor (Tola, Lepetit, Fua, PAMI 2010), with
// the common values of Tola's library as defaults (docs/methods.md §1).
#pragma once

#include <string>

#include "core/option_set.h"

namespace ento3d {

struct DaisyOptions {
  // Radius of the outermost ring, in pixels.
  int radius = 15;
  // Number of rings (Q).
  int rings = 3;
  // Samples per ring (T).
  int ring_samples = 8;
  // Gradient orientation bins (H).
  int orientations = 8;
  // Gaussian smoothing of the image before the gradients, in pixels (0 off).
  double pre_smoothing_sigma = 0.5;
  // Kernels are truncated at this many standard deviations.
  double kernel_truncation = 3.0;
  // A histogram with an L2 norm below this is left at zero (flat regions).
  float min_histogram_norm = 1e-6f;

  // Dense computation works on square tiles of this many pixels (plus a
  // margin), bounding memory: 24 layers of a 512-pixel tile take ~30 MB
  // per thread.
  int tile_size = 512;

  // (rings * ring_samples + 1) * orientations: 200 with the defaults.
  int DescriptorSize() const {
    return (rings * ring_samples + 1) * orientations;
  }
  int NumHistograms() const { return rings * ring_samples + 1; }
  // Radius of the ring `ring` (1-based) and the Gaussian that smooths it:
  // ring l sits at R*l/Q and is smoothed with sigma R*l/(2Q). The centre uses
  // the first ring's sigma.
  double RingRadius(int ring) const {
    return radius * static_cast<double>(ring) / rings;
  }
  double RingSigma(int ring) const {
    return radius * static_cast<double>(ring) / (2.0 * rings);
  }
  // Half-width of the truncated Gaussian kernel with this sigma.
  int KernelRadius(double sigma) const;
  // How far outside a pixel a descriptor reads the image.
  int SupportRadius() const;

  bool Check(std::string* error) const;
};

// Its fields, declared once (core/option_set.h): the `daisy-*` flags of
// `ento3d densify` (through DaisyMvsOptions), their rig.yaml keys and their
// ranges.
void DescribeOptions(OptionSet<DaisyOptions>* set);

}  // namespace ento3d
