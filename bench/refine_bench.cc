// Pose refinement from the rig's nominal priors on a synthetic specimen
// rendered with a perturbed rig (or on a folder given with --folder), all
// variants from the same features and matches:
//   priors      the nominal rig poses
//   colmap-1    colmap run naively: one point_triangulator + bundle_adjuster
//   colmap-3    three rounds (40 px first triangulation) + bundle_adjuster
//   mapper      colmap mapper from scratch, aligned onto the prior centres
//   rig         three rounds with sfm's rig-model adjustment
//   prior       three rounds with sfm's pose-prior adjustment
// Pose errors are scored against truth/poses.json after a similarity
// alignment (the refinement's gauge: scale and the rotation about the pan
// axis). Also prints the recovered rig parameters against the truth with
// their standard deviations, the median time of each variant, the peak
// memory and the core count.
//   refine_bench [--width W] [--views TxP] [--folder DIR] [--runs R]
//       [the settings of `ento3d refine`: --rounds N, --rig-loss L, ...]
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "bench/bench_cli.h"
#include "bench/bench_util.h"
#include "bench/pose_bench_row.h"
#include "cli/option_flags.h"
#include "colmap_bridge/colmap_refinement.h"
#include "core/error.h"
#include "core/rig_config_io.h"
#include "sfm/prior_bundle_adjustment.h"
#include "sfm/rig_bundle_adjustment.h"
#include "sfm/rig_refinement_rounds.h"
#include "sfm/synthetic_tracks.h"
#include "synth/pose_metrics.h"
#include "synth/specimen_folder.h"
#include "synth/truth_io.h"

using ento3d::bench::Median;
using ento3d::bench::PeakRssMiB;
using ento3d::bench::PoseRow;
using ento3d::bench::ScorePoses;
using ento3d::bench::SecondsSince;

namespace fs = std::filesystem;
using namespace ento3d;

namespace {

struct Args {
  int width = 640;           // of the rendered views; their height is 3/4 of it
  int tilts = 3, pans = 20;  // the rendered view grid, TxP
  std::string folder;        // a rendered synth folder instead of a new render
  int runs = 1;              // each variant's time is their median
  bool skip_mapper = false;
  // The settings every variant starts from (the features and matches are
  // always reused from an earlier `ento3d refine` run).
  ColmapRefineOptions refine;
  RigBundleAdjustmentOptions rig;
  PriorBundleAdjustmentOptions prior;  // the sigmas: rig.yaml's uncertainty
};

// The settings' flags, as `ento3d refine` names them.
void DescribeOptions(OptionSet<Args>* set) {
  set->Include("", &Args::refine);
  set->Include("rig", &Args::rig);
  set->Include("prior", &Args::prior);
}

void AddFlags(CLI::App& app, Args* args) {
  app.add_option("--width", args->width,
                 "Width W of the rendered views (height 3/4 of it)")
      ->check(bench::AtLeast(1))
      ->capture_default_str();
  bench::AddViewsFlag(app, &args->tilts, &args->pans,
                      "Rendered view grid: T tilts x P pans");
  app.add_option("--folder", args->folder,
                 "A rendered synth folder to use instead of rendering one "
                 "into the temporary folder")
      ->type_name("DIR");
  bench::AddRunsFlag(app, &args->runs,
                     "Runs of each variant (at least 1); times are their "
                     "median");
  app.add_flag("--skip-mapper", args->skip_mapper,
               "Leave out the colmap mapper from scratch");
  cli::AddOptionFlags(
      &app, args, "Refinement options",
      {"reuse-matches", "prior-rotation-sigma-deg", "prior-position-sigma-mm"});
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  CLI::App app{
      "Pose refinement from the rig's nominal priors on a synthetic specimen "
      "rendered with a perturbed rig (or on a folder given with --folder): "
      "the nominal priors, colmap (1 and 3 rounds, mapper from scratch) and "
      "sfm's rig-model and pose-prior adjustments, all from the same "
      "features and matches, scored against truth/poses.json after a "
      "similarity alignment; with the recovered rig parameters, the median "
      "time of each variant, the peak memory and the core count.",
      "refine_bench"};
  bench::SetUpApp(app);
  AddFlags(app, &args);
  if (const std::optional<int> done = bench::Parse(app, argc, argv))
    return *done;
  std::string error;
  if (!CheckDeclaredRanges(args, &error) || !args.refine.Check(&error) ||
      !args.rig.Check(&error) || !args.prior.Check(&error)) {
    std::fprintf(stderr, "refine_bench: %s (see --help)\n", error.c_str());
    return bench::kExitUsage;
  }
  try {
    fs::path folder = args.folder;
    if (folder.empty()) {
      folder = fs::temp_directory_path() /
               ("ento3d_refine_bench_" + std::to_string(args.width));
      SynthOptions synth;
      synth.rig.width = args.width;
      synth.rig.height = args.width * 3 / 4;
      synth.rig.tilt_count = args.tilts;
      synth.rig.pan_count = args.pans;
      synth.rig.slices = 1;
      synth.perturb = 1.0;
      synth.with_masks = true;
      synth.force = true;
      std::fprintf(stderr, "rendering %s\n", folder.string().c_str());
      WriteSyntheticSpecimen(synth, folder);
    }
    const RigConfig nominal = LoadRigConfig(folder / "rig.yaml");
    const RigConfig true_rig = LoadRigConfig(folder / "truth/rig_true.yaml");
    const Reconstruction truth = ReadPosesJson(folder / "truth/poses.json");
    std::vector<PoseRow> rows;

    PoseRow priors;
    priors.name = "priors";
    ScorePoses(RigModel(nominal).MakeReconstruction(0), truth, &priors);
    rows.push_back(priors);

    ColmapRefineOptions base = args.refine;
    base.reuse_matches = true;  // from an earlier `ento3d refine` run
    ColmapRefineSummary matching;
    auto start = std::chrono::steady_clock::now();
    PrepareColmapMatches(folder, base, &matching);
    const double matching_seconds = SecondsSince(start);
    base.reuse_matches = true;

    RigBundleAdjustmentSummary rig_summary;
    auto variant = [&](const std::string& name, ColmapRefineOptions options,
                       const std::string& adjust) {
      PoseRow row;
      row.name = name;
      for (int run = 0; run < args.runs; ++run) {
        double solve = 0;
        ReconstructionAdjuster adjuster;
        std::shared_ptr<RigRefinementRounds> rig_rounds;
        if (adjust == "rig") {
          // As `ento3d refine --refiner rig` does.
          rig_rounds = std::make_shared<RigRefinementRounds>(nominal, args.rig,
                                                             options.rounds);
          adjuster = [rig_rounds](int round, Reconstruction* r) {
            return rig_rounds->Adjust(round, r);
          };
        } else if (adjust == "prior") {
          adjuster = [&](int, Reconstruction* r) {
            std::map<image_t, Rigid3> priors_map;
            const Reconstruction prior_poses =
                RigModel(nominal).MakeReconstruction(0);  // outlives the loop
            for (const auto& [id, image] : prior_poses.images())
              priors_map[id] = image.cam_from_world;
            PriorBundleAdjustmentOptions o = args.prior;
            o.rotation_sigma_deg = nominal.uncertainty.rotation_deg;
            o.position_sigma_mm = nominal.uncertainty.position_mm;
            const auto s = PriorBundleAdjust(priors_map, o, r);
            solve += s.report.solve_seconds;
            return s.FullReport();
          };
        }
        options.refiner_name = name;
        const auto t0 = std::chrono::steady_clock::now();
        const ColmapRefineSummary s =
            RefineWithColmap(folder, options, adjuster);
        row.seconds.push_back(SecondsSince(t0));
        if (rig_rounds) {
          rig_summary = rig_rounds->last();
          solve = rig_rounds->solve_seconds();
        }
        row.solve_seconds.push_back(solve);
        row.reprojection_px = s.reprojection_after_px;
        row.points = s.final_points;
      }
      ScorePoses(ReadModel(folder / "sparse"), truth, &row);
      rows.push_back(row);
    };
    // colmap's adjuster is scored however far it drifts: the refusal of
    // untrusted results (max_suspicious_fraction) would stop the bench.
    ColmapRefineOptions unguarded = base;
    unguarded.max_suspicious_fraction = 1.0;
    ColmapRefineOptions naive = unguarded;
    naive.rounds = 1;
    naive.first_round_max_error_px = 0;
    variant("colmap-1", naive, "");
    variant("colmap-3", unguarded, "");
    if (!args.skip_mapper) {
      PoseRow row;
      row.name = "mapper";
      try {
        ColmapRefineSummary s;
        const auto t0 = std::chrono::steady_clock::now();
        const Reconstruction mapped = MapWithoutPriors(folder, base, &s);
        row.seconds.push_back(SecondsSince(t0));
        row.reprojection_px = s.reprojection_after_px;
        row.points = s.final_points;
        ScorePoses(mapped, truth, &row);
      } catch (const Error& e) {
        std::fprintf(stderr, "mapper failed: %s\n", e.what());
      }
      rows.push_back(row);
    }
    variant("prior", base, "prior");
    variant("rig", base, "rig");  // last: FOLDER/sparse keeps its result

    std::printf(
        "refine_bench: %s, %zu views at %dx%d, %u cores; features + "
        "matching %.1f s (%zu of %zu pairs verified, median %ld inliers per "
        "view)\n",
        folder.string().c_str(), truth.images().size(), nominal.camera.width,
        nominal.camera.height, std::thread::hardware_concurrency(),
        matching_seconds, matching.verified_pairs, matching.listed_pairs,
        matching.median_view_inliers);
    std::printf(
        "| variant | views | rot mean (deg) | rot max | centre mean (mm) | "
        "centre max | reproj (px) | points | time (s) | solve (s) |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n");
    for (const PoseRow& r : rows) {
      std::printf(
          "| %s | %zu | %.4f | %.4f | %.4f | %.4f | %.3f | %zu | %.1f | "
          "%.2f |\n",
          r.name.c_str(), r.registered, r.rotation_mean, r.rotation_max,
          r.centre_mean, r.centre_max, r.reprojection_px, r.points,
          Median(r.seconds), Median(r.solve_seconds));
    }
    std::printf(
        "\nrig parameters (rig refiner; pan zero offset, pan axis offset z "
        "and distance are gauge and held; tilt zero offset and camera "
        "offset are absorbed by equivalent parameters):\n"
        "| parameter | nominal | true | true, equivalent | estimated | std "
        "dev | |est-equivalent|/std |\n|---|---|---|---|---|---|---|\n");
    const auto nominal_p = PackRigGeometry(nominal.geometry);
    const auto true_p = PackRigGeometry(true_rig.geometry);
    const auto est_p = PackRigGeometry(rig_summary.estimated_geometry);
    // The true rig in the estimated parameters: the same adjustment from
    // the nominal rig on noise-free tracks of the true rig. Held parameters
    // (tilt zero offset, camera offset) are absorbed the same way, so the
    // estimate is compared with what it can recover.
    Reconstruction exact =
        testing::MakeObservedScene(RigModel(true_rig), 2000, 0.0, 7);
    for (auto& [id, image] : exact.images()) {
      image.cam_from_world =
          RigModel(nominal).CamFromWorld(RigModel(nominal).views()[id - 1]);
    }
    exact.camera(exact.cameras().begin()->first) =
        RigModel(nominal).MakeCamera();
    RigBundleAdjustmentOptions exact_options = args.rig;
    exact_options.compute_covariance = false;
    const RigBundleAdjustmentSummary equivalent =
        RigBundleAdjust(RigModel(nominal), exact_options, &exact);
    const auto equivalent_p = PackRigGeometry(equivalent.geometry);
    for (int i = 0; i < kNumRigGeometryParams; ++i) {
      if (nominal_p[i] == true_p[i] && !rig_summary.geometry_refined[i])
        continue;
      const double sd = rig_summary.geometry_stddev[i];
      std::printf(
          "| %s%s | %.5g | %.5g | %.5g | %.5g | %.2g | %s |\n",
          RigGeometryParamName(i),
          rig_summary.geometry_refined[i] ? "" : " (held)", nominal_p[i],
          true_p[i], equivalent_p[i], est_p[i], sd,
          sd > 0 ? std::to_string(std::abs(est_p[i] - equivalent_p[i]) / sd)
                       .c_str()
                 : "-");
    }
    const double true_f = ReadPosesJson(folder / "truth/poses.json")
                              .cameras()
                              .begin()
                              ->second.params[0];
    std::printf(
        "| focal (px) | %.5g | %.5g | %.5g | %.5g | %.2g | %.2f |\n",
        RigModel(nominal).MakeCamera().params[0], true_f,
        equivalent.camera_params[0], rig_summary.estimated_camera_params[0],
        rig_summary.camera_stddev.empty() ? 0.0 : rig_summary.camera_stddev[0],
        rig_summary.camera_stddev.empty() || rig_summary.camera_stddev[0] <= 0
            ? 0.0
            : std::abs(rig_summary.estimated_camera_params[0] -
                       equivalent.camera_params[0]) /
                  rig_summary.camera_stddev[0]);
    std::printf(
        "largest change from the nominal rig %.2f sigma: %s\n",
        rig_summary.largest_change_sigmas,
        rig_summary.kept_nominal
            ? "not significant, the estimate above is discarded and the "
              "nominal rig kept"
            : "significant, the estimate is kept");
    std::printf("\npeak memory %.0f MiB (this process or one colmap step)\n",
                PeakRssMiB(true));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "refine_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
