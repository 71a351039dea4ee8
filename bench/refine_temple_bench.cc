// Refinement of given poses without a rig, on Middlebury templeRing: the
// calibration (templeR_par.txt, read in millimetres) is perturbed by a
// fixed rotation and a centre shift of a fixed fraction of the camera
// distance, in random directions with a fixed seed, and written as the
// priors of a rig-less folder; then, from the same features and matches:
//   priors      the perturbed poses
//   colmap-1    colmap run naively: one point_triangulator + bundle_adjuster
//   colmap-3    three rounds (40 px first triangulation) + bundle_adjuster
//   colmap-3 fixed focal   the same, the focal length held at the given
//   prior       three rounds with sfm's pose-prior adjustment (RigConfig{}'s
//               1 degree / 1 mm sigmas; then with the centre sigma at the
//               shift's size)
//   mapper      colmap mapper from scratch, aligned onto the prior centres
// Errors are against the GIVEN poses after a Sim3 alignment (the
// refinement's gauge), rotation in degrees, centres in mm and as % of the
// mean camera distance. Prints the median time of each variant over the
// runs, the peak memory (with colmap's processes) and the core count.
//   refine_temple_bench [--dataset DIR] [--work DIR] [--runs R]
//       [--rotation-deg D] [--shift-percent P] [--seed S] [--skip-mapper]
//       [--reuse-matches] [the settings of `ento3d refine`: --rounds N,
//       --prior-loss L, ...]
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "bench/bench_cli.h"
#include "bench/bench_util.h"
#include "bench/pose_bench_row.h"
#include "cli/option_flags.h"
#include "colmap_bridge/colmap_refinement.h"
#include "colmap_bridge/middlebury.h"
#include "core/error.h"
#include "sfm/prior_bundle_adjustment.h"
#include "synth/pose_metrics.h"

using ento3d::bench::Clock;
using ento3d::bench::CpuSeconds;
using ento3d::bench::Median;
using ento3d::bench::PeakRssMiB;
using ento3d::bench::PoseRow;
using ento3d::bench::ScorePoses;
using ento3d::bench::SecondsSince;

namespace fs = std::filesystem;
using namespace ento3d;

namespace {

// The point nearest to all optical axes (the object the ring looks at).
Eigen::Vector3d AxesFocus(const Reconstruction& model) {
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const auto& [id, image] : model.images()) {
    const Eigen::Vector3d d = image.ViewingDirection().normalized();
    const Eigen::Matrix3d p = Eigen::Matrix3d::Identity() - d * d.transpose();
    a += p;
    b += p * image.ProjectionCentre();
  }
  return a.ldlt().solve(b);
}

Eigen::Vector3d RandomUnit(std::mt19937* random) {
  std::normal_distribution<double> normal;
  Eigen::Vector3d v;
  do v = Eigen::Vector3d(normal(*random), normal(*random), normal(*random));
  while (v.norm() < 1e-6);
  return v.normalized();
}

// Each pose turned by `rotation_deg` about a random axis (of the camera
// frame) and its centre moved by `shift_fraction` of its distance to
// `focus` in a random direction.
Reconstruction Perturb(const Reconstruction& given, double rotation_deg,
                       double shift_fraction, const Eigen::Vector3d& focus,
                       unsigned seed) {
  std::mt19937 random(seed);
  Reconstruction perturbed;
  for (const auto& [id, camera] : given.cameras()) perturbed.AddCamera(camera);
  for (const auto& [id, image] : given.images()) {
    Image moved = image;
    const Eigen::Quaterniond turn(
        Eigen::AngleAxisd(rotation_deg * M_PI / 180.0, RandomUnit(&random)));
    const Eigen::Vector3d centre = image.ProjectionCentre();
    const Eigen::Vector3d shifted =
        centre + shift_fraction * (centre - focus).norm() * RandomUnit(&random);
    const Eigen::Quaterniond rotation = turn * image.cam_from_world.rotation;
    moved.cam_from_world = Rigid3(rotation, -(rotation * shifted));
    perturbed.AddImage(moved);
  }
  return perturbed;
}

struct Args {
  fs::path dataset =
      fs::path(ENTO3D_DATASETS_DIR) / "middlebury" / "templeRing";
  fs::path work = fs::temp_directory_path() / "refine_temple_bench";
  int runs = 1;                // each variant's time is their median
  double rotation_deg = 1.0;   // each pose turned by this, random axis
  double shift_percent = 1.0;  // each centre moved by this % of its distance
  unsigned seed = 7;           // of the random axes and directions
  bool skip_mapper = false;
  // The settings every variant starts from (--reuse-matches: reuse the
  // features and matches of an earlier run in --work).
  ColmapRefineOptions refine;
  PriorBundleAdjustmentOptions prior;  // the sigmas: refine's uncertainty
};

// The settings' flags, as `ento3d refine` names them.
void DescribeOptions(OptionSet<Args>* set) {
  set->Include("", &Args::refine);
  set->Include("prior", &Args::prior);
}

void AddFlags(CLI::App& app, Args* args) {
  app.add_option("--dataset", args->dataset,
                 "Middlebury templeRing folder (with templeR_par.txt)")
      ->type_name("DIR")
      ->capture_default_str();
  app.add_option("--work", args->work,
                 "Rig-less folder written here: images/ linked, the "
                 "perturbed priors in sparse/")
      ->type_name("DIR")
      ->capture_default_str();
  bench::AddRunsFlag(app, &args->runs,
                     "Runs of each variant (at least 1); times are their "
                     "median");
  app.add_option("--rotation-deg", args->rotation_deg,
                 "Each given pose is turned by this many degrees about a "
                 "random axis")
      ->capture_default_str();
  app.add_option("--shift-percent", args->shift_percent,
                 "Each camera centre is moved by this percentage of its "
                 "distance to the object, in a random direction")
      ->capture_default_str();
  app.add_option("--seed", args->seed, "Seed of the random axes and directions")
      ->capture_default_str();
  app.add_flag("--skip-mapper", args->skip_mapper,
               "Leave out the colmap mapper from scratch");
  app.add_flag("--reuse-matches", args->refine.reuse_matches,
               "Reuse the features and matches of an earlier run in --work");
  cli::AddOptionFlags(
      &app, args, "Refinement options",
      {"reuse-matches", "prior-rotation-sigma-deg", "prior-position-sigma-mm"});
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  CLI::App app{
      "Refinement of given poses without a rig, on Middlebury templeRing: "
      "the calibration is perturbed by a fixed rotation and centre shift in "
      "random directions (fixed seed) and written as the priors of a "
      "rig-less folder; then colmap (1 and 3 rounds, fixed focal, mapper) "
      "and sfm's pose-prior adjustment, from the same features and matches, "
      "are scored against the given poses after a Sim3 alignment, with the "
      "median time of each variant, the peak memory and the core count.",
      "refine_temple_bench"};
  bench::SetUpApp(app);
  AddFlags(app, &args);
  if (const std::optional<int> done = bench::Parse(app, argc, argv))
    return *done;
  std::string error;
  if (!CheckDeclaredRanges(args, &error) || !args.refine.Check(&error) ||
      !args.prior.Check(&error)) {
    std::fprintf(stderr, "refine_temple_bench: %s (see --help)\n",
                 error.c_str());
    return bench::kExitUsage;
  }
  const fs::path& dataset = args.dataset;
  const fs::path& work = args.work;
  const fs::path par = dataset / "templeR_par.txt";
  std::error_code ec;
  if (!fs::is_regular_file(par, ec)) {
    std::printf(
        "refine_temple_bench: skipped: %s is absent (the shared "
        "Middlebury templeRing dataset, ../shared/datasets)\n",
        par.string().c_str());
    return 0;
  }
  try {
    MiddleburyOptions reader;
    reader.scale = 1000.0;  // millimetres, ento3d's unit
    const Reconstruction given = ReadMiddleburyPar(par, reader);
    const Eigen::Vector3d focus = AxesFocus(given);
    double distance = 0;
    for (const auto& [id, image] : given.images())
      distance += (image.ProjectionCentre() - focus).norm();
    distance /= given.images().size();
    const Reconstruction priors = Perturb(
        given, args.rotation_deg, args.shift_percent / 100.0, focus, args.seed);

    // A rig-less folder: images/ linked, the perturbed priors in sparse/.
    fs::create_directories(work / "images");
    for (const auto& [id, image] : given.images()) {
      const fs::path link = work / "images" / image.name;
      if (!fs::exists(fs::symlink_status(link)))
        fs::create_symlink(fs::absolute(dataset / image.name), link);
    }
    fs::remove_all(work / "sparse");
    WriteModel(work / "sparse", priors, ModelFormat::kBinary);

    ColmapRefineOptions base = args.refine;
    ColmapRefineSummary matching;
    const double cpu0 = CpuSeconds(RUSAGE_CHILDREN);
    auto start = Clock::now();
    PrepareColmapMatches(work, base, &matching);
    const double matching_seconds = SecondsSince(start);
    const double matching_cpu = CpuSeconds(RUSAGE_CHILDREN) - cpu0;
    base.reuse_matches = true;

    std::vector<PoseRow> rows;
    PoseRow prior_row;
    prior_row.name = "priors";
    ScorePoses(priors, given, &prior_row);
    rows.push_back(prior_row);

    auto variant = [&](const std::string& name, ColmapRefineOptions options,
                       bool pose_prior) {
      PoseRow row;
      row.name = name;
      try {
        for (int run = 0; run < args.runs; ++run) {
          ReconstructionAdjuster adjuster;
          if (pose_prior) {
            adjuster = [&](int, Reconstruction* r) {
              std::map<image_t, Rigid3> map;
              for (const auto& [id, image] : priors.images())
                map[id] = image.cam_from_world;
              // The sigmas: the variant's uncertainty (RigConfig{}'s).
              PriorBundleAdjustmentOptions o = args.prior;
              o.rotation_sigma_deg = options.uncertainty.rotation_deg;
              o.position_sigma_mm = options.uncertainty.position_mm;
              return PriorBundleAdjust(map, o, r).FullReport();
            };
          }
          options.refiner_name = name;
          const auto t0 = Clock::now();
          const ColmapRefineSummary s =
              RefineWithColmap(work, options, adjuster);
          row.seconds.push_back(SecondsSince(t0));
          row.reprojection_px = s.reprojection_after_px;
          row.points = s.final_points;
          row.note = s.stopped_early;
        }
        ScorePoses(ReadModel(work / "sparse"), given, &row);
      } catch (const Error& e) {
        row.note = e.what();
      }
      rows.push_back(row);
    };
    ColmapRefineOptions naive = base;
    naive.rounds = 1;
    naive.first_round_max_error_px = 0;
    variant("colmap-1", naive, false);
    variant("colmap-3", base, false);
    ColmapRefineOptions fixed_focal = base;
    fixed_focal.refine_focal_length = false;
    variant("colmap-3 fixed focal", fixed_focal, false);
    variant("prior", base, true);
    ColmapRefineOptions loose = base;  // sigma of the perturbation's size
    loose.uncertainty.position_mm = args.shift_percent / 100.0 * distance;
    variant("prior, centre sigma = shift", loose, true);
    if (!args.skip_mapper) {
      PoseRow row;
      row.name = "mapper";
      try {
        for (int run = 0; run < args.runs; ++run) {
          ColmapRefineSummary s;
          const auto t0 = Clock::now();
          const Reconstruction mapped = MapWithoutPriors(work, base, &s);
          row.seconds.push_back(SecondsSince(t0));
          row.reprojection_px = s.reprojection_after_px;
          row.points = s.final_points;
          ScorePoses(mapped, given, &row);
        }
      } catch (const Error& e) {
        row.note = e.what();
      }
      rows.push_back(row);
    }

    std::printf(
        "refine_temple_bench: %s, %zu views, priors perturbed by %.2f deg "
        "and %.2f %% of the camera distance (%.1f mm mean), seed %u; %u "
        "cores; features + matching %.1f s wall, %.1f s CPU (%zu of %zu "
        "pairs verified, median %ld inliers per view)\n",
        dataset.string().c_str(), given.images().size(), args.rotation_deg,
        args.shift_percent, distance, args.seed,
        std::thread::hardware_concurrency(), matching_seconds, matching_cpu,
        matching.verified_pairs, matching.listed_pairs,
        matching.median_view_inliers);
    std::printf(
        "| variant | views | rot mean (deg) | rot max | centre mean (mm) | "
        "centre max (mm) | centre mean (%% dist) | centre max (%% dist) | "
        "reproj (px) | points | time (s, median of %d) |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n",
        args.runs);
    for (const PoseRow& r : rows) {
      std::printf(
          "| %s | %zu | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %zu "
          "| %.1f |%s%s\n",
          r.name.c_str(), r.registered, r.rotation_mean, r.rotation_max,
          r.centre_mean, r.centre_max, 100 * r.centre_mean / distance,
          100 * r.centre_max / distance, r.reprojection_px, r.points,
          Median(r.seconds), r.note.empty() ? "" : " note: ", r.note.c_str());
    }
    std::printf(
        "peak memory %.0f MiB (largest of this process and colmap's); "
        "colmap CPU %.1f s in all\n",
        PeakRssMiB(true), CpuSeconds(RUSAGE_CHILDREN));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "refine_temple_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
