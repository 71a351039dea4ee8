// ento3d synth: render a synthetic specimen folder with its ground truth
// (see synth/specimen_folder.h for the layout).
#include <cstdio>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "core/error.h"
#include "synth/sequence_folder.h"
#include "synth/specimen_folder.h"

namespace ento3d::cli {
namespace {

struct SynthCommandOptions {
  std::string out;             // the specimen folder to write
  std::string views = "3x20";  // tilts x pans
  int width = SynthRigOptions{}.width;
  int height = SynthRigOptions{}.height;
  int slices = SynthRigOptions{}.slices;  // focus slices per view; 0: auto
  double rail_step_mm = SynthRigOptions{}.rail_step_mm;  // between slices
  int supersampling = RenderOptions{}.supersampling;     // edge anti-aliasing
  double perturb = 0.0;            // scale of the true rig's deviation
  uint32_t seed = 1;               // specimen, perturbation and noise
  std::string texture = "normal";  // normal | weak
  bool glossy = false;             // specular highlights
  bool with_masks = false;         // also write the true masks to masks/
  bool contact_sheet = false;      // report/contact_sheet.png, focus_stack.png
  bool force = false;              // write into a non-empty folder
  int sequence = 0;            // > 0: a hand-held sequence of this many images
  std::string path = "orbit";  // the sequence's camera path
};

// "3x20" -> 3 tilts, 20 pans.
void ParseViews(const std::string& text, int* tilts, int* pans) {
  const size_t x = text.find_first_of("xX");
  bool ok = x != std::string::npos && x > 0 && x + 1 < text.size();
  size_t used_tilts = 0, used_pans = 0;
  if (ok) {
    try {
      *tilts = std::stoi(text.substr(0, x), &used_tilts);
      *pans = std::stoi(text.substr(x + 1), &used_pans);
    } catch (const std::exception&) {
      ok = false;
    }
  }
  ok = ok && used_tilts == x && used_pans == text.size() - x - 1;
  Require<OptionError>(ok, "--views ", text,
                       ": expected TILTSxPANS, e.g. 3x20 (3 tilts, 20 pans)");
}

// A hand-held or drone sequence (--path) over the specimen on a textured
// ground, for `ento3d sfm`; only the image size, seed and folder options
// apply.
void RunSequenceCommand(const SynthCommandOptions& c) {
  SynthSequenceOptions options;
  options.path.kind = ParseCameraPathKind(c.path);
  options.path.images = c.sequence;
  options.path.width = c.width;
  options.path.height = c.height;
  options.seed = c.seed;
  options.render.supersampling = c.supersampling;
  options.contact_sheet = c.contact_sheet;
  options.force = c.force;
  std::string error;
  if (!options.Check(&error)) throw OptionError("synth --sequence: " + error);
  const SynthSequenceSummary summary = WriteSyntheticSequence(options, c.out);
  std::fputs(summary.Report().c_str(), stdout);
}

void RunSynthCommand(const SynthCommandOptions& c) {
  if (c.sequence > 0) return RunSequenceCommand(c);
  SynthOptions options;
  ParseViews(c.views, &options.rig.tilt_count, &options.rig.pan_count);
  options.rig.width = c.width;
  options.rig.height = c.height;
  options.rig.slices = c.slices;
  options.rig.rail_step_mm = c.rail_step_mm;
  options.perturb = c.perturb;
  options.seed = c.seed;
  options.render.supersampling = c.supersampling;
  Require<OptionError>(c.texture == "normal" || c.texture == "weak",
                       "--texture ", c.texture, ": use normal or weak");
  options.specimen.texture =
      c.texture == "weak" ? TextureStrength::kWeak : TextureStrength::kNormal;
  options.specimen.glossy = c.glossy;
  options.with_masks = c.with_masks;
  options.contact_sheet = c.contact_sheet;
  options.force = c.force;
  std::string error;
  if (!options.Check(&error)) throw OptionError("synth: " + error);
  const SynthSummary summary = WriteSyntheticSpecimen(options, c.out);
  std::fputs(summary.Report().c_str(), stdout);
}

}  // namespace

void AddSynthCommand(CLI::App& app) {
  auto options = std::make_shared<SynthCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "synth",
      "Render a synthetic insect from the rig's views into a specimen folder "
      "with its ground truth (poses, depth, masks, labels, mesh)");
  cmd->add_option("--out", options->out,
                  "Specimen folder to write (new or empty unless --force)")
      ->required();
  cmd->add_option("--views", options->views,
                  "Tilts x pans: tilts evenly from -45 to 45 degrees, pans a "
                  "full turn apart (the reference protocol is 3x20)")
      ->capture_default_str();
  cmd->add_option("--width", options->width,
                  "Image width in pixels; the pixel size scales so the field "
                  "of view stays that of the 2736 px rig camera")
      ->capture_default_str();
  cmd->add_option("--height", options->height, "Image height in pixels")
      ->capture_default_str();
  cmd->add_option(
         "--slices", options->slices,
         "Focus slices per view (raw/NAME_sKK.png, thin-lens defocus); "
         "0 takes as many as the specimen's depth over all views "
         "needs at the rail step, so every point is within half a "
         "step of a focal plane; 1 writes sharp images to images/")
      ->capture_default_str();
  cmd->add_option("--rail-step", options->rail_step_mm,
                  "Camera step along the rail between slices, mm")
      ->capture_default_str();
  cmd->add_option("--supersampling", options->supersampling,
                  "Samples per pixel side on silhouette, part-boundary and "
                  "wing pixels (n x n, jittered; 1 to 8). 8 halves the error "
                  "of the outline pixels' coverage against 3 (slower): use it "
                  "where a score is photometric at the outline (stacking)")
      ->capture_default_str();
  cmd->add_option("--perturb", options->perturb,
                  "Scale of the true rig's deviation from the nominal rig.yaml "
                  "(1: about 1 degree, 0.3 mm axis offsets, 1 % distance and "
                  "focal errors; 0: none)")
      ->capture_default_str();
  cmd->add_option("--seed", options->seed,
                  "Seed of the specimen's shape and texture, the perturbation "
                  "and the noise")
      ->capture_default_str();
  cmd->add_option("--texture", options->texture,
                  "Surface texture: normal (noise, spots, streaks) or weak "
                  "(faint, hard for stereo)")
      ->capture_default_str();
  cmd->add_flag("--glossy", options->glossy,
                "Add specular highlights to body, legs and antennae");
  cmd->add_flag("--with-masks", options->with_masks,
                "Also copy the true masks into masks/ (to test later steps "
                "alone)");
  cmd->add_flag("--contact-sheet", options->contact_sheet,
                "Write report/contact_sheet.png (all views) and "
                "report/focus_stack.png (one view's slices)");
  cmd->add_option(
         "--sequence", options->sequence,
         "Instead of the rig's views, render a sequence of this many "
         "images of the specimen on a textured, hilly ground with pebbles, "
         "along --path (images/, truth/poses.json: input for ento3d sfm); "
         "--width, --height, --seed and --contact-sheet apply")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--path", options->path,
                  "The sequence's camera path: orbit (around the specimen, "
                  "looking at it) or overflight (two strips over the ground, "
                  "looking down 25 degrees forward of the nadir, as a drone's "
                  "survey)")
      ->check(CLI::IsMember({"orbit", "overflight"}))
      ->capture_default_str();
  cmd->add_flag("--force", options->force,
                "Write into a non-empty folder, replacing files of the same "
                "names (nothing else is removed)");
  cmd->callback([options] { RunSynthCommand(*options); });
}

}  // namespace ento3d::cli
