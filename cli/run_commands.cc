// ento3d run / ento3d config: the whole pipeline over a specimen folder, and
// its effective configuration. The orchestration is in pipeline/; this file
// describes each step's subcommand (from its CLI11 definition, so that the
// configuration always lists the real options and defaults) and prints.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "core/error.h"
#include "pipeline/pipeline_config.h"
#include "pipeline/pipeline_runner.h"

namespace fs = std::filesystem;

namespace ento3d::cli {
namespace {

// The subcommand at `path` ("eval cloud"), or nullptr when not in this build.
const CLI::App* FindCommand(const CLI::App& app, const std::string& path) {
  const CLI::App* current = &app;
  size_t begin = 0;
  while (begin < path.size()) {
    const size_t end = std::min(path.find(' ', begin), path.size());
    const std::string name = path.substr(begin, end - begin);
    const CLI::App* next = nullptr;
    for (const CLI::App* sub : current->get_subcommands({}))
      if (sub->get_name() == name) next = sub;
    if (next == nullptr) return nullptr;
    current = next;
    begin = end + 1;
  }
  return current;
}

CommandSchema DescribeCommand(const CLI::App& app, const std::string& section,
                              const std::string& path) {
  CommandSchema schema;
  schema.section = section;
  schema.command = path;
  const CLI::App* command = FindCommand(app, path);
  schema.available = command != nullptr;
  if (command == nullptr) return schema;
  for (const CLI::Option* option : command->get_options()) {
    if (option->get_lnames().empty()) continue;  // positional
    CommandOption described;
    described.name = option->get_lnames().front();
    if (described.name == "help") continue;
    described.description = option->get_description();
    described.is_flag = option->get_expected_max() == 0;
    described.is_list =
        !described.is_flag && option->get_items_expected_max() > 1;
    described.default_value = option->get_default_str();
    schema.options.push_back(described);
  }
  return schema;
}

std::vector<CommandSchema> DescribeSteps(const CLI::App& app) {
  const std::pair<const char*, const char*> sections[] = {
      {"acquire", "acquire"},
      {"stack", "stack"},
      {"mask", "mask"},
      {"pose", "export colmap"},
      {"import_middlebury", "import middlebury"},
      {"refine", "refine"},
      {"densify", "densify"},
      {"mesh", "mesh"},
      {"measure", "measure"},
      {"eval_cloud", "eval cloud"},
      {"eval_mesh", "eval mesh"},
      {"report", "report"}};
  std::vector<CommandSchema> schemas;
  for (const auto& [section, path] : sections)
    schemas.push_back(DescribeCommand(app, section, path));
  return schemas;
}

struct RunArgs {
  std::string folder;
  RunOptions run;
};

void PrintOutputs(const fs::path& folder) {
  std::error_code ec;
  const std::pair<const char*, const char*> outputs[] = {
      {"model (mesh)", "mesh/mesh.ply"},
      {"web model", "mesh/mesh.glb"},
      {"dense cloud", "dense/fused.ply"},
      {"measurements", "mesh/measurements.json"},
      {"report", "report/index.html"},
      {"logs", "logs/run.json"}};
  for (const auto& [what, path] : outputs)
    if (fs::exists(folder / path, ec))
      std::printf("  %-13s %s\n", what, (folder / path).string().c_str());
}

void RunRun(const CLI::App& app, RunArgs args) {
  const fs::path folder(args.folder);
  std::error_code ec;
  Require<FileError>(fs::is_directory(folder, ec), folder.string(),
                     ": not a folder; give a specimen folder (ento3d synth "
                     "--out makes one)");
  const std::vector<CommandSchema> schemas = DescribeSteps(app);
  const PipelineConfig config = ReadPipelineConfig(folder, schemas);
  if (const char* kill_at = std::getenv("ENTO3D_TEST_KILL_AT"))
    args.run.kill_at = kill_at;
  const RunSummary summary = RunPipeline(folder, config, schemas, args.run);
  if (!args.run.dense_part.empty()) {
    std::printf("densify part %s done in %.1f s (log: %s)\n",
                args.run.dense_part.c_str(), summary.seconds,
                (folder / "logs").c_str());
    return;
  }
  if (args.run.check_only) {
    for (const std::string& line : summary.stale)
      std::printf("stale: %s\n", line.c_str());
    std::printf("%s\n", summary.stale.empty() ? "up to date" : "work remains");
    if (!summary.stale.empty()) throw ExitStatus{3};
    return;
  }
  std::fputs(summary.Report().c_str(), stdout);
  std::printf("outputs:\n");
  PrintOutputs(folder);
}

void AddRun(CLI::App& app) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand(
      "run",
      "Run the whole pipeline on a specimen folder: acquire (when enabled) -> "
      "stack -> mask -> pose -> refine -> densify -> mesh -> measure -> eval "
      "(synthetic folders) -> report. Steps whose outputs are up to date are "
      "skipped; a killed run resumes. Options come from rig.yaml's pipeline "
      "section (`ento3d config FOLDER --dump`). Logs in FOLDER/logs/.");
  cmd->add_option("folder", args->folder,
                  "Specimen folder (rig.yaml), or images/ with sparse/ or a "
                  "Middlebury *_par.txt")
      ->required();
  cmd->add_option("--from", args->run.from, "Start at this step");
  cmd->add_option("--until", args->run.until, "Stop after this step");
  cmd->add_option("--force", args->run.force,
                  "Run these steps even when up to date (or all)");
  cmd->add_option("--dense-part", args->run.dense_part,
                  "K/N: run only part K of N of the densify step (its view "
                  "range), storing depth maps that a later full run fuses; "
                  "for `ento3d batch submit --dense-parts N`");
  cmd->add_flag("--check", args->run.check_only,
                "Run nothing: exit 0 when all is up to date, 3 when work "
                "remains, 2 on error");
  const CLI::App* root = &app;
  cmd->callback([root, args] { RunRun(*root, *args); });
}

void AddConfig(CLI::App& app) {
  auto folder = std::make_shared<std::string>();
  auto dump = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand(
      "config",
      "Check the pipeline section of a specimen folder's rig.yaml (or "
      "pipeline.yaml); --dump prints the effective configuration as YAML "
      "with every option of every step and its default");
  cmd->add_option("folder", *folder, "Specimen folder")->required();
  cmd->add_flag("--dump", *dump, "Print the effective configuration");
  const CLI::App* root = &app;
  cmd->callback([root, folder, dump] {
    const std::vector<CommandSchema> schemas = DescribeSteps(*root);
    const PipelineConfig config = ReadPipelineConfig(*folder, schemas);
    if (*dump) {
      std::fputs(PipelineConfigToYaml(config, schemas).c_str(), stdout);
    } else {
      std::printf("%s: pipeline configuration is valid\n",
                  config.source.empty() ? "(built-in defaults)"
                                        : config.source.c_str());
    }
  });
}

}  // namespace

void AddRunCommands(CLI::App& app) {
  AddRun(app);
  AddConfig(app);
}

}  // namespace ento3d::cli
