#include "synth/specimen_folder.h"

#include <chrono>
#include <cstdio>
#include <ctime>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/ply_io.h"
#include "core/progress.h"
#include "core/reconstruction.h"
#include "core/rig_config_io.h"
#include "synth/render_contact_sheet.h"
#include "synth/scene_noise.h"
#include "synth/specimen_measures.h"
#include "synth/truth_io.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

using Clock = std::chrono::steady_clock;

// Seconds between shots of the simulated rig, for acquisition.json's times.
constexpr double kShotCadenceSeconds = 2.0;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string IsoTime(std::time_t t) {
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof(buffer), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buffer;
}

std::string SliceName(const RigView& view, int slice) {
  char buffer[16];
  std::snprintf(buffer, sizeof(buffer), "_s%02d", slice);
  return view.name + buffer;
}

// Depth of each slice's focal plane seen from the camera at slice 0.
nlohmann::json FocalPlaneDepths(const FocusSweep& sweep) {
  nlohmann::json depths = nlohmann::json::array();
  for (int s = 0; s < sweep.slices; ++s) {
    depths.push_back(sweep.PlaneDepthAtSliceZero(s));
  }
  return depths;
}

nlohmann::json SettingsJson(const SynthOptions& o, const RigConfig& truth,
                            const Specimen& specimen,
                            const DefocusOptions& defocus,
                            const FocusSweep& sweep, double depth_of_field_mm) {
  const SpecimenOptions& s = specimen.options;
  return {
      {"seed", o.seed},
      {"perturb", o.perturb},
      {"views", {{"tilts", o.rig.tilt_count}, {"pans", o.rig.pan_count}}},
      {"width", o.rig.width},
      {"height", o.rig.height},
      {"slices", truth.acquisition.focus_slices},
      {"reference_slice", truth.acquisition.reference_slice},
      {"rail_step_mm", truth.geometry.rail_step_mm},
      {"focus_distance_mm", defocus.focus_distance_mm},
      {"f_number", defocus.f_number},
      {"lens_focal_length_mm", defocus.lens_focal_length_mm},
      {"supersampling", o.render.supersampling},
      {"focus_sweep",
       {{"near_depth_mm", sweep.near_depth_mm},
        {"far_depth_mm", sweep.far_depth_mm},
        {"worst_defocus_mm", sweep.WorstDefocusMm()},
        {"depth_of_field_1px_mm", depth_of_field_mm},
        {"focal_plane_depth_at_slice0_mm", FocalPlaneDepths(sweep)}}},
      {"specimen",
       {{"body_length_mm", s.body_length_mm},
        {"texture", s.texture == TextureStrength::kWeak ? "weak" : "normal"},
        {"glossy", s.glossy},
        {"wings", s.wings},
        {"triangles", specimen.NumTriangles()},
        {"bounding_radius_mm", specimen.BoundingRadius()}}},
      {"truth_images", "all-in-focus at the reference slice, no noise"},
  };
}

}  // namespace

void PrepareOutputFolder(const fs::path& folder, bool force) {
  std::error_code ec;
  if (fs::exists(folder, ec)) {
    Require<FileError>(fs::is_directory(folder, ec), folder.string(),
                       ": exists and is not a folder; give a folder path");
    Require<FileError>(
        force || fs::is_empty(folder, ec), folder.string(),
        ": folder is not empty; choose a new or empty folder, or pass "
        "--force to replace files of the same names (nothing else is "
        "removed)");
  }
  fs::create_directories(folder, ec);
  Require<FileError>(!ec, folder.string(), ": cannot create the folder (",
                     ec.message(), ")");
}

bool SynthOptions::Check(std::string* error) const {
  std::string reason;
  auto fail = [&](const std::string& prefix) {
    if (error) *error = prefix + reason;
    return false;
  };
  if (!rig.Check(&reason)) return fail("");
  if (!(perturb >= 0 && perturb <= 20)) {
    reason = StrCat("perturb = ", perturb, ": must lie in [0, 20]");
    return fail("");
  }
  if (!specimen.Check(&reason)) return fail("");
  if (!render.Check(&reason)) return fail("");
  if (!defocus.Check(&reason)) return fail("");
  if (!sensor.Check(&reason)) return fail("");
  return true;
}

std::string SynthSummary::Report() const {
  std::string where = "rig.yaml, acquisition.json, ";
  where += slices > 1 ? "raw/ (focus slices), " : "images/, ";
  if (with_masks) where += "masks/, ";
  where +=
      "truth/ (poses.json, rig_true.yaml, mesh.ply, measures.json, "
      "synth.json, depth/, "
      "masks/, labels/, images/)";
  if (contact_sheet) where += ", report/ (contact_sheet.png, focus_stack.png)";
  std::string focus;
  if (slices > 1) {
    char buffer[192];
    std::snprintf(buffer, sizeof(buffer),
                  " (rail step %.3f mm, focal plane %.2f mm from the camera,"
                  " worst defocus %.2f mm, 1 px depth of field %.2f mm)",
                  rail_step_mm, focus_distance_mm, worst_defocus_mm,
                  depth_of_field_mm);
    focus = buffer;
  }
  char text[1024];
  std::snprintf(
      text, sizeof(text),
      "synth: %d views at %dx%d, %d focus slice%s%s\n"
      "specimen: %zu triangles, ground pixel %.4f mm at the rotation centre\n"
      "time: %s in all, %.2f s per view (scene %.2f s, ray casting %.2f s, "
      "defocus %.2f s, finishing %.2f s, writing %.2f s), %.1f M rays\n"
      "wrote %zu files to %s: %s\n",
      views, width, height, slices, slices == 1 ? "" : "s", focus.c_str(),
      triangles, ground_pixel_mm, FormatDuration(total_seconds).c_str(),
      SecondsPerView(), scene_seconds, render_seconds, defocus_seconds,
      finish_seconds, write_seconds, rays / 1e6, files_written,
      folder.string().c_str(), where.c_str());
  return text;
}

SynthSummary WriteSyntheticSpecimen(const SynthOptions& options,
                                    const fs::path& folder) {
  std::string error;
  if (!options.Check(&error)) throw OptionError("synth: " + error);
  const Clock::time_point start = Clock::now();
  const std::time_t wall_start = std::time(nullptr);
  PrepareOutputFolder(folder, options.force);
  SynthSummary summary;
  summary.folder = folder;
  summary.with_masks = options.with_masks;
  summary.contact_sheet = options.contact_sheet;

  RigConfig nominal = MakeSynthRig(options.rig);
  RigConfig truth =
      PerturbRig(nominal, options.perturb, HashU32(options.seed, 0x7a1u),
                 options.perturbation);
  SpecimenOptions specimen_options = options.specimen;
  specimen_options.seed = options.seed;
  const Specimen specimen = MakeSpecimen(specimen_options);
  const TriangleMesh mesh = specimen.Mesh();
  // The sweep is planned on the true rig: the lab focuses on what it sees.
  const FocusSweep sweep =
      PlanFocusSweep(RigModel(truth), mesh.vertices, options.rig.slices,
                     options.rig.rail_step_mm);
  nominal.acquisition.focus_slices = sweep.slices;
  truth.acquisition.focus_slices = sweep.slices;
  for (const RigConfig* r : {&nominal, &truth}) {
    if (!r->Check(&error)) throw OptionError("synth: focus sweep: " + error);
  }
  const RigModel rig(truth);
  const Camera camera = rig.MakeCamera();
  const int slices = truth.acquisition.focus_slices;
  const int reference = truth.acquisition.reference_slice;
  const SpecimenRenderer renderer(specimen, options.render);
  DefocusOptions defocus = options.defocus;
  defocus.focus_distance_mm = sweep.focus_distance_mm;
  summary.scene_seconds = SecondsSince(start);
  summary.views = static_cast<int>(rig.views().size());
  summary.slices = slices;
  summary.width = camera.width;
  summary.height = camera.height;
  summary.triangles = specimen.NumTriangles();
  summary.ground_pixel_mm =
      truth.geometry.distance_mm / camera.MeanFocalLength();
  summary.focus_distance_mm = defocus.focus_distance_mm;
  summary.rail_step_mm = truth.geometry.rail_step_mm;
  summary.worst_defocus_mm = sweep.WorstDefocusMm();
  summary.depth_of_field_mm =
      DepthOfFieldMm(camera.MeanFocalLength(), defocus, 1.0);

  Clock::time_point t = Clock::now();
  SaveRigConfig(nominal, folder / "rig.yaml");
  SaveRigConfig(truth, folder / "truth" / "rig_true.yaml");
  WritePlyMesh(folder / "truth" / "mesh.ply", mesh);
  WriteSpecimenMeasuresJson(folder / "truth" / "measures.json",
                            MeasureSpecimen(specimen));
  WritePosesJson(folder / "truth" / "poses.json",
                 rig.MakeReconstruction(reference, ".png"));
  WriteFileAtomically(folder / "truth" / "synth.json",
                      SettingsJson(options, truth, specimen, defocus, sweep,
                                   summary.depth_of_field_mm)
                              .dump(1) +
                          "\n");
  summary.files_written += 6;
  summary.write_seconds += SecondsSince(t);

  SensorOptions noise_free = options.sensor;
  noise_free.noise_sigma = 0;
  ContactSheet views_sheet(truth.acquisition.pan_count, 160);
  ContactSheet stack_sheet(6, 320);
  const int stack_view =
      static_cast<int>(truth.acquisition.tilts_deg.size() / 2) *
      truth.acquisition.pan_count;
  auto write = [&](const fs::path& relative, const cv::Mat& image) {
    const Clock::time_point w = Clock::now();
    if (image.type() == CV_32F) {
      WriteFloatMap(folder / relative, image);
    } else {
      WriteImage(folder / relative, image);
    }
    ++summary.files_written;
    summary.write_seconds += SecondsSince(w);
  };

  Progress progress("render views", summary.views);
  for (const RigView& view : rig.views()) {
    RenderedView reference_view;
    // The lamp is mounted on the rig, not on the rail.
    const Rigid3 lamp_mount = rig.CamFromWorld(view, reference);
    for (int s = 0; s < slices; ++s) {
      t = Clock::now();
      RenderedView rendered =
          renderer.Render(camera, rig.CamFromWorld(view, s), &lamp_mount);
      summary.render_seconds += SecondsSince(t);
      summary.rays += rendered.rays;
      const uint32_t noise_seed = HashU32(options.seed, view.index, s, 0xca3u);
      if (slices == 1) {
        t = Clock::now();
        const cv::Mat image =
            FinishImage(rendered.color, options.sensor, noise_seed);
        summary.finish_seconds += SecondsSince(t);
        write(fs::path("images") / (view.name + ".png"), image);
      } else {
        t = Clock::now();
        const Eigen::Vector3f& bg = options.render.background;
        const cv::Mat blurred =
            ApplyDefocus(rendered.color, rendered.DepthOfCoveredPixels(),
                         camera.MeanFocalLength(), defocus,
                         cv::Vec3f(bg.x(), bg.y(), bg.z()));
        summary.defocus_seconds += SecondsSince(t);
        t = Clock::now();
        const cv::Mat image = FinishImage(blurred, options.sensor, noise_seed);
        summary.finish_seconds += SecondsSince(t);
        write(fs::path("raw") / (SliceName(view, s) + ".png"), image);
        if (options.contact_sheet && view.index == stack_view) {
          stack_sheet.Add(image,
                          SliceName(view, s).substr(view.name.size() + 1));
        }
      }
      if (s == reference) reference_view = std::move(rendered);
    }
    t = Clock::now();
    const cv::Mat sharp = FinishImage(reference_view.color, noise_free, 0);
    summary.finish_seconds += SecondsSince(t);
    write(fs::path("truth") / "images" / (view.name + ".png"), sharp);
    write(fs::path("truth") / "depth" / (view.name + ".pfm"),
          reference_view.depth);
    write(fs::path("truth") / "masks" / (view.name + ".png"),
          reference_view.mask);
    write(fs::path("truth") / "labels" / (view.name + ".png"),
          reference_view.labels);
    if (options.with_masks) {
      write(fs::path("masks") / (view.name + ".png"), reference_view.mask);
    }
    if (options.contact_sheet) {
      views_sheet.Add(sharp, view.name);
      if (view.index == stack_view) stack_sheet.Add(sharp, "all in focus");
    }
    progress.Advance();
  }
  progress.Finish();

  // The rig shoots every view at one rail position, then steps the rail.
  nlohmann::json records = nlohmann::json::array();
  int shot = 0;
  for (int s = 0; s < slices; ++s) {
    for (const RigView& view : rig.views()) {
      const std::string file = slices == 1
                                   ? "images/" + view.name + ".png"
                                   : "raw/" + SliceName(view, s) + ".png";
      records.push_back(
          {{"view", view.name},
           {"tilt_deg", view.tilt_deg},
           {"pan_deg", view.pan_deg},
           {"slice", s},
           {"rail_mm", s * truth.geometry.rail_step_mm},
           {"file", file},
           {"time", IsoTime(wall_start + static_cast<std::time_t>(
                                             shot++ * kShotCadenceSeconds))}});
    }
  }
  const nlohmann::json acquisition = {
      {"synthetic", true},
      {"rail_step_mm", truth.geometry.rail_step_mm},
      {"focus_distance_mm", defocus.focus_distance_mm},
      {"reference_slice", reference},
      {"records", records}};
  WriteFileAtomically(folder / "acquisition.json", acquisition.dump(1) + "\n");
  ++summary.files_written;
  if (options.contact_sheet) {
    write(fs::path("report") / "contact_sheet.png", views_sheet.Compose());
    if (stack_sheet.size() > 0) {
      write(fs::path("report") / "focus_stack.png", stack_sheet.Compose());
    }
  }
  summary.total_seconds = SecondsSince(start);
  return summary;
}

}  // namespace ento3d
