#include "pipeline/pipeline_config.h"

#include <algorithm>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "core/atomic_file.h"
#include "core/error.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

const CommandSchema* FindSchema(const std::vector<CommandSchema>& schemas,
                                const std::string& section) {
  for (const CommandSchema& schema : schemas)
    if (schema.section == section) return &schema;
  return nullptr;
}

const CommandOption* FindOption(const CommandSchema& schema,
                                const std::string& name) {
  for (const CommandOption& option : schema.options)
    if (option.name == name) return &option;
  return nullptr;
}

std::string Where(const std::string& source, const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  if (mark.line < 0) return source;
  return StrCat(source, ":", mark.line + 1);
}

std::string KnownKeys(const std::string& section, const CommandSchema* schema) {
  std::string keys;
  for (const char* key : {"enabled", "simulate", "refiner"})
    if (IsPipelineKey(section, key))
      keys += StrCat(keys.empty() ? "" : ", ", key);
  if (schema != nullptr)
    for (const CommandOption& option : schema->options)
      keys += StrCat(keys.empty() ? "" : ", ", option.name);
  return keys;
}

bool ParseBool(const std::string& text, bool* value) {
  if (text == "true" || text == "yes" || text == "on")
    return *value = true, true;
  if (text == "false" || text == "no" || text == "off")
    return *value = false, true;
  return false;
}

bool ScalarBool(const YAML::Node& node, const std::string& where,
                const std::string& key) {
  bool value = false;
  Require<FormatError>(node.IsScalar() && ParseBool(node.Scalar(), &value),
                       where, ": pipeline key '", key,
                       "' must be true or false");
  return value;
}

void ParsePipelineKey(const std::string& section, const std::string& key,
                      const YAML::Node& value, const std::string& where,
                      PipelineConfig* config) {
  if (key == "enabled")
    config->enabled[section] = ScalarBool(value, where, key);
  else if (section == "acquire" && key == "simulate")
    config->acquire_simulate = ScalarBool(value, where, key);
  else if (section == "refine" && key == "refiner") {
    Require<FormatError>(value.IsScalar(), where,
                         ": refine.refiner must be a word");
    config->refiner = value.Scalar();
  }
}

void ParseSection(const std::string& section, const YAML::Node& node,
                  const std::string& source,
                  const std::vector<CommandSchema>& schemas,
                  PipelineConfig* config) {
  if (node.IsNull()) return;
  Require<FormatError>(node.IsMap(), Where(source, node), ": pipeline.",
                       section, " must be a mapping of option: value");
  const CommandSchema* schema = FindSchema(schemas, section);
  const bool strict = schema != nullptr && schema->available;
  for (const auto& entry : node) {
    const std::string key = entry.first.as<std::string>();
    const std::string where = Where(source, entry.first);
    if (IsPipelineKey(section, key)) {
      ParsePipelineKey(section, key, entry.second, where, config);
      continue;
    }
    Require<FormatError>(!IsReservedOption(section, key), where, ": pipeline.",
                         section, ".", key,
                         " is set by `ento3d run` itself; remove it");
    const CommandOption* option = strict ? FindOption(*schema, key) : nullptr;
    Require<FormatError>(!strict || option != nullptr, where,
                         ": unknown key pipeline.", section, ".", key,
                         " (known: ", KnownKeys(section, schema), ")");
    std::vector<std::string> values;
    if (entry.second.IsSequence()) {
      Require<FormatError>(option == nullptr || option->is_list, where,
                           ": pipeline.", section, ".", key,
                           " takes one value, not a list");
      for (const auto& item : entry.second) {
        Require<FormatError>(item.IsScalar(), where, ": pipeline.", section,
                             ".", key, " must be a list of values");
        values.push_back(item.Scalar());
      }
    } else {
      Require<FormatError>(entry.second.IsScalar(), where, ": pipeline.",
                           section, ".", key, " must be a value");
      values.push_back(entry.second.Scalar());
      if (option != nullptr && option->is_flag)
        ScalarBool(entry.second, where, key);
    }
    config->sections[section][key] = values;
  }
}

// YAML-quotes a value when it would not read back as the same string.
std::string YamlValue(const std::string& value) {
  YAML::Emitter out;
  out << value;
  return out.c_str();
}

std::string OneLine(std::string text) {
  std::replace(text.begin(), text.end(), '\n', ' ');
  return text;
}

}  // namespace

const std::vector<std::string>& PipelineSectionNames() {
  static const std::vector<std::string> names = {
      "acquire",           "stack",      "mask",      "pose",
      "import_middlebury", "refine",     "densify",   "mesh",
      "measure",           "eval_cloud", "eval_mesh", "report"};
  return names;
}

bool IsPipelineKey(const std::string& section, const std::string& key) {
  return key == "enabled" || (section == "acquire" && key == "simulate") ||
         (section == "refine" && key == "refiner");
}

bool PipelineConfig::IsEnabled(const std::string& section) const {
  const auto it = enabled.find(section);
  return it != enabled.end() ? it->second : section != "acquire";
}

bool IsReservedOption(const std::string& section, const std::string& key) {
  static const std::set<std::string> always = {"help", "force",     "out",
                                               "json", "overwrite", "truth"};
  if (always.count(key)) return true;
  return section == "refine" && key == "refiner";
}

bool PipelineConfig::Check(std::string* error) const {
  const std::vector<std::string> refiners = {"colmap", "rig", "prior", "none"};
  if (std::find(refiners.begin(), refiners.end(), refiner) == refiners.end()) {
    *error = StrCat("refine.refiner = ", refiner,
                    ": use colmap, rig, prior or none");
    return false;
  }
  for (const auto& [section, values] : sections) {
    const auto& names = PipelineSectionNames();
    if (std::find(names.begin(), names.end(), section) == names.end()) {
      *error = StrCat("unknown section pipeline.", section);
      return false;
    }
  }
  return true;
}

PipelineConfig ParsePipelineConfig(const std::string& yaml,
                                   const std::string& source_name,
                                   const std::vector<CommandSchema>& schemas) {
  PipelineConfig config;
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw FormatError(StrCat(source_name, ":", e.mark.line + 1,
                             ": YAML syntax error: ", e.msg));
  }
  const YAML::Node pipeline = root.IsMap() ? root["pipeline"] : YAML::Node();
  if (!pipeline || pipeline.IsNull()) return config;
  config.source = source_name;
  Require<FormatError>(pipeline.IsMap(), Where(source_name, pipeline),
                       ": pipeline must be a mapping of step sections");
  const auto& names = PipelineSectionNames();
  for (const auto& entry : pipeline) {
    const std::string section = entry.first.as<std::string>();
    std::string known;
    for (const std::string& name : names)
      known += (known.empty() ? "" : ", ") + name;
    Require<FormatError>(
        std::find(names.begin(), names.end(), section) != names.end(),
        Where(source_name, entry.first), ": unknown section pipeline.", section,
        " (known: ", known, ")");
    ParseSection(section, entry.second, source_name, schemas, &config);
  }
  std::string error;
  if (!config.Check(&error))
    throw OptionError(StrCat(source_name, ": pipeline.", error));
  return config;
}

PipelineConfig ReadPipelineConfig(const fs::path& folder,
                                  const std::vector<CommandSchema>& schemas) {
  std::error_code ec;
  for (const char* name : {"rig.yaml", "pipeline.yaml"}) {
    const fs::path path = folder / name;
    if (fs::exists(path, ec))
      return ParsePipelineConfig(ReadFileToString(path), path.string(),
                                 schemas);
  }
  return PipelineConfig{};
}

std::string PipelineConfigToYaml(const PipelineConfig& config,
                                 const std::vector<CommandSchema>& schemas) {
  std::ostringstream out;
  out << "# Effective configuration of `ento3d run` ("
      << (config.source.empty() ? "built-in defaults" : config.source)
      << ").\n# Each section holds the options of one step's subcommand, "
         "under their long names;\n# the comment gives the description and "
         "the subcommand's default.\npipeline:\n";
  for (const std::string& section : PipelineSectionNames()) {
    const CommandSchema* schema = FindSchema(schemas, section);
    out << "  " << section << ":";
    if (schema != nullptr) out << "  # ento3d " << schema->command;
    if (schema != nullptr && !schema->available) out << " (not in this build)";
    out << "\n";
    out << "    enabled: " << (config.IsEnabled(section) ? "true" : "false")
        << "  # run this step (default "
        << (section == "acquire" ? "false" : "true") << ")\n";
    if (section == "acquire") {
      out << "    simulate: " << (config.acquire_simulate ? "true" : "false")
          << "  # simulated rig instead of the hardware (default true)\n";
    } else if (section == "refine") {
      out << "    refiner: " << config.refiner
          << "  # colmap, rig, prior or none (skip refine) (default rig)\n";
    }
    const auto given = config.sections.find(section);
    const SectionValues empty;
    const SectionValues& values =
        given == config.sections.end() ? empty : given->second;
    std::set<std::string> written;
    if (schema != nullptr) {
      for (const CommandOption& option : schema->options) {
        if (IsReservedOption(section, option.name) ||
            IsPipelineKey(section, option.name))
          continue;
        written.insert(option.name);
        const auto value = values.find(option.name);
        const std::string fallback =
            option.is_flag ? "false" : option.default_value;
        out << "    ";
        if (value == values.end() && fallback.empty() && !option.is_flag)
          out << "# ";  // no default: leave it to the subcommand
        out << option.name << ":";
        if (value != values.end() && option.is_list) {
          out << " [";
          for (size_t i = 0; i < value->second.size(); ++i)
            out << (i ? ", " : "") << YamlValue(value->second[i]);
          out << "]";
        } else if (value != values.end()) {
          out << " " << YamlValue(value->second.front());
        } else if (!fallback.empty()) {
          out << " " << YamlValue(fallback);
        }
        out << "  # " << OneLine(option.description);
        if (!fallback.empty()) out << " (default " << fallback << ")";
        out << "\n";
      }
    }
    for (const auto& [key, value] : values) {
      if (written.count(key)) continue;
      out << "    " << key << ": " << YamlValue(value.front()) << "\n";
    }
  }
  return out.str();
}

std::vector<std::string> SectionArguments(
    const PipelineConfig& config, const std::string& section,
    const std::vector<CommandSchema>& schemas) {
  std::vector<std::string> args;
  const auto given = config.sections.find(section);
  if (given == config.sections.end()) return args;
  const CommandSchema* schema = FindSchema(schemas, section);
  for (const auto& [key, values] : given->second) {
    const CommandOption* option =
        schema != nullptr ? FindOption(*schema, key) : nullptr;
    bool flag_value = false;
    if (option != nullptr && option->is_flag) {
      ParseBool(values.front(), &flag_value);
      if (flag_value) args.push_back("--" + key);
      continue;
    }
    args.push_back("--" + key);
    args.insert(args.end(), values.begin(), values.end());
  }
  return args;
}

}  // namespace ento3d
