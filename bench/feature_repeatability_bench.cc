// feature_repeatability_bench: the mobile-phone SfM paper's evaluation of
// feature sets, in one table. For each detector (FAST, Shi-Tomasi, our
// Hessian, SIFT) and each mixed set (the same with HOG appended): the
// repeatability and the matching score (sfm/feature_repeatability.h) under
// scale, rotation and blur of one image, and on a sequence (`ento3d sfm`'s
// image-queue SfM with the given calibration) the registered images, the
// 3D inlier points, the mean rotation error after Sim3 alignment and the
// time. Repeatability does not depend on the descriptor, so a mixed set
// shows its detector's.
//
//   feature_repeatability_bench [--image FILE] [--sequence DIR]
//                               [--no-sequence] [--max-features 4000]
//                               [--tolerance 2] [--runs 1]
// Defaults: the first Kermit image and templeRing from ENTO3D_DATASETS_DIR;
// without the datasets it says so and measures nothing.
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "bench/bench_cli.h"
#include "bench/bench_util.h"
#include "bench/sequence_dataset.h"
#include "core/image_io.h"
#include "sfm/feature_repeatability.h"
#include "sfm/sequence_sfm.h"
#include "synth/pose_metrics.h"

using ento3d::bench::Median;
using ento3d::bench::SecondsSince;

namespace fs = std::filesystem;
using namespace ento3d;

namespace {

using Clock = std::chrono::steady_clock;

struct Args {
  fs::path image = ENTO3D_DATASETS_DIR "/sfm/kermit/kermit000.jpg";
  fs::path sequence = ENTO3D_DATASETS_DIR "/middlebury/templeRing";
  bool run_sequence = true;
  int max_features = 4000;
  double tolerance_px = 2.0;
  int runs = 1;
};

struct Change {
  ImageChange kind;
  double amount;
  std::string label;
};

const std::vector<Change>& Changes() {
  static const std::vector<Change> changes = {
      {ImageChange::kScale, 0.5, "s0.5"},  {ImageChange::kScale, 0.75, "s0.75"},
      {ImageChange::kScale, 1.5, "s1.5"},  {ImageChange::kRotation, 15, "r15"},
      {ImageChange::kRotation, 45, "r45"}, {ImageChange::kRotation, 90, "r90"},
      {ImageChange::kBlur, 1, "b1"},       {ImageChange::kBlur, 2, "b2"},
      {ImageChange::kBlur, 4, "b4"}};
  return changes;
}

struct FeatureSet {
  FeatureDetector detector;
  bool hog;
  std::string Name() const {
    return FeatureDetectorName(detector) + (hog ? "+hog" : "");
  }
};

struct SetRow {
  std::string name;
  int points = 0;  // detected in the original image
  double detect_s = 0;
  std::vector<double> repeatability, matching;  // per change
  // On the sequence.
  size_t images = 0, registered = 0, points3d = 0;
  double reprojection_px = NAN, rotation_mean_deg = NAN, sequence_s = NAN;
};

void AddFlags(CLI::App& app, Args* args) {
  app.add_option("--image", args->image,
                 "Image whose scaled, rotated and blurred copies are scored")
      ->type_name("FILE")
      ->capture_default_str();
  app.add_option("--sequence", args->sequence,
                 "Calibrated sequence run through `ento3d sfm`'s image-queue "
                 "SfM with the given calibration")
      ->type_name("DIR")
      ->capture_default_str();
  bench::AddOffFlag(app, "--no-sequence", &args->run_sequence,
                    "Score the image only, without the sequence");
  app.add_option("--max-features", args->max_features,
                 "Most features per image")
      ->capture_default_str();
  app.add_option("--tolerance", args->tolerance_px,
                 "A point is repeated within this many pixels")
      ->capture_default_str();
  bench::AddRunsFlag(app, &args->runs);
}

void ScoreImage(const cv::Mat& image, const FeatureSet& set, const Args& args,
                SetRow* row) {
  FeatureOptions options;
  options.detector = set.detector;
  options.add_hog = set.hog;
  options.max_features = args.max_features;
  std::vector<double> times;
  ImageFeatures original;
  for (int r = 0; r < args.runs; ++r) {
    const Clock::time_point start = Clock::now();
    original = DetectFeatures(image, options);
    times.push_back(SecondsSince(start));
  }
  row->detect_s = Median(times);
  row->points = static_cast<int>(original.keypoints.size());
  RepeatabilityOptions scoring;
  scoring.tolerance_px = args.tolerance_px;
  for (const Change& c : Changes()) {
    const ChangedImage changed = ChangeImage(image, c.kind, c.amount);
    const RepeatabilityScores s = MeasureRepeatability(
        original, image.size(), DetectFeatures(changed.image, options),
        changed.image.size(), changed.changed_from_original, scoring);
    row->repeatability.push_back(s.repeatability);
    row->matching.push_back(s.matching_score);
  }
}

void ScoreSequence(const bench::SequenceDataset& dataset, const FeatureSet& set,
                   const Args& args, SetRow* row) {
  SequenceSfmOptions options;
  options.features.detector = set.detector;
  options.features.add_hog = set.hog;
  options.features.max_features = args.max_features;
  const Camera camera = dataset.truth->cameras().begin()->second;
  std::vector<double> times;
  row->images = dataset.images.size();
  for (int r = 0; r < args.runs; ++r) {
    const Clock::time_point start = Clock::now();
    const SequenceSfmSummary summary =
        RunSequenceSfm(dataset.images, dataset.root, &camera, options);
    times.push_back(SecondsSince(start));
    if (summary.sfm.parts.empty()) continue;
    const Reconstruction* largest = &summary.sfm.parts[0].reconstruction;
    for (const SfmPart& part : summary.sfm.parts) {
      if (part.reconstruction.images().size() > largest->images().size()) {
        largest = &part.reconstruction;
      }
    }
    Reconstruction model = *largest;
    row->reprojection_px = model.UpdateReprojectionErrors();
    row->registered = model.images().size();
    row->points3d = model.points3D().size();
    if (model.images().size() >= 3) {
      PoseMetricsOptions metrics;
      metrics.align = true;
      row->rotation_mean_deg =
          EvaluatePoses(model, *dataset.truth, {}, metrics).rotation_deg.mean;
    }
  }
  row->sequence_s = Median(times);
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  CLI::App app{
      "The mobile-phone SfM paper's evaluation of feature sets in one table: "
      "per detector (FAST, Shi-Tomasi, Hessian, SIFT, VLFeat SIFT), alone "
      "and with HOG appended, the repeatability and matching score under "
      "scale, rotation and blur of one image, and on a calibrated sequence "
      "the registered images, 3D points, mean rotation error after Sim3 "
      "alignment and the time. Without the datasets it says so and measures "
      "nothing.",
      "feature_repeatability_bench"};
  bench::SetUpApp(app);
  AddFlags(app, &args);
  if (const std::optional<int> done = bench::Parse(app, argc, argv))
    return *done;
  try {
    if (!fs::exists(args.image)) {
      std::printf("image %s absent (no datasets); nothing to measure\n",
                  args.image.c_str());
      return 0;
    }
    const cv::Mat image = ReadImage(args.image, ImageReadMode::kGray);
    std::unique_ptr<bench::SequenceDataset> dataset;
    if (args.run_sequence && fs::is_directory(args.sequence)) {
      dataset = std::make_unique<bench::SequenceDataset>(
          bench::LoadSequenceDataset(args.sequence, {}, true));
    } else if (args.run_sequence) {
      std::printf("sequence %s absent; image columns only\n",
                  args.sequence.c_str());
    }
    std::vector<SetRow> rows;
    for (FeatureDetector detector :
         {FeatureDetector::kFast, FeatureDetector::kShiTomasi,
          FeatureDetector::kHessian, FeatureDetector::kSift,
          FeatureDetector::kVlfeatSift}) {
      for (bool hog : {false, true}) {
        const FeatureSet set{detector, hog};
        SetRow row;
        row.name = set.Name();
        std::fprintf(stderr, "feature set %s ...\n", row.name.c_str());
        ScoreImage(image, set, args, &row);
        if (dataset) ScoreSequence(*dataset, set, args, &row);
        rows.push_back(row);
      }
    }

    std::printf("\nimage: %s (%dx%d); tolerance %.1f px; at most %d points\n",
                args.image.c_str(), image.cols, image.rows, args.tolerance_px,
                args.max_features);
    std::printf(
        "repeatability (R) and matching score (M) per change: scale "
        "s, rotation r (deg), blur b (sigma px)\n\n| feature set | "
        "points | detect s |");
    for (const Change& c : Changes()) std::printf(" R %s |", c.label.c_str());
    for (const Change& c : Changes()) std::printf(" M %s |", c.label.c_str());
    if (dataset) {
      std::printf(
          " registered | 3D points | reproj px | rot mean deg | "
          "sequence s |");
    }
    std::printf("\n|---|---|---|");
    for (size_t i = 0; i < 2 * Changes().size(); ++i) std::printf("---|");
    if (dataset) std::printf("---|---|---|---|---|");
    std::printf("\n");
    for (const SetRow& r : rows) {
      std::printf("| %s | %d | %.3f |", r.name.c_str(), r.points, r.detect_s);
      for (double v : r.repeatability) std::printf(" %.3f |", v);
      for (double v : r.matching) std::printf(" %.3f |", v);
      if (dataset) {
        std::printf(" %zu/%zu | %zu | %.3f | %.3f | %.1f |", r.registered,
                    r.images, r.points3d, r.reprojection_px,
                    r.rotation_mean_deg, r.sequence_s);
      }
      std::printf("\n");
    }
    if (dataset) {
      std::printf("\nsequence: %s (%zu images, given calibration)\n",
                  args.sequence.c_str(), dataset->images.size());
    }
    std::printf("cores: %u; times are medians of %d run(s)\n",
                std::thread::hardware_concurrency(), args.runs);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "feature_repeatability_bench: %s\n", e.what());
    return 2;
  }
  return 0;
}
