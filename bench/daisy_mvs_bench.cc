// Dense DAISY multi-view stereo on synthetic specimen folders (written by
// `ento3d synth --slices 1 --with-masks`), with the true poses: accuracy
// (median cloud -> surface distance), precision, completeness and F-score
// at tau = 1 and 2 ground pixels, overall and per part, for tolerant
// carving (the default) and the paper's strict carving; wall time (median
// of --runs), per-stage times, peak memory (getrusage) and the core count.
//   ento3d synth --out /tmp/s1600 --width 1600 --height 1200 --slices 1
//       --with-masks
//   daisy_mvs_bench /tmp/s1600 [--runs R] [--radius PX] [--no-strict]
//   [--no-fill] [--no-hmask] [--no-average] [--truth-check] [--truth-only]
//   [--store DIR] [matching flags: those of `ento3d densify`, e.g.
//   --stride N (default 2), --ncc-radius PX, --ncc-search-px PX,
//   --ncc-margin-px PX, --shading-sigma S, --refine-steps N,
//   --carve-views VIEWS, --carve-misses K, --consistency-px PX,
//   --min-consistent PAIRS, --ratio R, --thin-parts RADII, --cross-view N,
//   --cross-view-px PX, --cross-view-views N, --min-texture STD,
//   --ncc-min-texture STD, --ncc-shading-sigma S]
// Also per-view depth errors per part against truth/depth (signed: a bias
// shows there first). --truth-check adds two checks of the render itself:
// that the true depth maps agree across views, and where single-pixel
// photo-consistency is best along the true rays; --truth-only runs only
// those checks.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/imgproc.hpp>

#include "bench/bench_cli.h"
#include "bench/bench_util.h"
#include "cli/option_flags.h"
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

// Per-view depth against the true depth maps (truth/depth/NAME.pfm, at
// full resolution; the strided map's pixel (c, r) is image pixel (c s, r s)):
// the error in ground pixels of the view (depth difference over the pixel's
// footprint depth / focal), per part (truth/labels): signed median (a bias),
// median absolute, the shares within 0.5 and 2 px and signed percentiles.
void PrintDepthErrors(const fs::path& folder, const std::vector<MvsView>& views,
                      const std::vector<ViewDepth>& depths) {
  constexpr int kParts = 5;  // SpecimenPart values; 0 = all
  std::vector<std::vector<double>> errors(kParts);
  for (size_t i = 0; i < views.size(); ++i) {
    const ViewDepth& vd = depths[i];
    if (vd.depth.empty()) continue;
    const fs::path truth_path =
        folder / "truth" / "depth" / (views[i].name + ".pfm");
    const fs::path labels_path =
        folder / "truth" / "labels" / (views[i].name + ".png");
    if (!fs::exists(truth_path) || !fs::exists(labels_path)) return;
    const cv::Mat truth = ReadFloatMap(truth_path);
    const cv::Mat labels = ReadImage(labels_path, ImageReadMode::kGray);
    const double focal = views[i].camera.MeanFocalLength();
    for (int r = 0; r < vd.depth.rows; ++r) {
      for (int c = 0; c < vd.depth.cols; ++c) {
        const float d = vd.depth.at<float>(r, c);
        const int x = c * vd.stride, y = r * vd.stride;
        if (d <= 0 || y >= truth.rows || x >= truth.cols) continue;
        const float t = truth.at<float>(y, x);
        if (t <= 0) continue;
        const double e = (d - t) / (t / focal);
        errors[0].push_back(e);
        const int part = labels.at<uint8_t>(y, x);
        if (part > 0 && part < kParts) errors[part].push_back(e);
      }
    }
  }
  if (errors[0].empty()) return;
  std::printf(
      "\nview depths vs truth, ground px (signed: + = behind the surface)\n"
      "%-9s %8s %8s %8s %7s %7s   signed 5/25/75/95 %%\n",
      "part", "pixels", "signed", "|error|", "<=0.5", "<=2");
  const char* names[kParts] = {"all", "body", "legs", "antennae", "wings"};
  for (int part = 0; part < kParts; ++part) {
    std::vector<double>& e = errors[part];
    if (e.empty()) continue;
    std::sort(e.begin(), e.end());
    std::vector<double> magnitude;
    for (double v : e) magnitude.push_back(std::abs(v));
    const size_t n = e.size();
    auto share = [&](double limit) {
      return std::count_if(magnitude.begin(), magnitude.end(),
                           [&](double m) { return m <= limit; }) /
             static_cast<double>(n);
    };
    auto at = [&](double q) { return e[static_cast<size_t>(q * (n - 1))]; };
    std::printf(
        "%-9s %8zu %+8.3f %8.3f %7.3f %7.3f   %+.2f %+.2f %+.2f %+.2f\n",
        names[part], n, at(0.5), Median(magnitude), share(0.5), share(2.0),
        at(0.05), at(0.25), at(0.75), at(0.95));
  }
}

// Whether the true depth maps agree with each other under the loaded poses:
// view i's true points projected into its first neighbour, against that
// view's true depth there (nearest pixel), signed, in ground px.
void TruthGeometryCheck(const fs::path& folder,
                        const std::vector<MvsView>& views,
                        const BoundingSphere& sphere) {
  std::vector<cv::Mat> truth;
  for (const MvsView& v : views)
    truth.push_back(
        ReadFloatMap(folder / "truth" / "depth" / (v.name + ".pfm")));
  std::vector<double> diff;
  for (size_t i = 0; i < views.size(); ++i) {
    const auto nbrs =
        SelectNeighbours(views, static_cast<int>(i), sphere, 1, 5, 50);
    if (nbrs.empty()) continue;
    const MvsView& a = views[i];
    const MvsView& b = views[nbrs[0]];
    const Rigid3 b_from_a = b.cam_from_world * a.cam_from_world.Inverse();
    for (int y = 0; y < truth[i].rows; y += 3) {
      for (int x = 0; x < truth[i].cols; x += 3) {
        const float d = truth[i].at<float>(y, x);
        if (d <= 0) continue;
        const Eigen::Vector3d p =
            b_from_a *
            (a.camera.RayFromPixel(Eigen::Vector2d(x + 0.5, y + 0.5)) * d);
        const Eigen::Vector2d px = b.camera.ImgFromCam(p.head<2>() / p.z());
        const int u = static_cast<int>(std::floor(px.x())),
                  v = static_cast<int>(std::floor(px.y()));
        if (u < 0 || v < 0 || u >= truth[i].cols || v >= truth[i].rows)
          continue;
        const float db = truth[nbrs[0]].at<float>(v, u);
        if (db <= 0) continue;
        // Depth of b's pixel-centre ray at the same point, vs p.z().
        const double e = (db - p.z()) / (p.z() / b.camera.MeanFocalLength());
        if (std::abs(e) < 3) diff.push_back(e);
      }
    }
  }
  if (diff.empty()) return;
  std::sort(diff.begin(), diff.end());
  std::printf(
      "truth geometry check (%zu points): signed percentiles 10/25/50/75/90 "
      "%+.3f %+.3f %+.3f %+.3f %+.3f gpx\n",
      diff.size(), diff[diff.size() / 10], diff[diff.size() / 4],
      diff[diff.size() / 2], diff[3 * diff.size() / 4],
      diff[9 * diff.size() / 10]);
}

// Single-pixel photo-consistency of the images themselves: the mean squared
// grey difference between a reference pixel and its bilinear projection
// into each neighbour, with the true depth moved by m/4 ground pixels, per
// part, over all pixels and over interior ones (5 x 5 neighbourhoods of one
// part and continuous depth in both views). A minimum off m = 0 over
// interior pixels would mean the renders disagree with their geometry;
// over all pixels it shows how mixed pixels at edges pull toward the back.
void TruthPixelCheck(const fs::path& folder, const std::vector<MvsView>& views,
                     const BoundingSphere& sphere) {
  constexpr int kHalf = 10, kParts = 5;
  std::vector<std::vector<double>> ssd(2 * kParts,
                                       std::vector<double>(2 * kHalf + 1));
  std::vector<long> count(2 * kParts, 0);
  std::vector<cv::Mat> truth, labels, gray;
  for (const MvsView& v : views) {
    truth.push_back(
        ReadFloatMap(folder / "truth" / "depth" / (v.name + ".pfm")));
    labels.push_back(ReadImage(folder / "truth" / "labels" / (v.name + ".png"),
                               ImageReadMode::kGray));
    cv::Mat g;
    v.gray.convertTo(g, CV_32F);
    gray.push_back(g);
  }
  for (size_t i = 0; i < views.size(); ++i) {
    const MvsView& a = views[i];
    const double f = a.camera.MeanFocalLength();
    for (int j :
         SelectNeighbours(views, static_cast<int>(i), sphere, 4, 5, 50)) {
      const MvsView& b = views[j];
      const Rigid3 b_from_a = b.cam_from_world * a.cam_from_world.Inverse();
      const cv::Mat& tb = truth[j];
      for (int y = 2; y + 2 < truth[i].rows; y += 4) {
        for (int x = 2; x + 2 < truth[i].cols; x += 4) {
          const float d = truth[i].at<float>(y, x);
          const int part = labels[i].at<uint8_t>(y, x);
          if (d <= 0 || part <= 0 || part >= kParts) continue;
          const Eigen::Vector3d ray =
              a.camera.RayFromPixel(Eigen::Vector2d(x + 0.5, y + 0.5));
          const Eigen::Vector3d p0 = b_from_a * (ray * d);
          const Eigen::Vector2d q0 = b.camera.ImgFromCam(p0.head<2>() / p0.z());
          const int u = static_cast<int>(q0.x()), v = static_cast<int>(q0.y());
          if (u < 2 || v < 2 || u + 2 >= tb.cols || v + 2 >= tb.rows) continue;
          const double tol = 3 * p0.z() / f;
          if (std::abs(tb.at<float>(v, u) - p0.z()) > tol) continue;  // hidden
          bool interior = true;
          for (int dy = -2; dy <= 2; ++dy) {
            for (int dx = -2; dx <= 2; ++dx) {
              interior &=
                  labels[i].at<uint8_t>(y + dy, x + dx) == part &&
                  std::abs(truth[i].at<float>(y + dy, x + dx) - d) < tol &&
                  std::abs(tb.at<float>(v + dy, u + dx) - tb.at<float>(v, u)) <
                      tol;
            }
          }
          for (int m = -kHalf; m <= kHalf; ++m) {
            const Eigen::Vector3d p =
                b_from_a * (ray * (d * (1 + 0.25 * m / f)));
            const Eigen::Vector2d q = b.camera.ImgFromCam(p.head<2>() / p.z());
            cv::Mat patch;
            cv::getRectSubPix(gray[j], cv::Size(1, 1),
                              cv::Point2f(q.x() - 0.5, q.y() - 0.5), patch);
            const double e = patch.at<float>(0, 0) - gray[i].at<float>(y, x);
            ssd[part][m + kHalf] += e * e;
            if (interior) ssd[kParts + part][m + kHalf] += e * e;
          }
          ++count[part];
          if (interior) ++count[kParts + part];
        }
      }
    }
  }
  const char* names[kParts] = {"", "body", "legs", "antennae", "wings"};
  std::printf(
      "\nphoto-consistency of the images at the true depth + m/4 "
      "ground px (mean squared grey difference, single pixels)\n");
  for (int k = 0; k < 2 * kParts; ++k) {
    if (count[k] == 0) continue;
    const auto best = std::min_element(ssd[k].begin(), ssd[k].end());
    std::printf("  %-8s %-8s %7ld pixels: minimum at m = %+d (%+.2f px)\n",
                names[k % kParts], k < kParts ? "all" : "interior", count[k],
                static_cast<int>(best - ssd[k].begin()) - kHalf,
                0.25 * (static_cast<int>(best - ssd[k].begin()) - kHalf));
  }
}

// The library's options as `ento3d densify` sets them in a rig folder (the
// lamp moves with the camera), matching every second pixel.
DaisyMvsOptions BenchOptions() {
  DaisyMvsOptions options;
  options.stride = 2;
  options.camera_lamp = true;
  return options;
}

struct Args {
  fs::path folder;  // SYNTH_FOLDER
  DaisyMvsOptions options = BenchOptions();
  int runs = 1;        // the time is their median
  bool strict = true;  // also score the paper's strict carving
  int radius = 0;      // 0: the paper's 15 px scaled to the image width
  bool truth_check = false, truth_only = false;
  // Per-view depths are stored here and reused while current, so that the
  // cross-view filter and fusion can be compared without matching again.
  fs::path store_folder;
};

// The options of `ento3d densify` (their flags and names), but for those
// the flags below convert: --radius and the --no-* flags.
void AddMatchingFlags(CLI::App& app, DaisyMvsOptions* o) {
  ento3d::cli::AddOptionFlags(
      &app, o, "Matching options",
      {"daisy-radius", "auto-daisy-radius", "fill-background",
       "mask-descriptor-histograms", "cross-view-average"});
  bench::AddOffFlag(app, "--no-fill", &o->fill_background,
                    "Leave the background outside the masks as it is instead "
                    "of filling it from the nearest specimen pixel")
      ->group("Matching options");
  bench::AddOffFlag(app, "--no-hmask", &o->mask_descriptor_histograms,
                    "Compare all descriptor histograms, not only those whose "
                    "grid point lies inside the reference view's mask")
      ->group("Matching options");
  bench::AddOffFlag(app, "--no-average", &o->cross_view_average,
                    "Keep each depth instead of replacing it by the median "
                    "of itself and the agreeing ones")
      ->group("Matching options");
}

void AddFlags(CLI::App& app, Args* args) {
  app.add_option("SYNTH_FOLDER", args->folder,
                 "Synthetic specimen folder (`ento3d synth --slices 1 "
                 "--with-masks`), scored with its true poses")
      ->type_name("DIR")
      ->required();
  bench::AddRunsFlag(app, &args->runs,
                     "Runs of the matching (at least 1); the time is their "
                     "median");
  app.add_option("--radius", args->radius,
                 "DAISY descriptor radius in pixels (0 = the paper's 15 px "
                 "scaled to the image width)")
      ->capture_default_str();
  AddMatchingFlags(app, &args->options);
  bench::AddOffFlag(app, "--no-strict", &args->strict,
                    "Score only the tolerant carving, not also the paper's "
                    "strict one");
  app.add_flag("--truth-check", args->truth_check,
               "Also check the render itself: that the true depth maps agree "
               "across views, and where single-pixel photo-consistency is "
               "best along the true rays");
  app.add_flag("--truth-only", args->truth_only,
               "Run only those checks of the render, without matching");
  app.add_option("--store", args->store_folder,
                 "Store the per-view depths in DIR and reuse them while "
                 "current (compare the cross-view filter and fusion without "
                 "matching again)")
      ->type_name("DIR");
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  CLI::App app{
      "Dense DAISY multi-view stereo on a synthetic specimen folder with its "
      "true poses: accuracy, precision, completeness and F-score at tau = 1 "
      "and 2 ground pixels, overall and per part, for tolerant and strict "
      "carving; per-view depth errors per part; wall time (median of "
      "--runs), per-stage times, peak memory and the core count.",
      "daisy_mvs_bench"};
  bench::SetUpApp(app);
  AddFlags(app, &args);
  if (const std::optional<int> done = bench::Parse(app, argc, argv))
    return *done;
  const fs::path& folder = args.folder;
  DaisyMvsOptions& options = args.options;
  std::string error;
  if (!options.Check(&error)) {
    std::fprintf(stderr, "daisy_mvs_bench: %s (see --help)\n", error.c_str());
    return bench::kExitUsage;
  }
  try {
    const std::vector<MvsView> views = LoadSynthViews(folder);
    // Default: the library scales the paper's R = 15 px (for 2736 px wide
    // images) to the views' width.
    if (args.radius > 0) {
      options.daisy.radius = args.radius;
      options.auto_daisy_radius = false;
    }
    const TriangleMesh mesh = ReadPlyMesh(folder / "truth" / "mesh.ply");
    const double ground_px_mm =
        GroundPixelMm(ReadPosesJson(folder / "truth" / "poses.json"),
                      BoundingBoxCentre(mesh));
    if (args.truth_only) {  // the render's own checks, without matching
      const BoundingSphere sphere = SphereFromCameras(views, 0.25);
      TruthGeometryCheck(folder, views, sphere);
      TruthPixelCheck(folder, views, sphere);
      return 0;
    }
    std::vector<double> seconds;
    DaisyMvsResult tolerant;
    const ViewDepthStore store(args.store_folder);
    DaisyMvsRun run;
    if (!args.store_folder.empty()) run.store = &store;
    for (int r = 0; r < args.runs; ++r) {
      const auto start = std::chrono::steady_clock::now();
      tolerant = RunDaisyMvs(views, options, {}, run);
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
        "shading sigma %.1f (NCC %.1f), %u cores\n",
        folder.c_str(), views.size(), views[0].gray.cols, views[0].gray.rows,
        options.stride, tolerant.summary.daisy_radius,
        options.ShadingSigmaForWidth(views[0].gray.cols),
        options.ncc_shading_removal_sigma, std::thread::hardware_concurrency());
    std::printf(
        "ground pixel %.4f mm; time %.1f s (median of %zu); peak RSS "
        "%.2f GB\n",
        ground_px_mm, seconds[seconds.size() / 2], seconds.size(), peak_gb);
    std::printf("%s", tolerant.summary.Report().c_str());
    PrintDepthErrors(folder, views, tolerant.depths);
    if (args.truth_check) {
      TruthGeometryCheck(folder, views, tolerant.summary.sphere);
      TruthPixelCheck(folder, views, tolerant.summary.sphere);
    }
    std::printf("\n%-8s %-9s %9s %8s  %-17s  %-17s\n", "carving", "part",
                "points", "acc(px)", "tau=1px P/C/F", "tau=2px P/C/F");
    PrintScores("tolerant", EvaluateCloud(tolerant.fused, mesh, metric_options),
                ground_px_mm);
    if (args.strict) {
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
