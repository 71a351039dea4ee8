// rig.yaml: the human-edited description of a rig (camera, mechanics,
// acquisition plan, prior uncertainty). Every key is optional and defaults
// to the value documented in rig_model.h; unknown keys are errors, so that a
// typo never silently falls back to a default.
#pragma once

#include <filesystem>
#include <string>

#include "core/rig_model.h"

namespace ento3d {

// Top-level sections that other modules own and validate themselves; the rig
// loader accepts them without looking inside.
inline constexpr const char* kRigYamlForeignSections[] = {"pipeline",
                                                          "hardware"};

// Parses rig.yaml. Throws FileError when it cannot be read, FormatError for a
// YAML syntax error, an unknown key or a wrong type, OptionError for a value
// out of range. Messages name the file, the key and the line.
RigConfig LoadRigConfig(const std::filesystem::path& path);
// The same from text; `source_name` is used in messages.
RigConfig ParseRigConfig(const std::string& yaml,
                         const std::string& source_name);

// rig.yaml text with every key and a comment on each, for a person to edit.
std::string RigConfigToYaml(const RigConfig& config);
// Writes RigConfigToYaml atomically.
void SaveRigConfig(const RigConfig& config, const std::filesystem::path& path);

}  // namespace ento3d
