// The `pipeline:` section of rig.yaml (or of pipeline.yaml in a folder
// without a rig): what `ento3d run` does and the options it passes to each
// step's subcommand. Every key is optional. The options of a step are those
// of its subcommand (`ento3d SUBCOMMAND --help`), under their long names
// without the dashes; the cli supplies their schemas (names, defaults,
// descriptions) so that the dump lists every option with its real default
// and a key that the subcommand does not know is an error.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace ento3d {

// One option of a subcommand, as the cli describes it.
struct CommandOption {
  std::string name;           // long name without dashes ("stride")
  std::string default_value;  // as the subcommand prints it; "" when none
  std::string description;    // the subcommand's help text
  bool is_flag = false;       // takes no value (true/false in YAML)
  bool is_list = false;       // takes several values (a YAML list)
};

// The options of the subcommand behind one configuration section.
struct CommandSchema {
  std::string section;     // "densify", "eval_cloud", ...
  std::string command;     // "densify", "eval cloud", ...
  bool available = false;  // the subcommand exists in this build
  std::vector<CommandOption> options;
};

// The options given for one section: key -> values (one for a scalar or a
// flag's "true"/"false", several for a list), in file order.
using SectionValues = std::map<std::string, std::vector<std::string>>;

struct PipelineConfig {
  // Per section: its `enabled` key (steps are enabled by default, except
  // acquire, which runs only when asked for).
  std::map<std::string, bool> enabled;
  // Acquire with the simulated rig instead of the hardware.
  bool acquire_simulate = true;
  // refine's optimiser: colmap, rig, prior, or none (skip refine; densify
  // then uses the rig poses).
  std::string refiner = "rig";
  // Per section: the options passed to the subcommand.
  std::map<std::string, SectionValues> sections;
  // Where the configuration was read from ("" when built-in defaults only).
  std::string source;

  // The section's `enabled` value or its default.
  bool IsEnabled(const std::string& section) const;
  bool Check(std::string* error) const;
};

// The configuration sections, in pipeline order.
const std::vector<std::string>& PipelineSectionNames();

// Keys a section holds besides its subcommand's options, and options the
// runner sets itself (output locations, --force), which are refused.
bool IsPipelineKey(const std::string& section, const std::string& key);
bool IsReservedOption(const std::string& section, const std::string& key);

// Reads FOLDER/rig.yaml's pipeline section, else FOLDER/pipeline.yaml's,
// else the defaults. Checks every key against the schemas (an unknown key or
// a value of the wrong shape throws FormatError naming the file, the line
// and the known keys). Schemas of unavailable subcommands accept any key.
PipelineConfig ReadPipelineConfig(const std::filesystem::path& folder,
                                  const std::vector<CommandSchema>& schemas);
// The same from YAML text (a document with a `pipeline:` section, or none).
PipelineConfig ParsePipelineConfig(const std::string& yaml,
                                   const std::string& source_name,
                                   const std::vector<CommandSchema>& schemas);

// The effective configuration as a `pipeline:` YAML section: every option of
// every section with its value, and a comment giving its description and
// default. Used as a pipeline section, the dump has the same effect.
std::string PipelineConfigToYaml(const PipelineConfig& config,
                                 const std::vector<CommandSchema>& schemas);

// The arguments for a section's subcommand: "--key value..." for each given
// option (flags: "--key" when true). Options not given are left to the
// subcommand's own defaults.
std::vector<std::string> SectionArguments(
    const PipelineConfig& config, const std::string& section,
    const std::vector<CommandSchema>& schemas);

}  // namespace ento3d
