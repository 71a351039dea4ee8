#include "pipeline/step_plan.h"

#include <algorithm>

#include "core/error.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

bool HasFiles(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return false;
  for (auto it = fs::directory_iterator(dir, ec);
       !ec && it != fs::directory_iterator(); it.increment(ec))
    if (it->is_regular_file(ec)) return true;
  return false;
}

bool Available(const std::vector<CommandSchema>& schemas,
               const std::string& section) {
  for (const CommandSchema& schema : schemas)
    if (schema.section == section) return schema.available;
  return false;
}

bool Enabled(const PipelineConfig& config, const std::string& section) {
  return config.IsEnabled(section);
}

void NotNeeded(PlannedStep* step, const std::string& reason) {
  step->needed = false;
  step->reason = reason;
}

// Appends the configured options of `section` to the last command.
void AddArgs(PlannedStep* step, const PipelineConfig& config,
             const std::string& section,
             const std::vector<CommandSchema>& schemas) {
  const std::vector<std::string> args =
      SectionArguments(config, section, schemas);
  step->commands.back().insert(step->commands.back().end(), args.begin(),
                               args.end());
}

}  // namespace

const std::vector<std::string>& PipelineStepNames() {
  static const std::vector<std::string> names = {
      "acquire", "stack", "mask",    "pose", "refine",
      "densify", "mesh",  "measure", "eval", "report"};
  return names;
}

std::string FindParFile(const fs::path& folder) {
  std::error_code ec;
  std::vector<std::string> found;
  for (auto it = fs::directory_iterator(folder, ec);
       !ec && it != fs::directory_iterator(); it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() > 8 && name.compare(name.size() - 8, 8, "_par.txt") == 0)
      found.push_back(name);
  }
  std::sort(found.begin(), found.end());
  return found.empty() ? "" : found.front();
}

std::vector<PlannedStep> PlanSteps(const fs::path& folder,
                                   const PipelineConfig& config,
                                   const std::vector<CommandSchema>& schemas) {
  std::error_code ec;
  // Commands name the folder by a placeholder, so that stamps stay valid
  // when the folder is moved or named by another path.
  const std::string f = kFolderPlaceholder;
  const bool rig = fs::exists(folder / "rig.yaml", ec);
  const bool has_raw = HasFiles(folder / "raw");
  const bool has_images = HasFiles(folder / "images");
  const std::string par = rig ? "" : FindParFile(folder);
  const bool has_sparse = fs::is_directory(folder / "sparse", ec);
  const bool truth = fs::is_directory(folder / "truth", ec);
  Require<FileError>(
      rig || (has_images && (!par.empty() || has_sparse)), folder.string(),
      ": not a specimen folder: it needs rig.yaml (a rig), or images/ with "
      "a COLMAP model in sparse/ or a Middlebury *_par.txt file");

  std::vector<PlannedStep> steps;
  auto add = [&](const std::string& name) -> PlannedStep& {
    steps.push_back(PlannedStep{});
    steps.back().name = name;
    return steps.back();
  };
  auto disabled = [&](PlannedStep& step, const std::string& section) {
    if (Enabled(config, section)) return false;
    NotNeeded(&step, StrCat("pipeline.", section, ".enabled is false"));
    return true;
  };

  PlannedStep& acquire = add("acquire");
  if (!rig) {
    NotNeeded(&acquire, "no rig.yaml");
  } else if (!disabled(acquire, "acquire")) {
    acquire.commands = {{"acquire", f}};
    if (config.acquire_simulate)
      acquire.commands.back().push_back("--simulate");
    AddArgs(&acquire, config, "acquire", schemas);
    // A rerun after a kill continues with the first missing shot: the
    // pipeline never re-shoots a specimen (on a new folder it starts one).
    std::vector<std::string>& args = acquire.commands.back();
    if (std::find(args.begin(), args.end(), "--resume") == args.end())
      args.push_back("--resume");
    acquire.reads_rig = true;
    acquire.outputs = {"raw", "acquisition.json"};
    acquire.required_outputs = {"raw"};
    if (!Available(schemas, "acquire"))
      acquire.missing =
          "`ento3d acquire` is not in this build; set pipeline.acquire."
          "enabled: false (or build rigctl's acquire command)";
  }

  const bool will_have_raw = has_raw || (rig && Enabled(config, "acquire"));
  PlannedStep& stack = add("stack");
  if (!will_have_raw) {
    NotNeeded(&stack, "no focus slices in raw/ (images/ given)");
  } else if (!disabled(stack, "stack")) {
    stack.commands = {{"stack", f, "--force"}};
    AddArgs(&stack, config, "stack", schemas);
    stack.reads_rig = rig;
    stack.inputs = {"raw", "acquisition.json"};
    stack.outputs = {"images", "focus", "stack.json"};
    stack.required_outputs = {"images"};
  }
  Require<FileError>(has_images || will_have_raw, folder.string(),
                     ": no views: images/ is empty and raw/ has no focus "
                     "slices");

  PlannedStep& mask = add("mask");
  if (!disabled(mask, "mask")) {
    mask.commands = {{"mask", f, "--force"}};
    AddArgs(&mask, config, "mask", schemas);
    mask.reads_rig = rig;
    mask.inputs = {"images", "focus"};
    mask.outputs = {"masks", "masks_colmap", "report/masks"};
    mask.required_outputs = {"masks"};
  }

  PlannedStep& pose = add("pose");
  if (rig) {
    pose.commands = {{"export", "colmap", f, "--overwrite"}};
    AddArgs(&pose, config, "pose", schemas);
    pose.reads_rig = true;
    pose.inputs = {"images", "masks", "masks_colmap"};
    pose.outputs = {"colmap/sparse/0"};
    pose.required_outputs = {"colmap/sparse/0"};
  } else if (!par.empty()) {
    pose.commands = {
        {"import", "middlebury", f + "/" + par, "--out", f + "/sparse"}};
    AddArgs(&pose, config, "import_middlebury", schemas);
    pose.inputs = {par};
    pose.outputs = {"sparse"};
    pose.required_outputs = {"sparse"};
  } else {
    NotNeeded(&pose, "no rig; the poses are the COLMAP model in sparse/");
  }

  PlannedStep& refine = add("refine");
  if (!rig) {
    NotNeeded(&refine, "no rig: the given poses are used as they are");
  } else if (config.refiner == "none") {
    NotNeeded(&refine, "pipeline.refine.refiner is none");
  } else if (!disabled(refine, "refine")) {
    refine.commands = {{"refine", f, "--refiner", config.refiner}};
    AddArgs(&refine, config, "refine", schemas);
    refine.reads_rig = true;
    refine.inputs = {"colmap/sparse/0", "images", "masks"};
    refine.outputs = {"sparse"};
    refine.required_outputs = {"sparse"};
    if (!Available(schemas, "refine"))
      refine.missing =
          "`ento3d refine` is not in this build; set pipeline.refine.refiner: "
          "none in rig.yaml to densify from the rig poses";
  }

  PlannedStep& densify = add("densify");
  densify.commands = {{"densify", f}};
  AddArgs(&densify, config, "densify", schemas);
  densify.reads_rig = rig;
  densify.inputs = {"images", "masks", "sparse"};
  densify.outputs = {"dense"};
  densify.required_outputs = {"dense/fused.ply"};

  PlannedStep& mesh = add("mesh");
  mesh.commands = {{"mesh", f}};
  AddArgs(&mesh, config, "mesh", schemas);
  mesh.reads_rig = rig;
  mesh.inputs = {"dense/fused.ply", "sparse", "images"};
  mesh.outputs = {"mesh/mesh.ply", "mesh/mesh.obj", "mesh/mesh.stl",
                  "mesh/mesh.glb", "mesh/mesh.json"};
  mesh.required_outputs = {"mesh/mesh.ply"};

  PlannedStep& measure = add("measure");
  measure.commands = {{"measure", f}};
  AddArgs(&measure, config, "measure", schemas);
  measure.inputs = {"mesh/mesh.ply", "sparse"};
  measure.outputs = {"mesh/measurements.json"};
  measure.required_outputs = {"mesh/measurements.json"};

  PlannedStep& eval = add("eval");
  const bool cloud = Enabled(config, "eval_cloud");
  const bool surface = Enabled(config, "eval_mesh");
  if (!truth) {
    NotNeeded(&eval, "no truth/ (not a synthetic folder)");
  } else if (!cloud && !surface) {
    NotNeeded(&eval, "pipeline.eval_cloud and eval_mesh are disabled");
  } else {
    eval.inputs = {"truth"};
    if (cloud) {
      eval.commands.push_back({"eval", "cloud", f + "/dense/fused.ply",
                               "--truth", f, "--json",
                               f + "/report/eval_cloud.json"});
      AddArgs(&eval, config, "eval_cloud", schemas);
      eval.inputs.push_back("dense/fused.ply");
      eval.outputs.push_back("report/eval_cloud.json");
    }
    if (surface) {
      eval.commands.push_back({"eval", "mesh", f + "/mesh/mesh.ply", "--truth",
                               f, "--json", f + "/report/eval_mesh.json"});
      AddArgs(&eval, config, "eval_mesh", schemas);
      eval.inputs.push_back("mesh/mesh.ply");
      eval.outputs.push_back("report/eval_mesh.json");
    }
    eval.required_outputs = eval.outputs;
  }

  PlannedStep& report = add("report");
  if (!disabled(report, "report")) {
    report.commands = {{"report", f}};
    AddArgs(&report, config, "report", schemas);
    report.inputs = {"images",
                     "report/masks",
                     "dense",
                     "mesh",
                     "sparse",
                     "colmap/sparse/0",
                     "report/eval_cloud.json",
                     "report/eval_mesh.json",
                     "stack.json",
                     "raw"};
    report.outputs = {"report/index.html"};
    report.required_outputs = {"report/index.html"};
    if (!Available(schemas, "report"))
      report.missing = "`ento3d report` is not in this build";
  }
  return steps;
}

}  // namespace ento3d
