#include "bench/sequence_dataset.h"

#include <algorithm>
#include <string>

#include "colmap_bridge/middlebury.h"
#include "core/error.h"
#include "core/image_io.h"
#include "synth/truth_io.h"

namespace fs = std::filesystem;

namespace ento3d::bench {

SequenceDataset LoadSequenceDataset(const fs::path& folder, fs::path par,
                                    bool with_truth) {
  SequenceDataset dataset;
  const fs::path poses = folder / "truth" / "poses.json";
  const bool synthetic =
      fs::exists(poses) && fs::is_directory(folder / "images");
  dataset.root = synthetic ? folder / "images" : folder;
  for (const auto& entry : fs::directory_iterator(dataset.root)) {
    const std::string ext = entry.path().extension().string();
    if (ext == ".png" || ext == ".jpg" || ext == ".JPG") {
      dataset.images.push_back(entry.path());
    }
  }
  std::sort(dataset.images.begin(), dataset.images.end());
  Require(!dataset.images.empty(), dataset.root.string(),
          ": no .png or .jpg images");
  if (!with_truth) return dataset;
  if (synthetic) {
    dataset.truth = std::make_unique<Reconstruction>(ReadPosesJson(poses));
    return dataset;
  }
  if (par.empty()) {
    for (const auto& entry : fs::directory_iterator(folder)) {
      if (entry.path().string().find("_par.txt") != std::string::npos) {
        par = entry.path();
      }
    }
  }
  Require(!par.empty(), folder.string(),
          ": no *_par.txt calibration (pass --no-truth for sets without one)");
  MiddleburyOptions middlebury;
  const cv::Mat first = ReadImage(dataset.images.front(), ImageReadMode::kGray);
  middlebury.width = first.cols;
  middlebury.height = first.rows;
  middlebury.scale = 1000;  // metres to mm, for the centre errors
  dataset.truth =
      std::make_unique<Reconstruction>(ReadMiddleburyPar(par, middlebury));
  return dataset;
}

}  // namespace ento3d::bench
