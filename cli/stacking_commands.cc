// ento3d stack / ento3d mask: focus slices -> all-in-focus views, and views
// -> specimen masks. The algorithms are in stacking/; this file parses
// options and prints the summaries.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "core/error.h"
#include "stacking/mask_folder.h"
#include "stacking/stack_folder.h"

namespace ento3d::cli {
namespace {

struct StackCommandOptions {
  std::string folder;
  std::string model = "similarity";  // similarity | affine
  std::string gain = "smooth";       // none | global | smooth
  bool no_align = false;
  StackFolderOptions stack;
};

// Exit status 2 when any view failed (after doing all the others).
void FailIfAny(int failed, const char* what) {
  Require(failed == 0, failed, " view(s) could not be ", what,
          " (see the errors above); the others were written");
}

void RunStack(StackCommandOptions c) {
  Require<OptionError>(c.model == "similarity" || c.model == "affine",
                       "--model ", c.model, ": use similarity or affine");
  c.stack.view.align.model =
      c.model == "affine" ? AlignModel::kAffine : AlignModel::kSimilarity;
  Require<OptionError>(
      c.gain == "none" || c.gain == "global" || c.gain == "smooth", "--gain ",
      c.gain, ": use none, global or smooth");
  c.stack.view.gain = c.gain == "none"     ? GainModel::kNone
                      : c.gain == "global" ? GainModel::kGlobal
                                           : GainModel::kSmooth;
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
  cmd->add_option("--reference-slice", o->stack.reference_slice,
                  "Slice the fused images are registered to (-1: rig.yaml's "
                  "acquisition.reference_slice)")
      ->capture_default_str();
  cmd->add_option("--reuse-transforms", o->stack.reuse_views,
                  "Estimate the per-slice transforms on this many views and "
                  "reuse their median for all (same rail steps; much faster); "
                  "0 aligns every view")
      ->capture_default_str();
  cmd->add_option("--model", o->model, "similarity or affine")
      ->capture_default_str();
  cmd->add_option("--gain", o->gain,
                  "Photometric matching of the slices: none, global or smooth "
                  "(a quadratic field: vignetting, flicker)")
      ->capture_default_str();
  cmd->add_flag("--no-align", o->no_align,
                "The slices are registered already: do not align");
  cmd->add_option("--slice-sigma", o->stack.view.fusion.slice_sigma,
                  "Blend width around the sharpest slice, in slices")
      ->capture_default_str();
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
  cmd->add_option("--seed-distance", o->mask.mask.seed_distance,
                  "Colour distance (in noise sigmas) that seeds the specimen")
      ->capture_default_str();
  cmd->add_option("--grow-distance", o->mask.mask.grow_distance,
                  "Colour distance through which the mask grows from a seed")
      ->capture_default_str();
  cmd->add_option("--background-degree", o->mask.mask.background.degree,
                  "Degree of the background colour polynomial")
      ->capture_default_str();
  cmd->add_option("--haze-reach", o->mask.mask.haze_reach_px,
                  "Pixels within which a part's defocus haze is peeled where "
                  "parts at different depths meet (from the stack's slice "
                  "map; 0: off)")
      ->capture_default_str();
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
