// An image sequence for the SfM benchmarks: its image files in name order
// and, for a Middlebury set, the given calibration as the truth.
#pragma once

#include <filesystem>
#include <memory>
#include <vector>

#include "core/reconstruction.h"

namespace ento3d::bench {

struct SequenceDataset {
  std::vector<std::filesystem::path> images;  // .png / .jpg, sorted
  // The *_par.txt calibration (millimetres), or null without truth.
  std::unique_ptr<Reconstruction> truth;
};

// `par`: the calibration file, empty for the folder's *_par.txt. Throws
// Error when the folder has no images or (with_truth) no calibration.
SequenceDataset LoadSequenceDataset(const std::filesystem::path& folder,
                                    std::filesystem::path par, bool with_truth);

}  // namespace ento3d::bench
