// An image sequence for the SfM benchmarks: its image files in name order
// and the truth where there is one: a Middlebury set's given calibration,
// or a synthetic specimen folder's (ento3d synth --slices 1) true poses.
#pragma once

#include <filesystem>
#include <memory>
#include <vector>

#include "core/reconstruction.h"

namespace ento3d::bench {

struct SequenceDataset {
  std::vector<std::filesystem::path> images;  // .png / .jpg, sorted
  std::filesystem::path root;  // the images' folder (names are relative)
  // The *_par.txt calibration (millimetres), or null without truth.
  std::unique_ptr<Reconstruction> truth;
};

// `folder`: images with a *_par.txt (or `par`, the calibration file), or a
// synthetic specimen folder (images/ and truth/poses.json). Throws Error
// when the folder has no images or (with_truth) no calibration.
SequenceDataset LoadSequenceDataset(const std::filesystem::path& folder,
                                    std::filesystem::path par, bool with_truth);

}  // namespace ento3d::bench
