// stacking_bench: scores `ento3d stack` and `ento3d mask` on synthetic
// specimens (synth/) and prints a table: PSNR and SSIM of the fused views
// against the true all-in-focus images (inside the true mask and overall)
// next to hugin's align_image_stack + enfuse on the same stacks, the speed
// in input megapixels per second at the rig's 2736x1824 with 10 slices and
// the peak memory of one view in flight, and the masks' IoU and thin-part
// recall against the true masks and labels.
//
//   stacking_bench [--folder DIR] [--render DIR] [--views 1x3] [--width 640]
//                  [--height 480] [--slices 0] [--step MM] [--runs 3]
//                  [--supersampling 8] [--seed 1]
//                  [--align rail|rail-ecc|ecc] [--no-enfuse]
//                  [--no-speed] [--speed-only] [--dump DIR]
//                  [STACKING OPTIONS] [MASK OPTIONS]
//                  [--mask-without-focus]
//   STACKING OPTIONS, MASK OPTIONS: settings other than the defaults, by
//               the flags of `ento3d stack` (--gain, --median-size,
//               --slice-sigma, ...) and `ento3d mask` (--outline-keep-ratio,
//               --haze-reach, --background-degree, ...; see --help)
//   stacking_bench --real ../shared/datasets [--dump DIR]
//     masks on real photographs: DTU scan24 against its shipped masks (IoU
//     per view and pooled), Middlebury rings as contact sheets of overlays
//   --dump DIR: write each view's fused image, the oracle's, and its mask
//               errors (red: false specimen, blue: missed) there
//   stacking_bench --stack-only SLICE_DIR  (internal: one view, for RSS)
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <omp.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "bench/bench_cli.h"
#include "bench/bench_util.h"
#include "cli/option_flags.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/rig_config_io.h"
#include "core/rig_model.h"
#include "stacking/mask_folder.h"
#include "stacking/specimen_mask.h"
#include "stacking/stack_folder.h"
#include "stacking/stack_view.h"
#include "stacking/synthetic_stack.h"
#include "synth/focus_sweep.h"
#include "synth/image_metrics.h"
#include "synth/mask_metrics.h"
#include "synth/specimen_folder.h"

using ento3d::bench::Median;
using ento3d::bench::PeakRssMiB;
using ento3d::bench::SecondsSince;

namespace fs = std::filesystem;
using namespace ento3d;

namespace {

using Clock = std::chrono::steady_clock;

struct Args {
  std::string folder, render;
  int tilts = 1, pans = 3;                              // --views TxP
  int width = 640, height = 480, slices = 0, runs = 3;  // synth defaults
  double step_mm = 0;  // rail step; 0: synth's default (1 mm)
  // Edge samples per pixel side of the rendered scene. 8, not synth's 3:
  // with 3 x 3 samples the true image's outline pixels are off by 4.5
  // grey levels RMS (their coverage is estimated from 9 samples), which
  // alone held the score at the outline ~1.7 dB below what the stack shows.
  int supersampling = 8;
  uint32_t seed = 1;  // the rendered specimen's (synth's default)
  bool enfuse = true, speed = true, quality = true;
  // Alignment: "rail" (the rail geometry of acquisition.json / rig.yaml),
  // "rail-ecc" (refined by chained ECC) or "ecc" (ECC from identity).
  std::string align = "rail";
  std::string stack_only;
  fs::path dump;  // write the fused images and mask pictures here
  // The stacking options of "ento3d stack" (its flags, but --align's
  // refine-rail), to compare settings.
  StackViewOptions stack;
  // The masking options (the flags of `ento3d mask`).
  MaskOptions mask;
  // --real DATASETS: masks of DTU scan24 scored against its shipped masks,
  // and contact sheets of the Middlebury sets' overlays (into --dump).
  fs::path real;
  // --mask-without-focus: masks from the fused image alone, as `ento3d
  // mask --no-focus` does (its own focus measure instead of the stack's).
  bool mask_with_focus = true;
};

// The rendered scene, when no --folder is given.
void AddSceneFlags(CLI::App& app, Args* args) {
  app.add_option("--folder", args->folder,
                 "A rendered synthetic specimen folder to score instead of "
                 "rendering one")
      ->type_name("DIR");
  app.add_option("--render", args->render,
                 "Render the scene into DIR (default: a temporary folder)")
      ->type_name("DIR");
  bench::AddViewsFlag(app, &args->tilts, &args->pans,
                      "Rendered view grid: T tilts x P pans");
  app.add_option("--width", args->width, "Rendered image width")
      ->check(bench::AtLeast(1))
      ->capture_default_str();
  app.add_option("--height", args->height, "Rendered image height")
      ->check(bench::AtLeast(1))
      ->capture_default_str();
  app.add_option("--slices", args->slices,
                 "Focus slices per view (0: synth's default sweep)")
      ->capture_default_str();
  app.add_option("--step", args->step_mm,
                 "Rail step in mm (0: synth's default, 1 mm)")
      ->type_name("MM")
      ->capture_default_str();
  app.add_option("--supersampling", args->supersampling,
                 "Edge samples per pixel side of the rendered scene")
      ->capture_default_str();
  app.add_option("--seed", args->seed, "Seed of the rendered specimen")
      ->capture_default_str();
}

// What is measured, and where the pictures go.
void AddRunFlags(CLI::App& app, Args* args) {
  bench::AddRunsFlag(app, &args->runs,
                     "Runs of each speed measurement (at least 1); times are "
                     "their median");
  app.add_option("--align", args->align,
                 "Alignment: rail (the rail geometry of acquisition.json / "
                 "rig.yaml), rail-ecc (refined by chained ECC) or ecc (ECC "
                 "from identity)")
      ->check(CLI::IsMember({"rail", "rail-ecc", "ecc"}))
      ->capture_default_str();
  bench::AddOffFlag(app, "--no-enfuse", &args->enfuse,
                    "Leave out hugin's align_image_stack + enfuse");
  bench::AddOffFlag(app, "--no-speed", &args->speed,
                    "Leave out the speed table");
  bench::AddOffFlag(app, "--speed-only", &args->quality,
                    "Only the speed table, not the quality table");
  app.add_option("--dump", args->dump,
                 "Write each view's fused image, the oracle's, and its mask "
                 "errors (red: false specimen, blue: missed) into DIR")
      ->type_name("DIR");
  app.add_option("--real", args->real,
                 "Masks on real photographs of the DATASETS folder: DTU "
                 "scan24 against its shipped masks (IoU per view and "
                 "pooled), Middlebury rings as contact sheets of overlays "
                 "(into --dump)")
      ->type_name("DATASETS");
  bench::AddOffFlag(app, "--mask-without-focus", &args->mask_with_focus,
                    "Masks from the fused image alone, as `ento3d mask "
                    "--no-focus` does");
  app.add_option("--stack-only", args->stack_only,
                 "Internal: stack the one view in SLICE_DIR (for its peak "
                 "memory)")
      ->type_name("SLICE_DIR");
}

// The stacking options of `ento3d stack`, to compare settings: every
// declared field (the flags of `ento3d stack`, by the same names), but
// refine-rail, which --align sets.
void AddStackFlags(CLI::App& app, StackViewOptions* stack) {
  cli::AddOptionFlags(&app, stack, "Stacking options", {"refine-rail"});
}

// The masking options: every declared field, by the flags of `ento3d mask`.
void AddMaskFlags(CLI::App& app, MaskOptions* mask) {
  cli::AddOptionFlags(&app, mask, "Mask options");
}

void AddFlags(CLI::App& app, Args* args) {
  AddSceneFlags(app, args);
  AddRunFlags(app, args);
  AddStackFlags(app, &args->stack);
  AddMaskFlags(app, &args->mask);
}

// The slice files raw/NAME_s00.png, _s01, ... of one view.
std::vector<fs::path> SliceFiles(const fs::path& raw, const std::string& name) {
  std::vector<fs::path> files;
  for (int s = 0;; ++s) {
    char suffix[32];
    std::snprintf(suffix, sizeof(suffix), "_s%02d.png", s);
    const fs::path p = raw / (name + suffix);
    if (!fs::exists(p)) break;
    files.push_back(p);
  }
  return files;
}

std::vector<std::string> ViewNames(const fs::path& folder) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(folder / "truth" / "images")) {
    names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

// hugin's align_image_stack (-m: magnification) then enfuse with contrast
// weighting and hard masks, the usual focus-stacking recipe. Returns the
// fused image (empty on failure) and the time.
cv::Mat RunEnfuse(const std::vector<fs::path>& files, const fs::path& work,
                  double* seconds) {
  fs::remove_all(work);
  fs::create_directories(work);
  std::string cmd =
      "align_image_stack -m --use-given-order -a " + (work / "al").string();
  for (const fs::path& f : files) cmd += " " + f.string();
  cmd += " > " + (work / "align.log").string() + " 2>&1";
  const Clock::time_point start = Clock::now();
  if (std::system(cmd.c_str()) != 0) return {};
  std::string fuse =
      "enfuse --exposure-weight=0 --saturation-weight=0 --contrast-weight=1 "
      "--hard-mask --output=" +
      (work / "fused.tif").string();
  for (size_t k = 0; k < files.size(); ++k) {
    char name[32];
    std::snprintf(name, sizeof(name), "al%04zu.tif", k);
    fuse += " " + (work / name).string();
  }
  fuse += " > " + (work / "enfuse.log").string() + " 2>&1";
  if (std::system(fuse.c_str()) != 0) return {};
  *seconds = SecondsSince(start);
  return ReadImage(work / "fused.tif", ImageReadMode::kColor);
}

struct Row {
  std::string method;
  std::vector<double> psnr_in, ssim_in, psnr_all, ssim_all, seconds;
  // Inside the true masks, summed over the views: the pooled PSNR weighs a
  // view by its specimen pixels, where the median hides a bad view.
  double squared_error_in = 0, pixels_in = 0;
  double input_mp = 0;
};

double PooledPsnrIn(const Row& r) {
  return 10 * std::log10(255.0 * 255.0 * r.pixels_in /
                         std::max(1e-12, r.squared_error_in));
}

void PrintRow(const Row& r) {
  if (r.psnr_in.empty()) return;
  std::printf("%-26s %9.2f %8.2f %8.2f %8.4f %9.2f %8.4f %9.2f %8.2f\n",
              r.method.c_str(), Median(r.psnr_in),
              *std::min_element(r.psnr_in.begin(), r.psnr_in.end()),
              PooledPsnrIn(r), Median(r.ssim_in), Median(r.psnr_all),
              Median(r.ssim_all), Median(r.seconds),
              r.input_mp / std::max(1e-9, Median(r.seconds)));
}

void Score(const cv::Mat& image, const cv::Mat& truth, const cv::Mat& mask,
           Row* row) {
  ImageMetricsOptions o;
  const ImageScores in = CompareImages(image, truth, mask, o);
  const ImageScores all = CompareImages(image, truth, cv::Mat(), o);
  row->psnr_in.push_back(in.psnr_db);
  row->squared_error_in += in.mse * in.pixels;
  row->pixels_in += in.pixels;
  row->ssim_in.push_back(in.ssim);
  row->psnr_all.push_back(all.psnr_db);
  row->ssim_all.push_back(all.ssim);
}

// How far an image is displaced from the truth, inside the true mask: the
// local shifts of tiles (phase correlation, sub-pixel), the similarity fitted
// to them (a scale about the principal point is what a wrong rail geometry
// or reference slice leaves) and the residual after it.
struct Displacement {
  std::vector<double> tile_shift_px;  // |shift| per textured tile
  double scale = 1;                   // fitted: shift = (scale-1)(x-c) + t
  cv::Point2d shift_px{0, 0};
  double median_px = 0, max_px = 0;                    // |shift| over the tiles
  double residual_median_px = 0, residual_max_px = 0;  // after the fit
  int tiles = 0;
};

Displacement MeasureDisplacement(const cv::Mat& image, const cv::Mat& truth,
                                 const cv::Mat& mask) {
  constexpr int kTile = 64;
  cv::Mat a, b;
  cv::cvtColor(image, a, cv::COLOR_BGR2GRAY);
  cv::cvtColor(truth, b, cv::COLOR_BGR2GRAY);
  a.convertTo(a, CV_64F);
  b.convertTo(b, CV_64F);
  cv::Mat window;
  cv::createHanningWindow(window, cv::Size(kTile, kTile), CV_64F);
  const cv::Point2d c(0.5 * (truth.cols - 1), 0.5 * (truth.rows - 1));
  std::vector<cv::Point2d> at, shift;
  for (int y = 0; y + kTile <= truth.rows; y += kTile / 2) {
    for (int x = 0; x + kTile <= truth.cols; x += kTile / 2) {
      const cv::Rect r(x, y, kTile, kTile);
      if (cv::countNonZero(mask(r)) < kTile * kTile / 3) continue;
      cv::Scalar mean, dev;
      cv::meanStdDev(b(r), mean, dev);
      if (dev[0] < 8) continue;  // too flat to register
      double response = 0;
      // phaseCorrelate(src1, src2) returns where src2 lies relative to src1.
      const cv::Point2d d =
          cv::phaseCorrelate(b(r).clone(), a(r).clone(), window, &response);
      if (response < 0.1 || cv::norm(d) > 8) continue;
      at.emplace_back(x + 0.5 * kTile - c.x, y + 0.5 * kTile - c.y);
      shift.push_back(d);
    }
  }
  Displacement out;
  out.tiles = static_cast<int>(at.size());
  if (at.size() < 3) return out;
  // Least squares for (s-1, tx, ty): d = (s-1) p + t.
  cv::Mat A(2 * at.size(), 3, CV_64F), rhs(2 * at.size(), 1, CV_64F);
  for (size_t i = 0; i < at.size(); ++i) {
    A.at<double>(2 * i, 0) = at[i].x;
    A.at<double>(2 * i, 1) = 1;
    A.at<double>(2 * i, 2) = 0;
    A.at<double>(2 * i + 1, 0) = at[i].y;
    A.at<double>(2 * i + 1, 1) = 0;
    A.at<double>(2 * i + 1, 2) = 1;
    rhs.at<double>(2 * i) = shift[i].x;
    rhs.at<double>(2 * i + 1) = shift[i].y;
  }
  cv::Mat sol;
  cv::solve(A, rhs, sol, cv::DECOMP_SVD);
  out.scale = 1 + sol.at<double>(0);
  out.shift_px = {sol.at<double>(1), sol.at<double>(2)};
  std::vector<double> residual;
  for (size_t i = 0; i < at.size(); ++i) {
    out.tile_shift_px.push_back(cv::norm(shift[i]));
    residual.push_back(
        cv::norm(shift[i] - ((out.scale - 1) * at[i] + out.shift_px)));
  }
  out.median_px = Median(out.tile_shift_px);
  out.max_px =
      *std::max_element(out.tile_shift_px.begin(), out.tile_shift_px.end());
  out.residual_median_px = Median(residual);
  out.residual_max_px = *std::max_element(residual.begin(), residual.end());
  return out;
}

void PrintDisplacement(const std::string& method,
                       const std::vector<Displacement>& views) {
  std::vector<double> med, mx, scale, tx, ty, rmed, rmax;
  int tiles = 0;
  for (const Displacement& d : views) {
    if (d.tiles < 3) continue;
    tiles += d.tiles;
    med.push_back(d.median_px);
    mx.push_back(d.max_px);
    scale.push_back((d.scale - 1) * 1e3);
    tx.push_back(d.shift_px.x);
    ty.push_back(d.shift_px.y);
    rmed.push_back(d.residual_median_px);
    rmax.push_back(d.residual_max_px);
  }
  if (med.empty()) return;
  std::printf("%-26s %6d %8.3f %8.3f %+9.3f %+7.3f %+7.3f %8.3f %8.3f\n",
              method.c_str(), tiles, Median(med),
              *std::max_element(mx.begin(), mx.end()), Median(scale),
              Median(tx), Median(ty), Median(rmed),
              *std::max_element(rmax.begin(), rmax.end()));
}

// The ceiling of this render: the best slice per pixel from the true depth
// (synth/focus_sweep.h), with the true slice poses, gain-free.
cv::Mat OracleFusion(const fs::path& folder, const std::string& name,
                     const std::vector<fs::path>& files) {
  const RigModel rig(LoadRigConfig(folder / "truth" / "rig_true.yaml"));
  const auto view =
      std::find_if(rig.views().begin(), rig.views().end(),
                   [&](const RigView& v) { return v.name == name; });
  if (view == rig.views().end()) return {};
  const nlohmann::json acquisition =
      nlohmann::json::parse(ReadFileToString(folder / "acquisition.json"));
  const int reference = acquisition.value("reference_slice", 0);
  std::vector<cv::Mat> slices;
  std::vector<Rigid3> poses;
  for (size_t s = 0; s < files.size(); ++s) {
    slices.push_back(ReadImage(files[s]));
    poses.push_back(rig.CamFromWorld(*view, static_cast<double>(s)));
  }
  return OracleFocusFusion(
      slices, poses, poses[reference],
      ReadFloatMap(folder / "truth" / "depth" / (name + ".pfm")),
      rig.MakeCamera(), acquisition.value("focus_distance_mm", 0.0));
}

// The image darkened, with false specimen pixels red and missed ones blue.
cv::Mat MaskErrors(const cv::Mat& image, const cv::Mat& predicted,
                   const cv::Mat& truth) {
  cv::Mat out = image * 0.5;
  out.setTo(cv::Scalar(0, 0, 255), (predicted > 0) & (truth == 0));
  out.setTo(cv::Scalar(255, 0, 0), (predicted == 0) & (truth > 0));
  return out;
}

void QualityTable(const fs::path& folder, const Args& args) {
  const std::vector<std::string> names = ViewNames(folder);
  Row ours{"ento3d stack", {}, {}, {}, {}, {}};
  Row reuse{"ento3d stack (reuse T)", {}, {}, {}, {}, {}};
  Row enfuse{"align_image_stack+enfuse", {}, {}, {}, {}, {}};
  Row oracle{"oracle (true depth, poses)", {}, {}, {}, {}, {}};
  std::vector<Displacement> ours_shift, oracle_shift, enfuse_shift;
  MaskCounts mask_counts, truth_mask_counts;
  std::vector<std::vector<SliceFromRef>> transforms;
  std::printf("\nper view (PSNR dB inside the true mask: ours / enfuse)\n");
  for (const std::string& name : names) {
    const std::vector<fs::path> files = SliceFiles(folder / "raw", name);
    if (files.empty()) continue;
    const cv::Mat truth =
        ReadImage(folder / "truth" / "images" / (name + ".png"));
    const cv::Mat mask = ReadImage(folder / "truth" / "masks" / (name + ".png"),
                                   ImageReadMode::kGray);
    const cv::Mat labels =
        ReadImage(folder / "truth" / "labels" / (name + ".png"),
                  ImageReadMode::kUnchanged);
    const double mp = files.size() * truth.total() / 1e6;
    StackViewOptions options = args.stack;
    if (args.align != "ecc") {
      options.align.rail =
          ReadRailGeometry(folder, name, static_cast<int>(files.size()));
    }
    options.align.refine_rail = args.align == "rail-ecc";
    std::vector<double> times;
    StackViewResult result;
    for (int r = 0; r < args.runs; ++r) {
      const Clock::time_point start = Clock::now();
      result = StackSliceFiles(files, options);
      times.push_back(SecondsSince(start));
    }
    transforms.push_back(result.transforms);
    Score(result.fusion.image, truth, mask, &ours);
    ours.seconds.push_back(Median(times));
    ours.input_mp = mp;
    const double ours_in = ours.psnr_in.back();
    ours_shift.push_back(MeasureDisplacement(result.fusion.image, truth, mask));

    const Clock::time_point oracle_start = Clock::now();
    const cv::Mat best = OracleFusion(folder, name, files);
    if (!best.empty()) {
      oracle.seconds.push_back(SecondsSince(oracle_start));
      oracle.input_mp = mp;
      Score(best, truth, mask, &oracle);
      oracle_shift.push_back(MeasureDisplacement(best, truth, mask));
    }
    if (!args.dump.empty()) {
      fs::create_directories(args.dump);
      WriteImage(args.dump / (name + "_ours.png"), result.fusion.image);
      if (!best.empty()) WriteImage(args.dump / (name + "_oracle.png"), best);
    }

    const MaskOptions& mask_options = args.mask;
    // The slice map as `ento3d mask` reads it: focus/NAME_index.png.
    cv::Mat slice_index;
    result.fusion.index.convertTo(slice_index, CV_32F);
    const MaskResult m = ComputeSpecimenMask(
        result.fusion.image,
        args.mask_with_focus ? result.fusion.focus_ratio : cv::Mat(), cv::Mat(),
        mask_options,
        args.mask_with_focus ? result.fusion.cleanest_distance : cv::Mat(),
        args.mask_with_focus ? slice_index : cv::Mat());
    mask_counts.Add(CountMask(m.mask, mask, labels, MaskMetricsOptions()));
    // The same on the true all-in-focus image: the masking alone, without
    // what the stack could not bring into focus.
    const MaskResult mt =
        ComputeSpecimenMask(truth, cv::Mat(), cv::Mat(), mask_options);
    truth_mask_counts.Add(
        CountMask(mt.mask, mask, labels, MaskMetricsOptions()));
    if (!args.dump.empty()) {
      WriteImage(args.dump / (name + "_mask_errors.png"),
                 MaskErrors(result.fusion.image, m.mask, mask));
      WriteImage(args.dump / (name + "_truth_mask_errors.png"),
                 MaskErrors(truth, mt.mask, mask));
    }

    double enfuse_in = 0;
    if (args.enfuse) {
      double seconds = 0;
      const cv::Mat fused = RunEnfuse(
          files, fs::temp_directory_path() / "stacking_bench_enfuse", &seconds);
      if (!fused.empty() && fused.size() == truth.size()) {
        Score(fused, truth, mask, &enfuse);
        enfuse.seconds.push_back(seconds);
        enfuse.input_mp = mp;
        enfuse_in = enfuse.psnr_in.back();
        enfuse_shift.push_back(MeasureDisplacement(fused, truth, mask));
      }
    }
    std::printf("  %-8s %6.2f / %6.2f (oracle %6.2f)\n", name.c_str(), ours_in,
                enfuse_in, oracle.psnr_in.empty() ? 0 : oracle.psnr_in.back());
  }
  // Transforms estimated once (median over the views) and reused.
  if (!transforms.empty()) {
    const std::vector<SliceFromRef> shared = MedianTransforms(transforms);
    for (const std::string& name : names) {
      const std::vector<fs::path> files = SliceFiles(folder / "raw", name);
      if (files.size() != shared.size()) continue;
      const cv::Mat truth =
          ReadImage(folder / "truth" / "images" / (name + ".png"));
      const cv::Mat mask = ReadImage(
          folder / "truth" / "masks" / (name + ".png"), ImageReadMode::kGray);
      const Clock::time_point start = Clock::now();
      const StackViewResult r = StackSliceFiles(files, args.stack, &shared);
      reuse.seconds.push_back(SecondsSince(start));
      reuse.input_mp = files.size() * truth.total() / 1e6;
      Score(r.fusion.image, truth, mask, &reuse);
    }
  }
  std::printf("\n%-26s %9s %8s %8s %8s %9s %8s %9s %8s\n", "stacking",
              "PSNR_in", "(worst)", "(pooled)", "SSIM_in", "PSNR_all",
              "SSIM_all", "s/view", "MP/s");
  PrintRow(ours);
  if (!reuse.seconds.empty()) PrintRow(reuse);
  if (!enfuse.seconds.empty()) PrintRow(enfuse);
  if (!oracle.seconds.empty()) PrintRow(oracle);
  std::printf(
      "medians over the views, but (pooled): over all their mask pixels; "
      "targets: PSNR_in >= 38 dB and >= enfuse + 1 dB\n");
  std::printf(
      "\n%-26s %6s %8s %8s %9s %7s %7s %8s %8s\n"
      "%-26s %6s %8s %8s %9s %7s %7s %8s %8s\n",
      "displacement from truth", "tiles", "med_px", "max_px", "scale-1",
      "tx_px", "ty_px", "res_med", "res_max", "(64 px tiles, phase corr.)", "",
      "", "", "(1e-3)", "", "", "", "");
  PrintDisplacement("ento3d stack", ours_shift);
  PrintDisplacement("align_image_stack+enfuse", enfuse_shift);
  PrintDisplacement("oracle (true depth, poses)", oracle_shift);
  for (int which = 0; which < 2; ++which) {
    const MaskScores s = ScoreMask(which ? truth_mask_counts : mask_counts);
    std::printf(
        "\nmasks on %s (pooled over %zu views): IoU %.4f  "
        "precision %.4f  recall %.4f  boundary F %.4f  thin-part "
        "recall %.4f\n",
        which ? "the true all-in-focus images" : "our fused images",
        names.size(), s.iou, s.precision, s.recall, s.boundary_f,
        s.thin_recall);
    for (const auto& [label, recall] : s.part_recall) {
      std::printf("  part %d recall %.4f\n", label, recall);
    }
  }
  std::printf("targets: IoU >= 0.97, thin-part recall >= 0.90\n");
}

// Child mode: stack one view's slices from files, print the time.
int StackOnly(const fs::path& dir) {
  std::vector<fs::path> files;
  for (int k = 0;; ++k) {
    const fs::path p = dir / ("s" + std::to_string(k) + ".png");
    if (!fs::exists(p)) break;
    files.push_back(p);
  }
  Clock::time_point start = Clock::now();
  const StackViewResult r = StackSliceFiles(files, StackViewOptions());
  const double aligned = SecondsSince(start);
  // Again with the transforms given, as --reuse-transforms does per view.
  start = Clock::now();
  const StackViewResult again =
      StackSliceFiles(files, StackViewOptions(), &r.transforms);
  const double reused = SecondsSince(start);
  std::printf(
      "aligning %.3f s (read %.3f align %.3f fuse %.3f: select %.3f blend "
      "%.3f; halo suppression on %.0f %% of the frame); reused transforms "
      "%.3f s\n",
      aligned, r.read_seconds, r.align_seconds, r.fuse_seconds,
      r.fusion.select_seconds, r.fusion.blend_seconds,
      100 * r.fusion.background_fraction, reused);
  (void)again;
  // The masks of the fused view, as `ento3d mask` makes them from the
  // stacking's maps (not part of the stacking's speed target).
  start = Clock::now();
  cv::Mat slice_index;
  r.fusion.index.convertTo(slice_index, CV_32F);
  const MaskResult m = ComputeSpecimenMask(
      r.fusion.image, r.fusion.focus_ratio, cv::Mat(), MaskOptions(),
      r.fusion.cleanest_distance, slice_index);
  std::printf("masking %.3f s (%d pixels peeled as depth haze)\n",
              SecondsSince(start), m.depth_haze_pixels);
  // For the parent's table.
  std::FILE* times = std::fopen((dir / "times.txt").c_str(), "a");
  if (times == nullptr) return 1;
  std::fprintf(times, "%.6f %.6f\n", aligned, reused);
  std::fclose(times);
  return 0;
}

// Masks on the real data sets (read in place, never copied).
void RealMaskTable(const Args& args) {
  const fs::path dtu = args.real / "dtu" / "scan24";
  if (!fs::exists(dtu / "images") || !fs::exists(dtu / "mask")) {
    std::printf("skipped: %s has no images/ and mask/ (DTU scan24)\n",
                dtu.c_str());
  } else {
    std::vector<fs::path> images;
    for (const auto& e : fs::directory_iterator(dtu / "images")) {
      images.push_back(e.path());
    }
    std::sort(images.begin(), images.end());
    MaskCounts pooled;
    std::vector<double> ious, seconds;
    int failed = 0;
    for (const fs::path& path : images) {
      // images/000012.png pairs with mask/012.png.
      char name[16];
      std::snprintf(name, sizeof(name), "%03d.png",
                    std::stoi(path.stem().string()));
      const fs::path truth_path = dtu / "mask" / name;
      if (!fs::exists(truth_path)) continue;
      const cv::Mat image = ReadImage(path, ImageReadMode::kColor);
      const cv::Mat truth = ReadImage(truth_path, ImageReadMode::kGray) > 127;
      const Clock::time_point start = Clock::now();
      MaskResult m;
      try {
        m = ComputeSpecimenMask(image, cv::Mat(), cv::Mat(), args.mask);
      } catch (const std::exception& e) {
        std::printf("  %s: %s\n", path.filename().c_str(), e.what());
        ++failed;
        m.mask = cv::Mat::zeros(image.size(), CV_8U);
      }
      seconds.push_back(SecondsSince(start));
      const MaskCounts c =
          CountMask(m.mask, truth, cv::Mat(), MaskMetricsOptions());
      pooled.Add(c);
      ious.push_back(ScoreMask(c).iou);
    }
    const MaskScores s = ScoreMask(pooled);
    std::printf(
        "\nDTU scan24 masks against the shipped ones (%zu views, %d failed):\n"
        "  pooled IoU %.4f  precision %.4f  recall %.4f  boundary F %.4f\n"
        "  per view IoU: median %.4f  min %.4f  max %.4f; %.2f s per view\n",
        ious.size(), failed, s.iou, s.precision, s.recall, s.boundary_f,
        Median(ious), *std::min_element(ious.begin(), ious.end()),
        *std::max_element(ious.begin(), ious.end()), Median(seconds));
  }
  for (const std::string set :
       {"templeRing", "templeSparseRing", "dinoSparseRing"}) {
    const fs::path dir = args.real / "middlebury" / set;
    if (!fs::exists(dir)) {
      std::printf("skipped: %s is absent\n", dir.c_str());
      continue;
    }
    std::vector<fs::path> images;
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.path().extension() == ".png") images.push_back(e.path());
    }
    std::sort(images.begin(), images.end());
    std::vector<cv::Mat> thumbs;
    std::vector<std::string> names;
    std::vector<double> fractions;
    for (const fs::path& path : images) {
      const cv::Mat image = ReadImage(path, ImageReadMode::kColor);
      try {
        const MaskResult m =
            ComputeSpecimenMask(image, cv::Mat(), cv::Mat(), args.mask);
        fractions.push_back(m.specimen_fraction);
        thumbs.push_back(MaskOverlay(image, m.mask));
      } catch (const std::exception& e) {
        thumbs.push_back(image);
      }
      names.push_back(path.stem().string());
    }
    std::printf("%s: %zu views masked of %zu, median specimen share %.3f\n",
                set.c_str(), fractions.size(), images.size(),
                fractions.empty() ? 0.0 : Median(fractions));
    if (!args.dump.empty() && !thumbs.empty()) {
      fs::create_directories(args.dump);
      const fs::path sheet = args.dump / (set + "_masks.png");
      WriteImage(sheet, ContactSheet(thumbs, names, 200));
      std::printf("  contact sheet of overlays: %s\n", sheet.c_str());
    }
  }
}

void SpeedTable(const Args& args) {
  const fs::path dir = fs::temp_directory_path() / "stacking_bench_speed";
  fs::remove_all(dir);
  fs::create_directories(dir);
  {
    SyntheticStackOptions o;
    o.width = 2736;
    o.height = 1824;
    o.slices = 10;
    o.magnification = 1.012;
    // A specimen on a plain stage, so that the fusion's halo suppression
    // (which a frame textured to its edges turns off) is timed too.
    o.background_margin = 0.25;
    const SyntheticStack stack = MakeSyntheticStack(o);
    for (int k = 0; k < o.slices; ++k) {
      WriteImage(dir / ("s" + std::to_string(k) + ".png"), stack.slices[k]);
    }
  }
  std::vector<double> rss;
  for (int r = 0; r < args.runs; ++r) {
    const std::string cmd = "/proc/self/exe";
    const pid_t pid = fork();
    if (pid == 0) {
      execl(cmd.c_str(), cmd.c_str(), "--stack-only", dir.c_str(),
            static_cast<char*>(nullptr));
      _exit(127);
    }
    int status = 0;
    struct rusage usage {};
    // The child prints its times on our stdout; wait4 gives its peak RSS.
    wait4(pid, &status, 0, &usage);
    rss.push_back(usage.ru_maxrss / 1024.0);
  }
  std::vector<double> aligned, reused;
  if (std::FILE* times = std::fopen((dir / "times.txt").c_str(), "r")) {
    double a = 0, b = 0;
    while (std::fscanf(times, "%lf %lf", &a, &b) == 2) {
      aligned.push_back(a);
      reused.push_back(b);
    }
    std::fclose(times);
  }
  Require(!aligned.empty(), "stacking_bench: the timed runs reported nothing");
  const double mp = 2736.0 * 1824 * 10 / 1e6;
  std::printf(
      "\nspeed: 2736x1824, 10 slices (PNG files, %.1f MP), %u cores, %d "
      "OpenMP threads; median of %d runs (each run's times above)\n",
      mp, std::thread::hardware_concurrency(), omp_get_max_threads(),
      args.runs);
  std::printf("%-26s %9s %8s %12s\n", "method", "s/view", "MP/s",
              "peak RSS MB");
  std::printf("%-26s %9.2f %8.2f %12.0f\n", "ento3d stack", Median(aligned),
              mp / Median(aligned), Median(rss));
  std::printf("%-26s %9.2f %8.2f %12s\n", "ento3d stack (reuse T)",
              Median(reused), mp / Median(reused), "");
  if (args.enfuse) {
    std::vector<fs::path> files;
    for (int k = 0; k < 10; ++k) {
      files.push_back(dir / ("s" + std::to_string(k) + ".png"));
    }
    double seconds = 0;
    const cv::Mat fused = RunEnfuse(
        files, fs::temp_directory_path() / "stacking_bench_enfuse", &seconds);
    if (!fused.empty()) {
      std::printf("%-26s %9.2f %8.2f %12s\n", "align_image_stack+enfuse",
                  seconds, mp / seconds, "(1 run)");
    }
  }
  std::printf(
      "targets: >= 6 MP/s (50 MP in <= 8.3 s) on 2 cores, < 2048 "
      "MB per view\n");
  fs::remove_all(dir);
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  CLI::App app{
      "Scores `ento3d stack` and `ento3d mask` on synthetic specimens: PSNR "
      "and SSIM of the fused views against the true all-in-focus images "
      "next to hugin's align_image_stack + enfuse, the speed in input "
      "megapixels per second at 2736x1824 with 10 slices and the peak "
      "memory of one view, and the masks' IoU and thin-part recall against "
      "the true masks and labels (or, with --real, masks on real "
      "photographs).",
      "stacking_bench"};
  bench::SetUpApp(app);
  AddFlags(app, &args);
  if (const std::optional<int> done = bench::Parse(app, argc, argv))
    return *done;
  try {
    if (!args.stack_only.empty()) return StackOnly(args.stack_only);
    if (!args.real.empty()) {
      RealMaskTable(args);
      return 0;
    }
    if (args.quality) {
      fs::path folder = args.folder;
      if (folder.empty()) {
        folder = args.render.empty()
                     ? fs::temp_directory_path() / "stacking_bench_scene"
                     : fs::path(args.render);
        SynthOptions o;
        o.rig.tilt_count = args.tilts;
        o.rig.pan_count = args.pans;
        o.rig.width = args.width;
        o.rig.height = args.height;
        o.rig.slices = args.slices;
        o.force = true;
        if (args.step_mm > 0) o.rig.rail_step_mm = args.step_mm;
        o.render.supersampling = args.supersampling;
        o.seed = args.seed;
        std::printf(
            "rendering %s (%dx%d views, %dx%d, %d slices, %dx%d edge "
            "samples)\n",
            folder.c_str(), args.tilts, args.pans, args.width, args.height,
            args.slices, args.supersampling, args.supersampling);
        WriteSyntheticSpecimen(o, folder);
      }
      QualityTable(folder, args);
    }
    if (args.speed) SpeedTable(args);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stacking_bench: %s\n", e.what());
    return 2;
  }
  return 0;
}
