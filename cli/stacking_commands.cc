// ento3d stack / ento3d mask: focus slices -> all-in-focus views, and views
// -> specimen masks. The algorithms are in stacking/; this file parses
// options and prints the summaries.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/option_flags.h"
#include "core/error.h"
#include "stacking/mask_folder.h"
#include "stacking/stack_folder.h"

namespace ento3d::cli {
namespace {

struct StackCommandOptions {
  std::string folder;
  bool no_align = false;
  StackFolderOptions stack;
};

// Exit status 2 when any view failed (after doing all the others).
void FailIfAny(int failed, const char* what) {
  Require(failed == 0, failed, " view(s) could not be ", what,
          " (see the errors above); the others were written");
}

void RunStack(StackCommandOptions c) {
  c.stack.view.align_slices = !c.no_align;
  std::string error;
  if (!c.stack.Check(&error)) throw OptionError("stack: " + error);
  const StackFolderSummary summary = StackFolder(c.folder, c.stack);
  std::fputs(summary.Report().c_str(), stdout);
  FailIfAny(summary.failed, "stacked");
}

struct MaskCommandOptions {
  std::string folder;
  std::string empty_shot;
  bool no_focus = false;
  bool no_overlays = false;
  MaskFolderOptions mask;
};

void RunMask(MaskCommandOptions c) {
  c.mask.empty_shot = c.empty_shot;
  c.mask.use_focus_maps = !c.no_focus;
  c.mask.overlays = !c.no_overlays;
  std::string error;
  if (!c.mask.Check(&error)) throw OptionError("mask: " + error);
  const MaskFolderSummary summary = MaskFolder(c.folder, c.mask);
  std::fputs(summary.Report().c_str(), stdout);
  FailIfAny(summary.failed, "masked");
}

void AddStack(CLI::App& app) {
  auto o = std::make_shared<StackCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "stack",
      "Fuse each view's focus slices (raw/NAME_sKK.png or acquisition.json) "
      "into images/NAME.png, with focus/NAME_index.png (sharpest slice) and "
      "stack.json (the slice each image is registered to)");
  cmd->add_option("folder", o->folder, "Specimen folder")->required();
  // Every declared field of the stacking (stacking/stack_folder.h and the
  // structs nested in it), but the two that the flags below set.
  AddOptionFlags(cmd, &o->stack, "Stacking options",
                 {"align-slices", "cache-slices"});
  cmd->add_flag("--no-align", o->no_align,
                "The slices are registered already: do not align");
  cmd->add_flag(
      "--stream", [o](int64_t) { o->stack.view.cache_slices = false; },
      "Re-read slices for the second pass instead of keeping them "
      "in memory (memory independent of the slice count)");
  cmd->add_option("--views", o->stack.views, "Only these views (names)");
  cmd->add_flag("--force", o->stack.force,
                "Restack views whose images/NAME.png exists");
  cmd->callback([o] { RunStack(*o); });
}

void AddMask(CLI::App& app) {
  auto o = std::make_shared<MaskCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "mask",
      "Separate the specimen from the background in images/ -> masks/NAME.png "
      "(255 specimen), masks_colmap/NAME.png.png (COLMAP) and "
      "report/masks/ overlays");
  cmd->add_option("folder", o->folder, "Specimen folder")->required();
  cmd->add_option("--empty-shot", o->empty_shot,
                  "Photograph of the empty background, same camera settings");
  AddOptionFlags(cmd, &o->mask.mask, "Mask options");
  cmd->add_flag("--no-focus", o->no_focus,
                "Ignore focus/NAME_focus.pfm, _clean.png and _index.png from "
                "`ento3d stack`");
  cmd->add_flag("--no-overlays", o->no_overlays,
                "Do not write report/masks/ overlays");
  cmd->add_option("--views", o->mask.views, "Only these views (names)");
  cmd->add_flag("--force", o->mask.force, "Replace existing masks");
  cmd->callback([o] { RunMask(*o); });
}

}  // namespace

void AddStackingCommands(CLI::App& app) {
  AddStack(app);
  AddMask(app);
}

}  // namespace ento3d::cli
