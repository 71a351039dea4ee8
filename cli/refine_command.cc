// ento3d refine FOLDER: the rig poses refined against the images. COLMAP
// extracts and matches features and triangulates from the poses
// (colmap_bridge); the adjustment is colmap's bundle_adjuster (--refiner
// colmap) or sfm's rig-model or pose-prior adjustment (--refiner rig|prior)
// on the tracks colmap triangulated. This file only wires the two.
// Without rig.yaml the poses refined are a given model's (FOLDER/sparse,
// e.g. from `ento3d import middlebury`); only colmap and prior apply then.
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <string>

#include "cli/commands.h"
#include "cli/option_flags.h"
#include "colmap_bridge/colmap_refinement.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/rig_config_io.h"
#include "sfm/prior_bundle_adjustment.h"
#include "sfm/rig_bundle_adjustment.h"
#include "sfm/rig_refinement_rounds.h"

namespace fs = std::filesystem;

namespace ento3d::cli {
namespace {

struct RefineCommandOptions {
  std::string folder;  // the specimen folder
  // rig | prior | colmap; "auto": rig with a rig.yaml, prior without.
  std::string refiner = "auto";
  bool text = false;       // FOLDER/sparse as a text model
  bool fix_focal = false;  // hold the focal length
  ColmapRefineOptions colmap;
  RigBundleAdjustmentOptions rig;
  PriorBundleAdjustmentOptions prior;
};

// The flags of the declared settings: colmap's as they are, the rig and
// prior adjusters' under rig- and prior- (they share names such as loss).
void DescribeOptions(OptionSet<RefineCommandOptions>* set) {
  set->Include("", &RefineCommandOptions::colmap);
  set->Include("rig", &RefineCommandOptions::rig);
  set->Include("prior", &RefineCommandOptions::prior);
}

// Every declared name of Options but `keep`: the skip set of
// AddOptionFlags that adds the flag of `keep` alone.
template <typename Options>
std::set<std::string> AllNamesBut(const std::string& keep) {
  // Held: fields() of a temporary would not outlive the loop's start.
  const OptionSet<Options> set = DeclaredOptions<Options>();
  std::set<std::string> names;
  for (const OptionField& field : set.fields())
    if (field.name != keep) names.insert(field.name);
  return names;
}

ReconstructionAdjuster PriorAdjuster(const fs::path& prior_model,
                                     const PriorBundleAdjustmentOptions& o) {
  return [=](int, Reconstruction* reconstruction) {
    std::map<image_t, Rigid3> priors;
    const Reconstruction prior = ReadModel(prior_model);  // outlives the loop
    for (const auto& [id, image] : prior.images())
      priors[id] = image.cam_from_world;
    return PriorBundleAdjust(priors, o, reconstruction).FullReport();
  };
}

void RunRefine(RefineCommandOptions options) {
  const fs::path folder(options.folder);
  std::error_code ec;
  const bool has_rig = fs::is_regular_file(folder / "rig.yaml", ec);
  if (options.refiner == "auto") options.refiner = has_rig ? "rig" : "prior";
  Require<OptionError>(has_rig || options.refiner != "rig", folder.string(),
                       ": --refiner rig needs rig.yaml (it estimates the "
                       "rig's parameters); without a rig use --refiner "
                       "colmap or prior");
  const RigConfig rig =
      has_rig ? LoadRigConfig(folder / "rig.yaml") : RigConfig{};
  ColmapRefineOptions colmap = options.colmap;
  colmap.refiner_name = options.refiner;
  if (options.text) colmap.output_format = ModelFormat::kText;
  colmap.refine_focal_length = !options.fix_focal;
  options.rig.refine_focal_length = !options.fix_focal;
  options.prior.refine_focal_length = !options.fix_focal;
  const RigUncertainty& sigmas = has_rig ? rig.uncertainty : colmap.uncertainty;
  options.prior.rotation_sigma_deg = sigmas.rotation_deg;
  options.prior.position_sigma_mm = sigmas.position_mm;
  // Every setting checked before colmap runs. The adjusters' errors start
  // with the field's name; their flags have it after rig- or prior- (but
  // --min-significance).
  std::string error;
  Require<OptionError>(colmap.Check(&error), error);
  if (!options.rig.Check(&error)) {
    throw OptionError(error.rfind("min-significance", 0) == 0 ? error
                                                              : "rig-" + error);
  }
  if (!options.prior.Check(&error)) throw OptionError("prior-" + error);

  ReconstructionAdjuster adjuster;
  std::shared_ptr<RigRefinementRounds> rig_rounds;
  if (options.refiner == "rig") {
    rig_rounds =
        std::make_shared<RigRefinementRounds>(rig, options.rig, colmap.rounds);
    adjuster = [rig_rounds](int round, Reconstruction* reconstruction) {
      return rig_rounds->Adjust(round, reconstruction);
    };
  } else if (options.refiner == "prior") {
    adjuster = PriorAdjuster(folder / "colmap" / "sparse" / "0", options.prior);
  }
  const ColmapRefineSummary summary =
      RefineWithColmap(folder, colmap, adjuster);
  std::printf("%s", summary.Report().c_str());
  if (!summary.adjuster_reports.empty()) {
    std::printf("%s", summary.adjuster_reports.back().c_str());
  }
  if (options.refiner == "rig") {
    const RigBundleAdjustmentSummary& rig_summary = rig_rounds->last();
    const fs::path fragment = summary.output / "rig_refined.yaml";
    const fs::path parameters = summary.output / "rig_refined.json";
    WriteFileAtomically(fragment, rig_summary.RigYamlFragment(rig));
    WriteFileAtomically(parameters, rig_summary.ToJson());
    std::printf(
        "wrote %s (paste into rig.yaml to recalibrate the rig) and %s (each "
        "parameter's estimate, standard deviation and significance)\n",
        fragment.string().c_str(), parameters.string().c_str());
  }
  std::printf("wrote %s (%s model) and %s\n", summary.output.string().c_str(),
              ModelFormatName(colmap.output_format).c_str(),
              (summary.output / "refine_summary.json").string().c_str());
}

}  // namespace

void AddRefineCommand(CLI::App& app) {
  auto options = std::make_shared<RefineCommandOptions>();
  ColmapRefineOptions& c = options->colmap;
  CLI::App* cmd = app.add_subcommand(
      "refine",
      "Refine the rig poses (or, without rig.yaml, given poses in sparse/) "
      "against the images: COLMAP features, matching of neighbouring "
      "views, triangulation from the priors, bundle adjustment (colmap's, "
      "or the rig-model / pose-prior one) -> sparse/");
  cmd->add_option("folder", options->folder,
                  "Specimen folder with rig.yaml, images/ and masks/; or, "
                  "without a rig, images/ and the prior poses in sparse/")
      ->required();
  cmd->add_option("--refiner", options->refiner,
                  "rig: estimate the rig's parameters; prior: free poses "
                  "held near their priors; colmap: colmap's bundle_adjuster "
                  "(nothing holds the views near the priors); auto: rig "
                  "with a rig.yaml, prior without")
      ->check(CLI::IsMember({"auto", "colmap", "rig", "prior"}))
      ->capture_default_str();
  // The declared settings; the fields below have flags of their own (bare
  // flags, an inverted one, one that sets three fields, and --text).
  AddOptionFlags(
      cmd, options.get(), "Refine options",
      {"upright", "guided", "exhaustive", "reuse-matches",
       "refine-focal-length", "output-format", "rig-refine-focal-length",
       "rig-min-significance", "prior-refine-focal-length",
       "prior-rotation-sigma-deg", "prior-position-sigma-mm"});
  // The rig's significance threshold keeps its unprefixed --min-significance.
  AddOptionFlags(cmd, &options->rig, "Refine options (rig)",
                 AllNamesBut<RigBundleAdjustmentOptions>("min-significance"));
  cmd->add_flag("--exhaustive", c.pairs.exhaustive,
                "Match every pair instead of the rig's neighbours");
  cmd->add_option("--priors", c.priors,
                  "Without a rig: the prior model (default: FOLDER/sparse)");
  cmd->add_option("--rotation-sigma", c.uncertainty.rotation_deg,
                  "Without a rig: prior rotation standard deviation, degrees "
                  "(rig.yaml's uncertainty otherwise)")
      ->capture_default_str();
  cmd->add_option("--position-sigma", c.uncertainty.position_mm,
                  "Without a rig: prior centre standard deviation, in the "
                  "priors' units")
      ->capture_default_str();
  cmd->add_flag("!--rotated-features", c.features.upright,
                "Orientation-invariant SIFT instead of upright features");
  cmd->add_flag("--guided", c.features.guided_matching,
                "Epipolar-guided matching");
  cmd->add_flag("--reuse-matches", c.reuse_matches,
                "Keep the features and matches already in FOLDER/colmap");
  cmd->add_flag("--fix-focal", options->fix_focal,
                "Hold the focal length at rig.yaml's");
  cmd->add_option("--colmap", c.runner.executable,
                  "The colmap executable (a path or a name on PATH)")
      ->capture_default_str();
  cmd->add_flag("--text", options->text,
                "Write sparse/ as a text model (default: binary)");
  cmd->callback([options] { RunRefine(*options); });
}

}  // namespace ento3d::cli
