#include "synth/sequence_folder.h"

#include <chrono>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/ply_io.h"
#include "core/progress.h"
#include "core/reconstruction.h"
#include "synth/render_contact_sheet.h"
#include "synth/scene_noise.h"
#include "synth/specimen_folder.h"
#include "synth/truth_io.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string ImageName(int index) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "img_%03d", index);
  return buffer;
}

nlohmann::json SettingsJson(const SynthSequenceOptions& o, const Camera& camera,
                            const Specimen& scene) {
  const SequenceSceneOptions& s = o.scene;
  const CameraPathOptions& p = o.path;
  return {
      // The camera path (orbit or over-flight) is "path"."kind" below.
      {"kind", "image sequence"},
      {"supersampling", o.render.supersampling},
      {"seed", o.seed},
      {"images", p.images},
      {"width", camera.width},
      {"height", camera.height},
      {"focal_px", camera.MeanFocalLength()},
      {"path",
       {{"kind", CameraPathKindName(p.kind)},
        {"orbit_radius_mm", p.orbit_radius_mm},
        {"height_mm", p.height_mm},
        {"height_wave_mm", p.height_wave_mm},
        {"height_waves", p.height_waves},
        {"turns", p.turns},
        {"jitter_deg", p.jitter_deg},
        {"jitter_mm", p.jitter_mm},
        {"strip_length_mm", p.strip_length_mm},
        {"strips", p.strips},
        {"strip_spacing_mm", p.strip_spacing_mm},
        {"pitch_deg", p.pitch_deg}}},
      {"scene",
       {{"ground_half_size_mm", s.ground_half_size_mm},
        {"ground_step_mm", s.ground_step_mm},
        {"relief_mm", s.relief_mm},
        {"relief_wavelength_mm", s.relief_wavelength_mm},
        {"pebbles", s.pebbles},
        {"body_length_mm", s.specimen.body_length_mm},
        {"triangles", scene.NumTriangles()}}},
  };
}

}  // namespace

bool SynthSequenceOptions::Check(std::string* error) const {
  return scene.Check(error) && path.Check(error) && render.Check(error) &&
         sensor.Check(error);
}

std::string SynthSequenceSummary::Report() const {
  char text[768];
  std::snprintf(text, sizeof(text),
                "synth: hand-held sequence of %d images at %dx%d, focal "
                "length %.1f px\n"
                "scene: %zu triangles (specimen, ground, pebbles)\n"
                "time: %s in all, ray casting %.2f s\n"
                "wrote %zu files to %s: images/, truth/ (poses.json, "
                "mesh.ply, depth/, synth.json)\n",
                images, width, height, focal_px, triangles,
                FormatDuration(total_seconds).c_str(), render_seconds,
                files_written, folder.string().c_str());
  return text;
}

SynthSequenceSummary WriteSyntheticSequence(const SynthSequenceOptions& options,
                                            const fs::path& folder) {
  std::string error;
  if (!options.Check(&error)) throw OptionError("synth sequence: " + error);
  const Clock::time_point start = Clock::now();
  PrepareOutputFolder(folder, options.force);

  SequenceSceneOptions scene_options = options.scene;
  scene_options.seed = options.seed;
  CameraPathOptions path_options = options.path;
  path_options.seed = HashU32(options.seed, 0x9a7u);
  const Specimen scene = MakeSequenceScene(scene_options);
  const Camera camera = MakePathCamera(path_options);
  const std::vector<Rigid3> poses = MakeCameraPath(path_options);
  const SpecimenRenderer renderer(scene, options.render);

  SynthSequenceSummary summary;
  summary.folder = folder;
  summary.images = static_cast<int>(poses.size());
  summary.width = camera.width;
  summary.height = camera.height;
  summary.focal_px = camera.MeanFocalLength();
  summary.triangles = scene.NumTriangles();

  Reconstruction truth;
  truth.AddCamera(camera);
  ContactSheet sheet(12, 160);
  Progress progress("render sequence", summary.images);
  for (int i = 0; i < summary.images; ++i) {
    const std::string name = ImageName(i);
    const Clock::time_point t = Clock::now();
    const RenderedView view = renderer.Render(camera, poses[i]);
    summary.render_seconds += SecondsSince(t);
    const cv::Mat image = FinishImage(view.color, options.sensor,
                                      HashU32(options.seed, i, 0x5e9u));
    WriteImage(folder / "images" / (name + ".png"), image);
    WriteFloatMap(folder / "truth" / "depth" / (name + ".pfm"), view.depth);
    summary.files_written += 2;
    if (options.contact_sheet) sheet.Add(image, name);
    Image record;
    record.image_id = static_cast<image_t>(i + 1);
    record.name = name + ".png";
    record.camera_id = camera.camera_id;
    record.cam_from_world = poses[i];
    truth.AddImage(record);
    progress.Advance();
  }
  progress.Finish();

  WritePosesJson(folder / "truth" / "poses.json", truth);
  WritePlyMesh(folder / "truth" / "mesh.ply", scene.Mesh());
  WriteFileAtomically(folder / "truth" / "synth.json",
                      SettingsJson(options, camera, scene).dump(1) + "\n");
  summary.files_written += 3;
  if (options.contact_sheet) {
    WriteImage(folder / "report" / "contact_sheet.png", sheet.Compose());
    ++summary.files_written;
  }
  summary.total_seconds = SecondsSince(start);
  return summary;
}

}  // namespace ento3d
