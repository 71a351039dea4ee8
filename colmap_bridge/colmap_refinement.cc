#include "colmap_bridge/colmap_refinement.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <sstream>

#include "colmap_bridge/colmap_project.h"
#include "colmap_bridge/database.h"
#include "colmap_bridge/prior_pairs.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/logging.h"
#include "core/rig_config_io.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

std::string Flag(bool value) { return value ? "1" : "0"; }
std::string Num(double value) { return StrCat(value); }

std::string Stem(const std::string& name) {
  return fs::path(name).stem().string();
}

struct Project {
  fs::path root, database, images, masks, logs, work;
  explicit Project(const fs::path& specimen)
      : root(specimen / "colmap"),
        database(root / "database.db"),
        images(root / "images"),
        masks(root / "masks"),
        logs(root / "logs"),
        work(root / "refine") {}
};

// Per-image sum of verified inliers over all pairs.
std::map<image_t, long> ViewInliers(const Database& database,
                                    size_t* verified_pairs) {
  std::map<image_t, long> inliers;
  *verified_pairs = 0;
  for (const image_pair_t pair_id : database.ReadTwoViewGeometryPairIds()) {
    const auto [id1, id2] = ImagePairFromPairId(pair_id);
    const TwoViewGeometry geometry = database.ReadTwoViewGeometry(id1, id2);
    if (geometry.inlier_matches.empty()) continue;
    ++*verified_pairs;
    inliers[id1] += static_cast<long>(geometry.inlier_matches.size());
    inliers[id2] += static_cast<long>(geometry.inlier_matches.size());
  }
  return inliers;
}

bool HasRig(const fs::path& specimen) {
  std::error_code ec;
  return fs::is_regular_file(specimen / "rig.yaml", ec);
}

// The prior poses of a folder without a rig: options.priors, else
// FOLDER/sparse (`ento3d import middlebury`'s output) unless that is an
// earlier refinement (it has refine_summary.json), whose priors the
// project's sparse/0 still holds.
fs::path PriorModelPath(const fs::path& specimen,
                        const ColmapRefineOptions& options) {
  if (!options.priors.empty()) {
    Require<FileError>(IsModelFolder(options.priors), options.priors.string(),
                       ": not a COLMAP model folder (cameras, images, "
                       "points3D as .bin or .txt)");
    return options.priors;
  }
  std::error_code ec;
  const fs::path sparse = specimen / "sparse";
  const fs::path saved = Project(specimen).root / "sparse" / "0";
  if (IsModelFolder(sparse) &&
      !fs::exists(sparse / "refine_summary.json", ec)) {
    return sparse;
  }
  if (IsModelFolder(saved)) {
    LogInfo("refine: ", sparse.string(), " is an earlier refinement; ",
            "refining from the priors saved in ", saved.string());
    return saved;
  }
  throw FileError(StrCat(
      specimen.string(), ": no rig.yaml and no prior poses in ",
      sparse.string(), "; write them with `ento3d import middlebury PAR --out ",
      sparse.string(), "` (or any COLMAP model there), or pass --priors"));
}

RigUncertainty UncertaintyOf(const fs::path& specimen,
                             const ColmapRefineOptions& options) {
  return HasRig(specimen) ? LoadRigConfig(specimen / "rig.yaml").uncertainty
                          : options.uncertainty;
}

// FOLDER/colmap/ from rig.yaml's analytic poses, or from the prior model
// without a rig; returns the export summary.
ColmapExportSummary ExportPriors(const fs::path& specimen,
                                 const Project& project,
                                 const ColmapRefineOptions& options) {
  ColmapExportOptions export_options;
  export_options.overwrite = true;
  if (HasRig(specimen))
    return ExportColmapProject(specimen, project.root, export_options);
  const fs::path source = PriorModelPath(specimen, options);
  LogInfo("refine: no rig.yaml; the priors are the model in ", source.string());
  const Reconstruction priors = ReadModel(source);
  return ExportColmapProjectFromModel(priors, specimen / "images",
                                      specimen / "masks", project.root,
                                      export_options);
}

void ExtractAndMatch(const fs::path& specimen, const Project& project,
                     const ColmapRunner& runner,
                     const ColmapRefineOptions& options,
                     ColmapRefineSummary* summary) {
  const bool has_rig = HasRig(specimen);
  const ColmapExportSummary exported = ExportPriors(specimen, project, options);
  const ColmapFeatureOptions& f = options.features;
  std::vector<std::string> extract = {"--database_path",
                                      project.database.string(),
                                      "--image_path",
                                      project.images.string(),
                                      "--ImageReader.single_camera",
                                      Flag(has_rig),
                                      "--SiftExtraction.use_gpu",
                                      "0",
                                      "--SiftExtraction.num_threads",
                                      StrCat(f.num_threads),
                                      "--SiftExtraction.peak_threshold",
                                      Num(f.peak_threshold),
                                      "--SiftExtraction.upright",
                                      Flag(f.upright),
                                      "--SiftExtraction.max_num_features",
                                      StrCat(f.max_num_features),
                                      "--SiftExtraction.first_octave",
                                      StrCat(f.first_octave),
                                      "--SiftExtraction.num_octaves",
                                      StrCat(f.num_octaves)};
  if (exported.num_masks > 0) {
    extract.insert(extract.end(),
                   {"--ImageReader.mask_path", project.masks.string()});
  }
  LogInfo("refine: extracting features of ", exported.num_images,
          " images (colmap feature_extractor)");
  summary->steps.push_back(runner.RunOrThrow(
      "feature_extractor", extract, project.logs / "feature_extractor.log"));

  // The pair list: rig neighbours, or nearest prior viewing directions.
  const Database database = Database::Open(project.database, true);
  std::vector<std::pair<std::string, std::string>> pairs;
  if (has_rig) {
    const RigModel rig(LoadRigConfig(specimen / "rig.yaml"));
    std::map<std::string, const RigView*> view_by_stem;
    for (const RigView& v : rig.views()) view_by_stem[v.name] = &v;
    std::vector<RigView> views;
    std::vector<std::string> names;
    for (const DatabaseImage& image : database.ReadAllImages()) {
      auto it = view_by_stem.find(Stem(image.name));
      if (it == view_by_stem.end()) continue;
      views.push_back(*it->second);
      names.push_back(image.name);
    }
    pairs = RigNeighbourPairs(rig.config().acquisition, views, names,
                              options.pairs);
    Require(!pairs.empty(), project.database.string(),
            ": the rig's views give no pair to match (", views.size(),
            " views); pass --exhaustive");
  } else {
    const Reconstruction priors = ReadModel(project.root / "sparse" / "0");
    std::vector<std::string> names;
    for (const DatabaseImage& image : database.ReadAllImages())
      names.push_back(image.name);
    if (options.pairs.exhaustive) {
      for (size_t i = 0; i < names.size(); ++i)
        for (size_t j = i + 1; j < names.size(); ++j)
          pairs.emplace_back(names[i], names[j]);
    } else {
      pairs = NearestViewPairs(priors, names, options.prior_pairs);
    }
    Require(!pairs.empty(), project.database.string(),
            ": the prior poses give no pair to match (", names.size(),
            " images); raise --nearest-views or pass --exhaustive");
  }
  summary->listed_pairs = pairs.size();
  const fs::path pair_list = project.root / "pairs.txt";
  WritePairList(pair_list, pairs);
  LogInfo("refine: matching ", pairs.size(),
          has_rig ? " rig-neighbour" : " nearest-view",
          " pairs (colmap matches_importer)");
  summary->steps.push_back(runner.RunOrThrow(
      "matches_importer",
      {"--database_path", project.database.string(), "--match_list_path",
       pair_list.string(), "--match_type", "pairs", "--SiftMatching.use_gpu",
       "0", "--SiftMatching.num_threads", StrCat(f.num_threads),
       "--SiftMatching.guided_matching", Flag(f.guided_matching),
       "--SiftMatching.max_error", Num(f.max_match_error_px)},
      project.logs / "matches_importer.log"));
}

// point_triangulator from the poses of `input` into `output`; false when a
// later round's run failed (the first round's failure throws).
bool Triangulate(const ColmapRunner& runner, const Project& project,
                 const fs::path& input, const fs::path& output,
                 double max_error_px, bool clear_points, int round,
                 ColmapRefineSummary* summary) {
  fs::remove_all(output);
  fs::create_directories(output);
  std::vector<std::string> args = {"--database_path", project.database.string(),
                                   "--image_path",    project.images.string(),
                                   "--input_path",    input.string(),
                                   "--output_path",   output.string(),
                                   "--clear_points",  Flag(clear_points)};
  if (max_error_px > 0) {
    for (const char* name : {"--Mapper.filter_max_reproj_error",
                             "--Mapper.tri_merge_max_reproj_error",
                             "--Mapper.tri_complete_max_reproj_error"}) {
      args.insert(args.end(), {name, Num(max_error_px)});
    }
  }
  const fs::path log =
      project.logs / StrCat("point_triangulator_", round, ".log");
  if (round == 0) {
    summary->steps.push_back(
        runner.RunOrThrow("point_triangulator", args, log));
    return true;
  }
  // colmap aborts (signal 6) when its points-only adjustment fails, which
  // happens once its own bundle_adjuster has let a poorly constrained model
  // drift: keep the previous round's result and say so.
  summary->steps.push_back(runner.Run("point_triangulator", args, log));
  if (summary->steps.back().ok()) return true;
  LogWarning("refine: colmap point_triangulator failed in round ", round + 1,
             " (see ", log.string(), "); keeping round ", round, "'s model");
  summary->stopped_early = StrCat("point_triangulator failed in round ",
                                  round + 1, "; see ", log.string());
  return false;
}

void BundleAdjust(const ColmapRunner& runner, const Project& project,
                  const fs::path& input, const fs::path& output, int round,
                  const ColmapRefineOptions& options,
                  ColmapRefineSummary* summary) {
  fs::remove_all(output);
  fs::create_directories(output);
  summary->steps.push_back(runner.RunOrThrow(
      "bundle_adjuster",
      {"--input_path", input.string(), "--output_path", output.string(),
       "--BundleAdjustment.refine_focal_length",
       Flag(options.refine_focal_length),
       "--BundleAdjustment.refine_principal_point",
       Flag(options.refine_principal_point),
       "--BundleAdjustment.refine_extra_params",
       Flag(options.refine_extra_params)},
      project.logs / StrCat("bundle_adjuster_", round, ".log")));
}

// Fills the alignment, pose changes and observation counts of the summary.
void FinishSummary(const RigUncertainty& uncertainty,
                   const Reconstruction& priors,
                   const ColmapRefineOptions& options, Reconstruction* model,
                   ColmapRefineSummary* summary) {
  if (options.align_to_priors) {
    Sim3 applied;
    summary->alignment_rms_mm = AlignOntoPriorCentres(priors, model, &applied);
    summary->alignment_scale = applied.scale;
  }
  summary->reprojection_after_px = model->UpdateReprojectionErrors();
  summary->final_points = model->points3D().size();
  summary->final_observations = static_cast<long>(model->NumObservations());
  summary->changes =
      ComparePosesWithPriors(*model, priors, uncertainty, options.flag_sigmas);
  summary->suspicious_views.clear();
  summary->unobserved_views.clear();
  for (const ViewPoseChange& c : summary->changes) {
    if (c.suspicious) summary->suspicious_views.push_back(c.name);
    if (c.observations == 0) summary->unobserved_views.push_back(c.name);
  }
}

}  // namespace

void DescribeOptions(OptionSet<ColmapFeatureOptions>* set) {
  using O = ColmapFeatureOptions;
  set->Add("peak-threshold", &O::peak_threshold,
           "SIFT peak threshold (colmap's default 0.0067; lower finds more)")
      .Above(0);
  set->Add("upright", &O::upright,
           "Upright SIFT features (false: orientation-invariant)");
  set->Add("max-features", &O::max_num_features, "Most SIFT features per image")
      .AtLeast(1);
  set->Add("first-octave", &O::first_octave,
           "First SIFT octave (-1: also the doubled image)")
      .AtLeast(-1);
  set->Add("num-octaves", &O::num_octaves, "SIFT octaves searched").AtLeast(1);
  set->Add("guided", &O::guided_matching, "Epipolar-guided matching");
  set->Add("max-match-error-px", &O::max_match_error_px,
           "Largest epipolar error of a verified match, pixels")
      .Above(0);
  set->Add("threads", &O::num_threads, "Threads for colmap (-1: all)")
      .AtLeast(-1);
}

bool ColmapFeatureOptions::Check(std::string* error) const {
  if (!CheckDeclaredRanges(*this, error)) return false;
  if (num_threads == 0) {
    *error = "threads = 0: use -1 (all cores) or a positive count";
    return false;
  }
  return true;
}

void DescribeOptions(OptionSet<ColmapRefineOptions>* set) {
  using O = ColmapRefineOptions;
  set->Include("colmap", &O::runner);
  set->Include("", &O::features);
  set->Include("", &O::pairs);
  set->Include("", &O::prior_pairs);
  set->Add("reuse-matches", &O::reuse_matches,
           "Keep the features and matches already in FOLDER/colmap");
  set->Add("rounds", &O::rounds,
           "Rounds of triangulation + adjustment (1: colmap naively)")
      .Range(1, 10);
  set->Add("first-round-max-error", &O::first_round_max_error_px,
           "Reprojection threshold of the first triangulation, px (0: "
           "colmap's defaults)")
      .AtLeast(0);
  set->Add("refine-focal-length", &O::refine_focal_length,
           "Colmap refiner: refine the focal length");
  set->Add("refine-principal-point", &O::refine_principal_point,
           "Colmap refiner: refine the principal point");
  set->Add("refine-extra-params", &O::refine_extra_params,
           "Colmap refiner: refine the distortion parameters");
  set->Add("min-view-inliers", &O::min_view_inliers,
           "Verified inliers under which a view is named as weak (excluded "
           "without a point)")
      .AtLeast(0);
  set->Add("flag-sigmas", &O::flag_sigmas,
           "Prior standard deviations a view must move to be flagged as "
           "suspicious")
      .Above(0);
  set->Add("max-suspicious-fraction", &O::max_suspicious_fraction,
           "Share of suspicious views above which the result is refused (1: "
           "never)")
      .Range(0, 1);
  set->Add("align-to-priors", &O::align_to_priors,
           "Similarity-align the result onto the prior camera centres");
  set->AddChoice("output-format", &O::output_format, {"text", "binary"},
                 "Format of the model written to FOLDER/sparse");
}

bool ColmapRefineOptions::Check(std::string* error) const {
  // The declared ranges, the nested structs' included.
  if (!CheckDeclaredRanges(*this, error)) return false;
  if (!runner.Check(error) || !features.Check(error) || !pairs.Check(error))
    return false;
  if (!(uncertainty.rotation_deg > 0) || !(uncertainty.position_mm > 0)) {
    *error = StrCat("rotation-sigma = ", uncertainty.rotation_deg,
                    ", position-sigma = ", uncertainty.position_mm,
                    ": the priors' standard deviations must be > 0");
    return false;
  }
  if (refiner_name.empty()) {
    *error = "ColmapRefineOptions::refiner_name is empty";
    return false;
  }
  return true;
}

void PrepareColmapMatches(const fs::path& specimen,
                          const ColmapRefineOptions& options,
                          ColmapRefineSummary* summary) {
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  const Project project(specimen);
  const bool has_rig = HasRig(specimen);
  if (has_rig) LoadRigConfig(specimen / "rig.yaml");  // a bad one fails first
  const ColmapRunner runner(options.runner);
  summary->project = project.root;
  std::error_code ec;
  bool reuse = false;
  if (options.reuse_matches && fs::is_regular_file(project.database, ec)) {
    const Database database = Database::Open(project.database, true);
    reuse = database.NumVerifiedPairs() > 0 &&
            database.NumKeypointImages() == database.NumImages() &&
            IsModelFolder(project.root / "sparse" / "0");
  }
  if (reuse) {
    LogInfo("refine: reusing the features and matches in ",
            project.database.string());
  } else {
    ExtractAndMatch(specimen, project, runner, options, summary);
  }

  const Database database = Database::Open(project.database, true);
  const size_t expected_cameras =
      has_rig ? 1 : ReadModel(project.root / "sparse" / "0").cameras().size();
  Require(database.NumCameras() == expected_cameras, project.database.string(),
          ": ", database.NumCameras(),
          " cameras after feature extraction; the ",
          has_rig ? "rig has one shared camera" : "prior model has ",
          has_rig ? std::string() : StrCat(expected_cameras));
  const std::map<image_t, long> inliers =
      ViewInliers(database, &summary->verified_pairs);
  const std::vector<DatabaseImage> images = database.ReadAllImages();
  summary->num_images = images.size();
  summary->listed_pairs = database.NumMatchedPairs();
  std::vector<long> counts;
  summary->weak_views.clear();
  for (const DatabaseImage& image : images) {
    auto it = inliers.find(image.image_id);
    const long n = it == inliers.end() ? 0 : it->second;
    counts.push_back(n);
    if (n < options.min_view_inliers) summary->weak_views.push_back(image.name);
  }
  if (!counts.empty()) {
    std::nth_element(counts.begin(), counts.begin() + counts.size() / 2,
                     counts.end());
    summary->median_view_inliers = counts[counts.size() / 2];
  }
  // colmap's point_triangulator aborts (signal 6) on a model it cannot
  // adjust, so refuse here, by name, when most views matched nothing.
  std::vector<std::string> unmatched;
  for (const DatabaseImage& image : images) {
    if (inliers.count(image.image_id) == 0) unmatched.push_back(image.name);
  }
  Require(summary->verified_pairs > 0 && 2 * unmatched.size() < images.size(),
          project.database.string(),
          ": too few matches to refine: ", summary->verified_pairs, " of ",
          summary->listed_pairs, " pairs verified and ", unmatched.size(),
          " of ", images.size(), " views without any verified match (",
          ListNames(unmatched),
          "). The specimen may be too small in the frame or lack texture "
          "inside the masks; try larger images, a lower --peak-threshold or "
          "--exhaustive. Logs: ",
          project.logs.string());
  if (!summary->weak_views.empty()) {
    LogWarning("refine: ", summary->weak_views.size(),
               " views have fewer than ", options.min_view_inliers,
               " verified matches: ", ListNames(summary->weak_views));
  }
}

ColmapRefineSummary RefineWithColmap(const fs::path& specimen,
                                     const ColmapRefineOptions& options,
                                     const ReconstructionAdjuster& adjuster) {
  const auto start = std::chrono::steady_clock::now();
  ColmapRefineSummary summary;
  summary.refiner = options.refiner_name;
  PrepareColmapMatches(specimen, options, &summary);
  const Project project(specimen);
  const RigUncertainty uncertainty = UncertaintyOf(specimen, options);
  const ColmapRunner runner(options.runner);
  const fs::path prior_model = project.root / "sparse" / "0";
  const Reconstruction priors = ReadModel(prior_model);

  fs::path current = prior_model;
  Reconstruction model;
  for (int round = 0; round < options.rounds; ++round) {
    const fs::path triangulated = project.work / StrCat("round", round, "_tri");
    const fs::path adjusted = project.work / StrCat("round", round, "_ba");
    LogInfo("refine: round ", round + 1, " of ", options.rounds,
            ": triangulate", round == 0 ? " from the priors" : "", ", adjust");
    if (!Triangulate(runner, project, current, triangulated,
                     round == 0 ? options.first_round_max_error_px : 0.0,
                     round > 0, round, &summary)) {
      break;
    }
    model = ReadModel(triangulated);
    Require(!model.points3D().empty(), "colmap point_triangulator (round ",
            round + 1, ") produced no 3D point; views with few matches: ",
            summary.weak_views.empty() ? std::string("none")
                                       : ListNames(summary.weak_views),
            ". See ", project.logs.string());
    if (round == 0) {
      summary.first_round_points = model.points3D().size();
      summary.reprojection_before_px = model.UpdateReprojectionErrors();
    }
    if (adjuster) {
      summary.adjuster_reports.push_back(adjuster(round, &model));
      WriteModel(adjusted, model, ModelFormat::kBinary);
    } else {
      BundleAdjust(runner, project, triangulated, adjusted, round, options,
                   &summary);
      Require(IsModelFolder(adjusted),
              "colmap bundle_adjuster wrote no model to ", adjusted.string(),
              "; see ", project.logs.string());
      model = ReadModel(adjusted);
    }
    current = adjusted;
  }
  FinishSummary(uncertainty, priors, options, &model, &summary);
  Require(summary.suspicious_views.size() <=
              options.max_suspicious_fraction * model.images().size(),
          "refine (", summary.refiner, "): ", summary.suspicious_views.size(),
          " of ", model.images().size(), " views moved more than ",
          options.flag_sigmas, " prior standard deviations (e.g. ",
          ListNames(summary.suspicious_views),
          "); the result is not trusted and sparse/ is left as it was. Try "
          "--refiner rig or prior, which hold the views near the rig; logs: ",
          project.logs.string());
  summary.output = specimen / "sparse";
  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  ReplaceModelFolder(summary.output, model, options.output_format,
                     {{"refine_summary.json", summary.ToJson()}});
  return summary;
}

Reconstruction MapWithoutPriors(const fs::path& specimen,
                                const ColmapRefineOptions& options,
                                ColmapRefineSummary* summary) {
  const Project project(specimen);
  const RigUncertainty uncertainty = UncertaintyOf(specimen, options);
  const ColmapRunner runner(options.runner);
  const Reconstruction priors = ReadModel(project.root / "sparse" / "0");
  const fs::path out = project.root / "mapper";
  fs::remove_all(out);
  fs::create_directories(out);
  summary->refiner = "mapper";
  summary->steps.push_back(runner.RunOrThrow(
      "mapper",
      {"--database_path", project.database.string(), "--image_path",
       project.images.string(), "--output_path", out.string(),
       "--Mapper.ba_refine_focal_length", "0",
       "--Mapper.ba_refine_principal_point", "0",
       "--Mapper.ba_refine_extra_params", "0"},
      project.logs / "mapper.log"));
  Reconstruction best;
  for (const auto& entry : fs::directory_iterator(out)) {
    if (!IsModelFolder(entry.path())) continue;
    Reconstruction candidate = ReadModel(entry.path());
    if (candidate.images().size() > best.images().size())
      best = std::move(candidate);
  }
  Require(best.images().size() >= 3, "colmap mapper registered fewer than 3 ",
          "views (", best.images().size(), "); see ",
          (project.logs / "mapper.log").string());
  FinishSummary(uncertainty, priors, options, &best, summary);
  return best;
}

std::vector<ViewPoseChange> ComparePosesWithPriors(
    const Reconstruction& refined, const Reconstruction& priors,
    const RigUncertainty& uncertainty, double flag_sigmas) {
  std::map<image_t, long> observations;
  for (const auto& [id, point] : refined.points3D())
    for (const TrackElement& e : point.track) ++observations[e.image_id];
  std::vector<ViewPoseChange> changes;
  for (const auto& [id, image] : refined.images()) {
    const image_t prior_id = priors.FindImageByName(image.name);
    if (prior_id == kInvalidImageId) continue;
    const Rigid3& prior = priors.image(prior_id).cam_from_world;
    ViewPoseChange c;
    c.name = image.name;
    c.rotation_deg =
        RotationDistanceDeg(image.cam_from_world.rotation, prior.rotation);
    c.centre_mm = (image.ProjectionCentre() - prior.Centre()).norm();
    c.observations = observations[id];
    c.suspicious = !(c.rotation_deg <= flag_sigmas * uncertainty.rotation_deg &&
                     c.centre_mm <= flag_sigmas * uncertainty.position_mm);
    changes.push_back(c);
  }
  return changes;
}

double AlignOntoPriorCentres(const Reconstruction& priors,
                             Reconstruction* model, Sim3* applied) {
  std::vector<Eigen::Vector3d> source, target;
  for (const auto& [id, image] : model->images()) {
    const image_t prior_id = priors.FindImageByName(image.name);
    if (prior_id == kInvalidImageId) continue;
    source.push_back(image.ProjectionCentre());
    target.push_back(priors.image(prior_id).ProjectionCentre());
  }
  Require(source.size() >= 3, "aligning onto the prior centres needs 3 ",
          "views that the priors also have; the model shares ", source.size());
  Eigen::Matrix3Xd s(3, source.size()), t(3, target.size());
  for (size_t i = 0; i < source.size(); ++i) {
    s.col(i) = source[i];
    t.col(i) = target[i];
  }
  const Sim3 sim3 = Sim3::Estimate(s, t);
  model->Transform(sim3);
  if (applied != nullptr) *applied = sim3;
  double sum = 0;
  for (size_t i = 0; i < source.size(); ++i)
    sum += ((sim3 * source[i]) - target[i]).squaredNorm();
  return std::sqrt(sum / source.size());
}

void ReplaceModelFolder(
    const fs::path& folder, const Reconstruction& model, ModelFormat format,
    const std::vector<std::pair<std::string, std::string>>& extra_files) {
  std::error_code ec;
  Require<FileError>(!fs::is_symlink(folder, ec), folder.string(),
                     ": is a symbolic link; refusing to replace it");
  Require<FileError>(!fs::exists(folder, ec) || fs::is_directory(folder, ec),
                     folder.string(), ": exists and is not a folder");
  const std::string suffix = StrCat(".tmp-", getpid());
  const fs::path fresh = folder.string() + suffix;
  const fs::path old = folder.string() + ".old" + suffix;
  fs::remove_all(fresh, ec);
  try {
    WriteModel(fresh, model, format);
    for (const auto& [name, contents] : extra_files)
      WriteFileAtomically(fresh / name, contents);
  } catch (...) {
    fs::remove_all(fresh, ec);
    throw;
  }
  if (fs::exists(folder, ec)) {
    fs::rename(folder, old, ec);
    Require<FileError>(!ec, folder.string(), ": cannot move the old model ",
                       "aside (", ec.message(), ")");
  }
  fs::rename(fresh, folder, ec);
  if (ec) {
    std::error_code ignored;
    fs::rename(old, folder, ignored);
    throw FileError(StrCat(folder.string(), ": cannot move the new model in (",
                           ec.message(), "); the old one is kept"));
  }
  fs::remove_all(old, ec);
}

}  // namespace ento3d
