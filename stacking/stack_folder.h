// `ento3d stack FOLDER`: every view's focus slices (raw/, listed by
// acquisition.json or named NAME_sKK) -> images/NAME.png, the coarse depth
// focus/NAME_index.png (16-bit slice index) and focus/NAME_focus.pfm (best
// focus / noise floor, for masks), focus/NAME_clean.png (the cleanest
// slice's distance to the background, for masks), and stack.json recording per
// view the slice the image is registered to, the slices' transforms and gains.
// A view with bad input fails alone; existing outputs are kept unless forced.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/option_set.h"
#include "stacking/stack_view.h"

namespace ento3d {

struct StackFolderOptions {
  StackViewOptions view;
  // The reference slice: -1 takes rig.yaml's acquisition.reference_slice
  // (0 without a rig.yaml); otherwise this slice.
  int reference_slice = -1;
  // > 0: estimate the transforms per slice index on this many views (spread
  // over the plan), take their median and reuse it for every view (the rig
  // repeats the same rail steps); 0 aligns every view on its own.
  int reuse_views = 0;
  // Restack views whose images/NAME.png exists (replaced atomically).
  bool force = false;
  // Only these views (empty: all).
  std::vector<std::string> views;

  bool Check(std::string* error) const;
};

// Its fields, declared once (core/option_set.h): the flags of `ento3d
// stack`, its rig.yaml keys and its ranges.
void DescribeOptions(OptionSet<StackFolderOptions>* set);

// One view's slice files by slice index (an empty path: missing slice).
struct ViewSlices {
  std::string name;
  std::vector<std::filesystem::path> files;
};

// From acquisition.json when present, else raw/NAME_sKK.*. Throws FileError
// when neither exists, FormatError for a malformed acquisition.json.
std::vector<ViewSlices> FindViewSlices(const std::filesystem::path& folder);

// A view's rail positions (acquisition.json's rail_mm per record, else
// slice x rig.yaml's rail_step_mm), the focus distance (acquisition.json's
// focus_distance_mm, else rig.yaml's distance minus half the rail travel: the
// sweep centred on the rotation centre) and the principal point offset. An
// invalid (empty) geometry when the folder does not say.
RailGeometry ReadRailGeometry(const std::filesystem::path& folder,
                              const std::string& view, int slices);

struct StackFolderSummary {
  int views_found = 0;
  int stacked = 0;
  int skipped = 0;  // outputs existed (no --force)
  int failed = 0;
  int reference_slice = 0;
  bool reused_transforms = false;
  double input_megapixels = 0;  // of the stacked views
  double read_seconds = 0, align_seconds = 0, fuse_seconds = 0;
  double write_seconds = 0, total_seconds = 0;
  std::vector<std::string> errors;    // "view: reason", one per failed view
  std::vector<std::string> warnings;  // "view: ..."
  std::vector<std::string> skipped_views;

  std::string Report() const;
};

StackFolderSummary StackFolder(const std::filesystem::path& folder,
                               const StackFolderOptions& options);

}  // namespace ento3d
