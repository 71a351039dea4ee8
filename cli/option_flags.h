// The command-line flags of a declared options struct (core/option_set.h):
// one flag per field, --NAME VALUE, under a heading per group, with the
// field's current value as its default and its range in the help. The
// subcommands and the bench programs use it; because the pipeline's
// configuration schema is read from the subcommands' flags, every declared
// field is also a rig.yaml `pipeline:` key and a line of `config --dump`.
// Header-only: the bench programs include it without the executable.
#pragma once

#include <set>
#include <string>

#include <CLI/CLI.hpp>

#include "core/option_set.h"

namespace ento3d::cli {

// Adds the flags of every field of `options` (declared by its
// DescribeOptions) to `command`, except those named in `skip` (fields the
// command sets from flags of its own). `options` must outlive the parse.
// Values are checked by the struct's Check() after the parse, so that the
// command line and rig.yaml give the same error.
template <typename Options>
void AddOptionFlags(CLI::App* command, Options* options,
                    const std::string& heading,
                    const std::set<std::string>& skip = {}) {
  const OptionSet<Options> set = DeclaredOptions<Options>();
  for (const OptionField& field : set.fields()) {
    if (skip.count(field.name)) continue;
    std::string help = field.help;
    const std::string range = field.RangeText();
    if (!range.empty()) help += " [" + range + "]";
    const std::string flag = "--" + field.name;
    void* value = field.locate(options);
    CLI::Option* added = nullptr;
    switch (field.type) {
      case OptionField::Type::kBool:
        // A value, not a bare flag (true/false, yes/no, 1/0), so that a
        // setting on by default can be turned off the same way.
        added = command->add_option(flag, *static_cast<bool*>(value), help);
        break;
      case OptionField::Type::kInt:
        added = command->add_option(flag, *static_cast<int*>(value), help);
        break;
      case OptionField::Type::kSize:
        added = command->add_option(flag, *static_cast<size_t*>(value), help);
        break;
      case OptionField::Type::kFloat:
        added = command->add_option(flag, *static_cast<float*>(value), help);
        break;
      case OptionField::Type::kDouble:
        added = command->add_option(flag, *static_cast<double*>(value), help);
        break;
      case OptionField::Type::kString:
        added =
            command->add_option(flag, *static_cast<std::string*>(value), help);
        break;
      case OptionField::Type::kChoice:
        added = command
                    ->add_option_function<std::string>(
                        flag,
                        [field, options](const std::string& name) {
                          field.choice_set(options, name);
                        },
                        help)
                    ->check(CLI::IsMember(field.choices))
                    ->default_str(field.ValueText(options));
        break;
    }
    // The default as the declaration writes it ("true", not CLI11's "1").
    if (field.type != OptionField::Type::kChoice)
      added->default_str(field.ValueText(options));
    const std::string group = field.group.empty() || field.group == heading
                                  ? heading
                                  : heading + " (" + field.group + ")";
    added->group(group);
  }
}

}  // namespace ento3d::cli
