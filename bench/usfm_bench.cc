// usfm_bench: `ento3d sfm`'s image-queue SfM on a calibrated real sequence
// (Middlebury templeRing by default) side by side, in the same run, with
// colmap feature_extractor + exhaustive_matcher + mapper on the same
// images (CPU). Per method: registered images, mean reprojection error, 3D
// points, mean / max rotation error after Sim3 alignment onto the given
// calibration, time per stage (median of --runs) and peak memory; plus the
// machine's core count.
//
//   usfm_bench [--dataset DIR] [--par FILE] [--runs 1] [--no-colmap]
//              [--guess-focal] [--partners 12] [--work DIR]
//              [--no-pair-loops] [--loop-deg 5] [--klt | --blocks]
//              [--window 10] [--quadratic | --no-quadratic] [--max-features
//              8000] [--root-sift] [--detector sift|vlfeat-sift|...]
//              [--border-margin SIGMAS] [--refine-given]
//              [--growth 1.6] [--tolerance 1e-4] [--min-angle 1]
//              [--loss cauchy|huber|none] [--loss-scale 2]
//              [--contrast 0.02] [--max-reproj 2] [--pnp-error 4]
//              [--final-rounds 2]
//              [--verify essential|fundamental] [--scale-weight 1]
//              [--final-tolerance 1e-6] [--ransac-seed 0] (RANSAC sees the
//              matches shuffled by this seed: reruns show the spread)
//              [--focal-factor 1.2] (guessed focal / longer side)
//              [--verify-error 2] (verification threshold, pixels)
//              [--max-distance 0] (largest descriptor distance; 0: any)
//              [--key-images klt|pcp|plain] (select key images first: KLT
//              flow, principal component points, or all features matched)
//              and every other SequenceSfmOptions field under its `ento3d
//              sfm` flag (--queue 15, --threads 2, --verify-min-inliers 15,
//              ...; --help lists them)
//   usfm_bench --dataset DIR --no-truth   (sets without calibration)
//   usfm_bench --dataset SPECIMEN  (ento3d synth --slices 1: its images/
//              and truth/poses.json) [--colmap-matcher sequential]
// USFM_BENCH_PER_IMAGE=1 in the environment prints each image's errors.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "bench/bench_cli.h"
#include "bench/bench_util.h"
#include "bench/sequence_dataset.h"
#include "cli/option_flags.h"
#include "colmap_bridge/model_io.h"
#include "core/error.h"
#include "sfm/pair_selection.h"
#include "sfm/sequence_sfm.h"
#include "synth/pose_metrics.h"

using ento3d::bench::CpuSeconds;
using ento3d::bench::Median;
using ento3d::bench::PeakRssMiB;
using ento3d::bench::SecondsSince;

namespace fs = std::filesystem;
using namespace ento3d;

namespace {

using Clock = std::chrono::steady_clock;

struct Args {
  std::string dataset = ENTO3D_DATASETS_DIR "/middlebury/templeRing";
  std::string par;  // default: the dataset's *_par.txt
  std::string work = "/tmp/usfm_bench";
  int runs = 1;
  bool colmap = true, truth = true, guess_focal = false;
  std::string colmap_matcher = "exhaustive";  // or "sequential"
  // A given calibration is held fixed unless this is set (refining fx and
  // fy of a PINHOLE camera apart drifts their ratio).
  bool refine_given = false;
  bool fix_distortion = false;  // sfm.refine_extra_params = false
  std::string key_images;       // "", klt, pcp or plain
  // Ours: every declared field is a flag (its `ento3d sfm` name), some
  // under the bench's own names below (docs/tuning.md uses them).
  SequenceSfmOptions options;
};

// The data, what runs beside ours, and the repetitions.
void AddRunFlags(CLI::App& app, Args* args) {
  app.add_option("--dataset", args->dataset,
                 "Calibrated sequence (a Middlebury set), a set without "
                 "calibration (with --no-truth), or a synthetic SPECIMEN "
                 "(`ento3d synth --slices 1`: its images/ and "
                 "truth/poses.json)")
      ->type_name("DIR")
      ->capture_default_str();
  app.add_option("--par", args->par,
                 "Calibration file (default: the dataset's *_par.txt)")
      ->type_name("FILE");
  app.add_option("--work", args->work, "Work folder of the colmap run")
      ->type_name("DIR")
      ->capture_default_str();
  bench::AddRunsFlag(app, &args->runs,
                     "Runs of each method (at least 1); times are their "
                     "median");
  bench::AddOffFlag(app, "--no-colmap", &args->colmap,
                    "Leave out colmap's feature_extractor + matcher + mapper");
  app.add_option("--colmap-matcher", args->colmap_matcher,
                 "colmap's matcher: exhaustive or sequential")
      ->check(CLI::IsMember({"exhaustive", "sequential"}))
      ->capture_default_str();
  bench::AddOffFlag(app, "--no-truth", &args->truth,
                    "A set without calibration: nothing to score against");
  app.add_flag("--guess-focal", args->guess_focal,
               "Guess the focal length instead of using the given "
               "calibration");
  app.add_flag("--refine-given", args->refine_given,
               "Refine a given calibration instead of holding it fixed");
  app.add_flag("--fix-distortion", args->fix_distortion,
               "Hold the distortion parameters (sfm.refine_extra_params = "
               "false)");
}

// Features and the choice of image pairs.
void AddMatchingFlags(CLI::App& app, Args* args) {
  SequenceSfmOptions& o = args->options;
  app.add_flag("--root-sift", o.features.root_sift, "RootSIFT descriptors");
  app.add_option("--contrast", o.features.sift_contrast_threshold,
                 "SIFT contrast threshold (sift-contrast-threshold)")
      ->capture_default_str();
  app.add_option("--max-distance", o.matching.max_distance,
                 "Largest descriptor distance of a match, L2 (0: any; "
                 "match-max-distance)")
      ->capture_default_str();
  app.add_option("--window", o.pairs.window,
                 "Each image is paired with this many following ones "
                 "(match-window)")
      ->capture_default_str();
  app.add_flag_callback(
      "--quadratic", [args] { args->options.pairs.quadratic_overlap = true; },
      "Also pair each image with those 2^k after it beyond the window "
      "(COLMAP's quadratic overlap)");
  app.add_flag_callback(
      "--no-quadratic",
      [args] { args->options.pairs.quadratic_overlap = false; },
      "Without the quadratic overlap (default: the library's)");
  app.add_flag("--klt", o.track_consecutive,
               "Match consecutive images by KLT tracking");
  app.add_flag("--blocks", o.block_match_consecutive,
               "Match consecutive images by block matching");
  bench::AddOffFlag(app, "--no-pair-loops", &o.check_pair_loops,
                    "Keep the verified pairs whose relative rotation no loop "
                    "of pairs confirms");
  app.add_option("--loop-deg", o.pair_loops.max_loop_deg,
                 "A triangle of pairs is consistent when its composed "
                 "rotation is within this many degrees of the identity "
                 "(pair-loops-max-loop-deg)")
      ->capture_default_str();
  app.add_option("--key-images", args->key_images,
                 "Select key images first: klt (KLT flow), pcp (principal "
                 "component points) or plain (all features matched)")
      ->check(CLI::IsMember({"klt", "pcp", "plain"}));
}

// Two-view verification and the reconstruction's adjustment.
void AddSfmFlags(CLI::App& app, Args* args) {
  SequenceSfmOptions& o = args->options;
  app.add_option_function<std::string>(
         "--verify",
         [args](const std::string& name) {
           args->options.verify.model = name == "fundamental"
                                            ? VerificationModel::kFundamental
                                            : VerificationModel::kEssential;
         },
         "Verification model: essential or fundamental (verify-model)")
      ->check(CLI::IsMember({"essential", "fundamental"}))
      ->default_str("essential");
  app.add_option("--verify-error", o.verify.max_error_px,
                 "Verification threshold, pixels (verify-max-error-px)")
      ->capture_default_str();
  app.add_option("--ransac-seed", o.verify.ransac_seed,
                 "RANSAC sees the matches shuffled by this seed: reruns show "
                 "the spread (0: matches in order)")
      ->capture_default_str();
  app.add_option("--growth", o.sfm.global_growth_ratio,
                 "A global adjustment runs whenever the part has grown by "
                 "this factor (0: only at the end; global-growth-ratio)")
      ->capture_default_str();
  app.add_option("--tolerance", o.sfm.intermediate_function_tolerance,
                 "Function tolerance of the intermediate adjustments "
                 "(intermediate-function-tolerance)")
      ->capture_default_str();
  app.add_option("--final-tolerance", o.sfm.final_function_tolerance,
                 "Function tolerance of the final adjustment "
                 "(final-function-tolerance)")
      ->capture_default_str();
  app.add_option("--min-angle", o.sfm.min_triangulation_angle_deg,
                 "Smallest triangulation angle, degrees "
                 "(min-triangulation-angle-deg)")
      ->capture_default_str();
  app.add_option("--loss-scale", o.sfm.loss_scale_px,
                 "Scale of the robust loss, pixels (loss-scale-px)")
      ->capture_default_str();
  app.add_option("--max-reproj", o.sfm.max_reprojection_px,
                 "Largest reprojection error kept, pixels (max-error)")
      ->capture_default_str();
  app.add_option("--scale-weight", o.sfm.scale_weight_exponent,
                 "Residuals are weighted by their feature's scale to the "
                 "power -this (0: all the same; scale-weight-exponent)")
      ->capture_default_str();
  app.add_option("--focal-factor", o.focal_guess_factor,
                 "Guessed focal length / longer image side "
                 "(focal-guess-factor)")
      ->capture_default_str();
  // Every other field under its `ento3d sfm` name.
  cli::AddOptionFlags(&app, &o, "ento3d sfm",
                      {"root-sift",
                       "sift-contrast-threshold",
                       "match-max-distance",
                       "match-window",
                       "quadratic-overlap",
                       "klt",
                       "blocks",
                       "check-pair-loops",
                       "pair-loops-max-loop-deg",
                       "key-images",
                       "key-method",
                       "pcp-all-points",
                       "verify-model",
                       "verify-max-error-px",
                       "verify-ransac-seed",
                       "global-growth-ratio",
                       "intermediate-function-tolerance",
                       "final-function-tolerance",
                       "min-triangulation-angle-deg",
                       "loss-scale-px",
                       "max-error",
                       "scale-weight-exponent",
                       "focal-guess-factor",
                       "refine-focal-length",
                       "refine-extra-params"});
}

void AddFlags(CLI::App& app, Args* args) {
  AddRunFlags(app, args);
  AddMatchingFlags(app, args);
  AddSfmFlags(app, args);
}

struct Row {
  std::string method;
  size_t images = 0, registered = 0, points = 0, parts = 0, keys = 0;
  double reprojection_px = 0, rotation_mean_deg = NAN, rotation_max_deg = NAN;
  double rotation_median_deg = NAN, centre_median_mm = NAN, centre_max_mm = NAN;
  // Self-calibration: the model's mean focal length against the truth's.
  double focal_error_pct = NAN;
  // The model's first distortion parameter (k1; NaN without one): the
  // weak mode of an over-flight's self-calibration.
  double distortion_k1 = NAN;
  std::vector<double> extract_s, match_s, map_s, total_s, key_s;
  std::vector<double> cpu_s;  // user + system CPU seconds of the whole run
  double peak_mb = 0;
};

void Score(const Reconstruction& model, const Reconstruction* truth, Row* row) {
  if (std::getenv("USFM_BENCH_PER_IMAGE")) {
    for (const auto& [id, camera] : model.cameras()) {
      std::fprintf(stderr, "camera %u: %s (%s)", id, camera.ModelName().c_str(),
                   camera.ParamsInfo().c_str());
      for (const double p : camera.params) std::fprintf(stderr, " %.6g", p);
      std::fprintf(stderr, "\n");
    }
    for (const auto& [id, image] : model.images()) {
      const Eigen::Vector3d c = image.ProjectionCentre();
      std::fprintf(stderr, "centre: %s %.4f %.4f %.4f\n", image.name.c_str(),
                   c.x(), c.y(), c.z());
    }
  }
  Reconstruction copy = model;
  row->reprojection_px = copy.UpdateReprojectionErrors();
  row->registered = model.images().size();
  row->points = model.points3D().size();
  if (!truth || model.images().size() < 3) return;
  PoseMetricsOptions options;
  options.align = true;
  const PoseMetrics metrics = EvaluatePoses(model, *truth, {}, options);
  row->rotation_mean_deg = metrics.rotation_deg.mean;
  row->rotation_max_deg = metrics.rotation_deg.max;
  row->rotation_median_deg = metrics.rotation_deg.median;
  row->centre_median_mm = metrics.centre_mm.median;
  row->centre_max_mm = metrics.centre_mm.max;
  if (!model.cameras().empty() && !truth->cameras().empty()) {
    const double f = model.cameras().begin()->second.MeanFocalLength();
    const double t = truth->cameras().begin()->second.MeanFocalLength();
    row->focal_error_pct = 100.0 * (f - t) / t;
    const std::vector<double> extra =
        model.cameras().begin()->second.ExtraParams();
    if (!extra.empty()) row->distortion_k1 = extra.front();
  }
  if (std::getenv("USFM_BENCH_PER_IMAGE"))
    for (const ImagePoseError& e : metrics.images)
      std::fprintf(stderr, "per image: %s rotation %.3f deg centre %.2f mm\n",
                   e.name.c_str(), e.rotation_deg, e.centre_mm);
}

const Reconstruction& Largest(const std::vector<SfmPart>& parts) {
  return std::max_element(parts.begin(), parts.end(),
                          [](const SfmPart& a, const SfmPart& b) {
                            return a.reconstruction.images().size() <
                                   b.reconstruction.images().size();
                          })
      ->reconstruction;
}

double PeakMb(int who) {
  rusage usage{};
  getrusage(who, &usage);
  return usage.ru_maxrss / 1024.0;
}

void RunOurs(const Args& args, const bench::SequenceDataset& dataset,
             const Camera* camera, Row* row) {
  const Reconstruction* truth = dataset.truth.get();
  SequenceSfmOptions options = args.options;
  if (camera && !args.refine_given)
    options.sfm.refine_focal_length = options.sfm.refine_extra_params = false;
  if (args.fix_distortion) options.sfm.refine_extra_params = false;
  if (!args.key_images.empty()) {
    options.select_key_images = true;
    options.key_images.method = args.key_images == "klt"
                                    ? KeyImageMethod::kTracking
                                    : KeyImageMethod::kPrincipalComponentPoints;
    options.pcp.all_points = args.key_images == "plain";
  }
  for (int run = 0; run < args.runs; ++run) {
    const auto start = Clock::now();
    const double cpu = CpuSeconds(RUSAGE_SELF);
    const SequenceSfmSummary summary =
        RunSequenceSfm(dataset.images, dataset.root, camera, options);
    row->total_s.push_back(SecondsSince(start));
    row->cpu_s.push_back(CpuSeconds(RUSAGE_SELF) - cpu);
    row->extract_s.push_back(summary.feature_seconds);
    row->match_s.push_back(summary.matching_seconds);
    row->map_s.push_back(summary.sfm_seconds);
    row->key_s.push_back(summary.key_image_seconds);
    row->keys = summary.key_images.size();
    row->parts = summary.sfm.parts.size();
    // Where the mapping time goes (the table's map s is all of it).
    std::fprintf(stderr,
                 "adjustments: %d local, %d global, %ld solver iterations, "
                 "%.1f s in the solver of %.1f s mapping; %ld tracks, %d "
                 "verified pairs\n",
                 summary.sfm.local_adjustments, summary.sfm.global_adjustments,
                 summary.sfm.solver_iterations, summary.sfm.adjustment_seconds,
                 summary.sfm_seconds, summary.sfm.tracks,
                 summary.verified_pairs);
    if (!summary.sfm.parts.empty())
      Score(Largest(summary.sfm.parts), truth, row);
  }
  row->peak_mb = PeakMb(RUSAGE_SELF);
}

// Runs COLMAP's commands from a small process forked before the bench grew:
// a child forked from the bench starts with the bench's resident set, which
// then counts as the child's peak, so RUSAGE_CHILDREN of the bench itself
// cannot tell COLMAP's peak memory.
class CommandLauncher {
 public:
  CommandLauncher() {
    int to_child[2], to_parent[2];
    Require(pipe(to_child) == 0 && pipe(to_parent) == 0, "pipe failed");
    pid_ = fork();
    Require(pid_ >= 0, "fork failed");
    if (pid_ == 0) {
      close(to_child[1]);
      close(to_parent[0]);
      Serve(to_child[0], to_parent[1]);
    }
    close(to_child[0]);
    close(to_parent[1]);
    out_ = to_child[1];
    in_ = to_parent[0];
  }
  ~CommandLauncher() {
    close(out_);
    close(in_);
    waitpid(pid_, nullptr, 0);
  }

  // The command's exit status (as std::system returns it).
  int Run(const std::string& command) {
    Send(command);
    return static_cast<int>(Receive());
  }
  // Peak resident set (MB) and user + system CPU seconds of the commands
  // run so far.
  double PeakMb() {
    Send(kPeakQuery);
    return Receive() / 1024.0;
  }
  double CpuSeconds() {
    Send(kCpuQuery);
    return Receive() * 1e-6;
  }

 private:
  static constexpr const char* kPeakQuery = "#peak";
  static constexpr const char* kCpuQuery = "#cpu";
  [[noreturn]] static void Serve(int in, int out) {
    while (true) {
      size_t size = 0;
      if (read(in, &size, sizeof(size)) != sizeof(size)) _exit(0);
      std::string command(size, '\0');
      for (size_t got = 0; got < size;) {
        const ssize_t n = read(in, command.data() + got, size - got);
        if (n <= 0) _exit(0);
        got += n;
      }
      long answer;
      rusage usage{};
      getrusage(RUSAGE_CHILDREN, &usage);
      if (command == kPeakQuery) {
        answer = usage.ru_maxrss;
      } else if (command == kCpuQuery) {
        answer = (usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) * 1000000L +
                 usage.ru_utime.tv_usec + usage.ru_stime.tv_usec;
      } else {
        answer = std::system(command.c_str());
      }
      if (write(out, &answer, sizeof(answer)) != sizeof(answer)) _exit(1);
    }
  }
  void Send(const std::string& command) {
    const size_t size = command.size();
    Require(write(out_, &size, sizeof(size)) == sizeof(size) &&
                write(out_, command.data(), size) == static_cast<ssize_t>(size),
            "command launcher: write failed");
  }
  long Receive() {
    long answer = 0;
    Require(read(in_, &answer, sizeof(answer)) == sizeof(answer),
            "command launcher: read failed");
    return answer;
  }
  pid_t pid_ = -1;
  int out_ = -1, in_ = -1;
};
CommandLauncher* launcher = nullptr;

void Colmap(const std::string& command) {
  const std::string full =
      "QT_QPA_PLATFORM=offscreen colmap " + command + " > /dev/null 2>&1";
  Require(launcher->Run(full) == 0, "colmap failed: ", full);
}

void RunColmap(const Args& args, const bench::SequenceDataset& dataset,
               Row* row) {
  const Reconstruction* truth = dataset.truth.get();
  const std::string images = dataset.root.string();
  for (int run = 0; run < args.runs; ++run) {
    const fs::path work = fs::path(args.work) / "colmap";
    fs::remove_all(work);
    fs::create_directories(work / "sparse");
    const std::string db = (work / "database.db").string();
    auto start = Clock::now();
    const double cpu = launcher->CpuSeconds();
    Colmap("feature_extractor --database_path " + db + " --image_path " +
           images +
           " --ImageReader.single_camera 1 --SiftExtraction.use_gpu 0");
    row->extract_s.push_back(SecondsSince(start));
    auto stage = Clock::now();
    Colmap(args.colmap_matcher + "_matcher --database_path " + db +
           " --SiftMatching.use_gpu 0");
    row->match_s.push_back(SecondsSince(stage));
    stage = Clock::now();
    Colmap("mapper --database_path " + db + " --image_path " + images +
           " --output_path " + (work / "sparse").string());
    row->map_s.push_back(SecondsSince(stage));
    row->total_s.push_back(SecondsSince(start));
    row->cpu_s.push_back(launcher->CpuSeconds() - cpu);
    std::vector<Reconstruction> models;
    for (const auto& entry : fs::directory_iterator(work / "sparse"))
      if (IsModelFolder(entry.path()))
        models.push_back(ReadModel(entry.path()));
    row->parts = models.size();
    if (models.empty()) continue;
    const auto largest = std::max_element(
        models.begin(), models.end(), [](const auto& a, const auto& b) {
          return a.images().size() < b.images().size();
        });
    Score(*largest, truth, row);
  }
  row->peak_mb = launcher->PeakMb();
}

void Print(const std::vector<Row>& rows) {
  std::printf(
      "\n| method | images | keys | registered | parts | points | reproj px | "
      "rot median deg | rot mean deg | rot max deg | centre median mm | "
      "centre max mm | focal err %% | k1 | extract s | key images s | "
      "match s | map s | total s | CPU s | peak MB |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|"
      "---|---|---|---|---|---|---|---|---|---|\n");
  for (const Row& r : rows)
    std::printf(
        "| %s | %zu | %zu | %zu | %zu | %zu | %.3f | %.4f | %.4f | %.4f | "
        "%.2f | %.2f | %+.3f | %+.2e | %.1f | %.2f | %.1f | %.1f | %.1f | "
        "%.1f | %.0f |\n",
        r.method.c_str(), r.images, r.keys ? r.keys : r.images, r.registered,
        r.parts, r.points, r.reprojection_px, r.rotation_median_deg,
        r.rotation_mean_deg, r.rotation_max_deg, r.centre_median_mm,
        r.centre_max_mm, r.focal_error_pct, r.distortion_k1,
        Median(r.extract_s), r.key_s.empty() ? 0.0 : Median(r.key_s),
        Median(r.match_s), Median(r.map_s), Median(r.total_s), Median(r.cpu_s),
        r.peak_mb);
  std::printf(
      "\ncores: %u; times are medians of the runs, wall clock "
      "(stage columns) and user+system CPU of the whole run\n",
      std::thread::hardware_concurrency());
}

}  // namespace

int main(int argc, char** argv) {
  CommandLauncher command_launcher;  // first, while the bench is small
  launcher = &command_launcher;
  Args args;
  CLI::App app{
      "`ento3d sfm`'s image-queue SfM on a calibrated real sequence "
      "(Middlebury templeRing by default) side by side with colmap "
      "feature_extractor + matcher + mapper on the same images (CPU): per "
      "method the registered images, mean reprojection error, 3D points, "
      "rotation errors after Sim3 alignment onto the given calibration, "
      "time per stage (median of --runs), peak memory and the core count. "
      "USFM_BENCH_PER_IMAGE=1 in the environment prints each image's "
      "errors.",
      "usfm_bench"};
  bench::SetUpApp(app);
  AddFlags(app, &args);
  if (const std::optional<int> done = bench::Parse(app, argc, argv))
    return *done;
  try {
    if (!fs::is_directory(args.dataset)) {
      std::printf("dataset %s absent; nothing to measure\n",
                  args.dataset.c_str());
      return 0;
    }
    bench::SequenceDataset dataset =
        bench::LoadSequenceDataset(args.dataset, args.par, args.truth);
    const std::vector<fs::path>& images = dataset.images;
    const std::unique_ptr<Reconstruction>& truth = dataset.truth;
    std::unique_ptr<Camera> camera;
    if (truth && !args.guess_focal)
      camera = std::make_unique<Camera>(truth->cameras().begin()->second);
    std::vector<Row> rows;
    Row ours;
    ours.method =
        std::string("ento3d sfm (") +
        FeatureDetectorName(args.options.features.detector) +
        (args.options.features.root_sift ? ", root" : "") +
        (args.options.track_consecutive ? " + klt" : "") +
        (args.options.block_match_consecutive ? " + blocks" : "") +
        (args.key_images.empty() ? "" : ", " + args.key_images + " keys") +
        ", queue " + std::to_string(args.options.sfm.queue_size) + "/" +
        std::to_string(args.options.sfm.queue_step) +
        (camera ? (args.refine_given ? ", given K refined)" : ", given K)")
                : ", guessed f)");
    ours.images = images.size();
    RunOurs(args, dataset, camera.get(), &ours);
    rows.push_back(ours);
    if (args.colmap) {
      Row colmap;
      colmap.method = "colmap 3.8 (cpu, " + args.colmap_matcher + ")";
      colmap.images = images.size();
      RunColmap(args, dataset, &colmap);
      rows.push_back(colmap);
    }
    std::printf("dataset: %s (%zu images)\n", args.dataset.c_str(),
                images.size());
    Print(rows);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "usfm_bench: %s\n", e.what());
    return 2;
  }
  return 0;
}
