// Dense DAISY multi-view stereo on synthetic specimen folders (written by
// `ento3d synth --slices 1 --with-masks`), with the true poses: accuracy
// (median cloud -> surface distance), precision, completeness and F-score
// at tau = 1 and 2 ground pixels, overall and per part, for tolerant
// carving (the default) and the paper's strict carving; wall time (median
// of --runs), per-stage times, peak memory (getrusage) and the core count.
//   ento3d synth --out /tmp/s1600 --width 1600 --height 1200 --slices 1
//       --with-masks
//   daisy_mvs_bench /tmp/s1600 [--stride N] [--runs R] [--radius PX]
//   [--no-strict]
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "bench/bench_util.h"
#include "core/image_io.h"
#include "core/ply_io.h"
#include "daisy_mvs/daisy_mvs.h"
#include "synth/cloud_metrics.h"
#include "synth/truth_io.h"

using ento3d::bench::Median;
using ento3d::bench::PeakRssMiB;
using ento3d::bench::SecondsSince;

namespace fs = std::filesystem;
using namespace ento3d;

namespace {

// The views of a synthetic folder with its true poses and masks.
std::vector<MvsView> LoadSynthViews(const fs::path& folder) {
  const Reconstruction truth = ReadPosesJson(folder / "truth" / "poses.json");
  std::vector<MvsView> views;
  for (const auto& [id, image] : truth.images()) {
    MvsView view;
    view.image_id = id;
    view.name = fs::path(image.name).stem().string();
    view.image_name = image.name;
    view.camera = truth.camera(image.camera_id);
    view.cam_from_world = image.cam_from_world;
    view.color = ReadImage(folder / "images" / image.name);
    cv::cvtColor(view.color, view.gray, cv::COLOR_BGR2GRAY);
    view.mask = ReadImage(folder / "masks" / (view.name + ".png"),
                          ImageReadMode::kGray);
    views.push_back(std::move(view));
  }
  return views;
}

void PrintScores(const char* carving, const CloudMetrics& metrics,
                 double ground_px_mm) {
  for (const CloudPartMetrics& part : metrics.parts) {
    std::printf("%-8s %-9s %9zu %8.3f", carving, part.name.c_str(),
                part.accuracy.count, part.accuracy.median / ground_px_mm);
    for (const ThresholdScores& s : part.scores)
      std::printf("  %5.3f %5.3f %5.3f", s.precision, s.completeness, s.fscore);
    std::printf("\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: daisy_mvs_bench SYNTH_FOLDER [--stride N] [--runs R] "
                 "[--radius PX] [--no-strict]\n");
    return 2;
  }
  const fs::path folder = argv[1];
  DaisyMvsOptions options;
  options.stride = 2;
  int runs = 1;
  bool strict = true;
  int radius = 0;  // 0: the paper's 15 px scaled to the image width
  for (int i = 2; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--stride") && i + 1 < argc)
      options.stride = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--runs") && i + 1 < argc)
      runs = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--radius") && i + 1 < argc)
      radius = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--no-strict"))
      strict = false;
  }
  try {
    const std::vector<MvsView> views = LoadSynthViews(folder);
    // Default: the library scales the paper's R = 15 px (for 2736 px wide
    // images) to the views' width.
    if (radius > 0) {
      options.daisy.radius = radius;
      options.auto_daisy_radius = false;
    }
    const TriangleMesh mesh = ReadPlyMesh(folder / "truth" / "mesh.ply");
    const double ground_px_mm =
        GroundPixelMm(ReadPosesJson(folder / "truth" / "poses.json"),
                      BoundingBoxCentre(mesh));
    std::vector<double> seconds;
    DaisyMvsResult tolerant;
    for (int r = 0; r < std::max(runs, 1); ++r) {
      const auto start = std::chrono::steady_clock::now();
      tolerant = RunDaisyMvs(views, options);
      seconds.push_back(std::chrono::duration<double>(
                            std::chrono::steady_clock::now() - start)
                            .count());
    }
    std::sort(seconds.begin(), seconds.end());
    const double peak_gb = PeakRssMiB() / 1024.0;
    CloudMetricsOptions metric_options;
    metric_options.thresholds_mm = {1.0 * ground_px_mm, 2.0 * ground_px_mm};

    std::printf(
        "daisy_mvs_bench: %s, %zu views %dx%d, stride %d, DAISY radius %d, "
        "%u cores\n",
        folder.c_str(), views.size(), views[0].gray.cols, views[0].gray.rows,
        options.stride, tolerant.summary.daisy_radius,
        std::thread::hardware_concurrency());
    std::printf(
        "ground pixel %.4f mm; time %.1f s (median of %zu); peak RSS "
        "%.2f GB\n",
        ground_px_mm, seconds[seconds.size() / 2], seconds.size(), peak_gb);
    std::printf("%s", tolerant.summary.Report().c_str());
    std::printf("\n%-8s %-9s %9s %8s  %-17s  %-17s\n", "carving", "part",
                "points", "acc(px)", "tau=1px P/C/F", "tau=2px P/C/F");
    PrintScores("tolerant", EvaluateCloud(tolerant.fused, mesh, metric_options),
                ground_px_mm);
    if (strict) {
      DaisyMvsOptions strict_options = options;
      strict_options.allowed_mask_misses = 0;
      const PointCloud strict_cloud =
          FuseViewDepths(views, tolerant.depths, strict_options);
      PrintScores("strict", EvaluateCloud(strict_cloud, mesh, metric_options),
                  ground_px_mm);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "daisy_mvs_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
