// mesh_quality_bench: `ento3d mesh` scored against a synthetic specimen's
// true surface. For each input cloud (the true depth maps back-projected,
// isolating the mesh step; and FOLDER/dense/fused.ply from `ento3d densify`
// when it exists) and each surface method, runs the whole mesh pipeline
// (clean-up, surface, repair, colour, exports) and prints: chamfer and
// Hausdorff distance in mm and ground pixels, normal consistency, per-part
// completeness / precision / area ratio at tau, area and volume against the
// truth, watertightness, median time and peak memory. Writes a picture of
// each mesh beside the true one (OUT/compare_INPUT.png).
//
//   mesh_quality_bench FOLDER [--points 2000000] [--runs 1] [--threads 2]
//       [--methods poisson,advancing-front,...] [--tau-px 2] [--voxel-px 1]
//       [--smooth-k 128] [--smooth-robust 2] [--mesh-smooth 20]
//       [--outlier-local 2] [--af-stop-after 30]
//       [--close-fraction 0.3]
//       [--inputs true-depth,densify]
//       [--noise-px 0] [--out DIR]
//   mesh_quality_bench FOLDER --score MESH.ply[,MESH.ply...] [--out DIR]
//       (meshes made elsewhere scored as they are; no timing)
//   mesh_quality_bench --picture MESH.ply... OUT.png   (pictures only)
//
// FOLDER is written by `ento3d synth --out FOLDER` (the default specimen:
// 60 views; --width 1600 --height 1200 for the full-size run).
#include <omp.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "bench/bench_cli.h"
#include "bench/bench_util.h"
#include "bench/mesh_quality_truth.h"
#include "bench/mesh_raster.h"
#include "cli/option_flags.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/ply_io.h"
#include "mesh/mesh_pipeline.h"

namespace fs = std::filesystem;
using namespace ento3d;
using namespace ento3d::bench;

namespace {

struct Args {
  fs::path folder;
  size_t points = 2000000;
  int runs = 1;
  int threads = 2;
  std::vector<std::string> methods = {"poisson", "advancing-front"};
  double tau_px = 2.0;
  double voxel_px = 1.0;
  // The mesh pipeline's options (each method starts from them; the voxel,
  // threads and method come from --voxel-px, --threads and --methods).
  MeshPipelineOptions mesh;
  std::vector<std::string> inputs = {"true-depth", "densify"};
  double noise_px = 0.0;
  fs::path out;                      // default FOLDER/mesh_quality
  std::vector<std::string> score;    // meshes to score as they are
  std::vector<std::string> picture;  // --picture MESH.ply... OUT.png
};

std::vector<std::string> Split(const std::string& text) {
  std::vector<std::string> parts;
  std::stringstream stream(text);
  for (std::string part; std::getline(stream, part, ',');)
    if (!part.empty()) parts.push_back(part);
  return parts;
}

// A flag whose value is a comma-separated list, stored into *list.
CLI::Option* AddListFlag(CLI::App& app, const std::string& name,
                         std::vector<std::string>* list,
                         const std::string& help) {
  std::string current;
  for (const std::string& item : *list)
    current += (current.empty() ? "" : ",") + item;
  return app
      .add_option_function<std::string>(
          name, [list](const std::string& text) { *list = Split(text); }, help)
      ->type_name("A,B,...")
      ->default_str(current);
}

// The mesh pipeline's options: one flag per declared field, as `ento3d
// mesh` has them, but the voxel size in ground pixels and the repair's
// closing under the name docs/tuning.md uses.
void AddMeshFlags(CLI::App& app, Args* args) {
  app.add_option("--voxel-px", args->voxel_px,
                 "Clean-up voxel size, ground pixels")
      ->capture_default_str();
  app.add_option("--close-fraction", args->mesh.repair.close_max_hole_fraction,
                 "Repair: close holes up to this fraction of the mesh's "
                 "bounding-box diagonal (0: leave the mesh open)")
      ->capture_default_str();
  cli::AddOptionFlags(&app, &args->mesh, "Mesh options",
                      {"voxel", "num-threads", "method", "close"});
}

void AddFlags(CLI::App& app, Args* args) {
  CLI::Option* folder =
      app.add_option("FOLDER", args->folder,
                     "Synthetic specimen folder from `ento3d synth --out "
                     "FOLDER` (60 views; --width 1600 --height 1200 for "
                     "the full-size run)")
          ->type_name("DIR");
  app.add_option("--points", args->points,
                 "Points of the cloud from the true depth maps")
      ->check(bench::AtLeast(1))
      ->capture_default_str();
  bench::AddRunsFlag(app, &args->runs,
                     "Runs of each method (at least 1); times are their "
                     "median");
  app.add_option("--threads", args->threads, "OpenMP threads (at least 1)")
      ->check(bench::AtLeast(1))
      ->capture_default_str();
  AddListFlag(app, "--methods", &args->methods,
              "Surface methods, comma-separated (poisson, advancing-front, "
              "...)");
  app.add_option("--tau-px", args->tau_px,
                 "Completeness and precision tolerance tau, ground pixels")
      ->capture_default_str();
  AddMeshFlags(app, args);
  AddListFlag(app, "--inputs", &args->inputs,
              "Input clouds, comma-separated: true-depth (the true depth maps "
              "back-projected) and densify (FOLDER/dense/fused.ply, when it "
              "exists)");
  app.add_option("--noise-px", args->noise_px,
                 "Noise added to the true-depth cloud, ground pixels")
      ->capture_default_str();
  app.add_option("--out", args->out,
                 "Output folder (default FOLDER/mesh_quality)")
      ->type_name("DIR");
  AddListFlag(app, "--score", &args->score,
              "Meshes made elsewhere, comma-separated: scored as they are, "
              "no timing");
  app.add_option("--picture", args->picture,
                 "MESH.ply... OUT.png: pictures only, the meshes side by "
                 "side (real data, no truth to compare with)")
      ->type_name("FILE")
      ->expected(2, CLI::detail::expected_max_vector_size)
      ->excludes(folder);
  app.callback([args] {
    if (args->folder.empty() && args->picture.empty())
      throw CLI::ValidationError("FOLDER",
                                 "required (from `ento3d synth --out FOLDER`)");
  });
}

// Peak resident memory since the last reset, MB (VmHWM); the reset lets
// each method report its own peak in one process.
void ResetPeakMemory() { std::ofstream("/proc/self/clear_refs") << "5"; }
double PeakMemoryMb() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return 0.0;
}

// User + system CPU seconds of this process so far (all threads): unlike
// wall time, hardly disturbed by other jobs on a shared machine.
double CpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec +
         1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

MeshPipelineOptions MethodOptions(const std::string& method, const Args& args,
                                  double ground_px) {
  MeshPipelineOptions options = args.mesh;
  options.cleanup.voxel_size_mm = args.voxel_px * ground_px;
  options.cleanup.num_threads = args.threads;
  options.scale_source = "synthetic scene (world in mm)";
  if (method == "poisson-untrimmed") {
    options.surface.method = SurfaceMethod::kPoisson;
    options.surface.trim_factor = 0.0;
  } else {
    options.surface.method = ParseSurfaceMethod(method);
  }
  return options;
}

struct Result {
  std::string method;
  MeshScores scores;
  double seconds = 0.0;
  double surface_seconds = 0.0;
  double cpu_seconds = 0.0;
  double peak_mb = 0.0;
  size_t points_in = 0;
  size_t points_meshed = 0;
  size_t faces = 0;
  size_t web_bytes = 0;
  TriangleMesh mesh;
};

Result RunMethod(const PointCloud& cloud, const std::string& method,
                 const TruthSurface& truth, const Args& args,
                 const fs::path& out) {
  Result r;
  r.method = method;
  r.points_in = cloud.size();
  const MeshPipelineOptions options =
      MethodOptions(method, args, truth.ground_pixel_mm);
  MeshInputs inputs;
  inputs.cloud_source = "the " + out.filename().string() + " cloud";
  inputs.reconstruction = &truth.poses;  // camera centres orient normals
  std::vector<double> seconds, surface, cpu;
  ResetPeakMemory();
  MeshPipelineSummary summary;
  for (int run = 0; run < args.runs; ++run) {
    const double cpu_start = CpuSeconds();
    r.mesh = RunMeshPipeline(cloud, inputs, options, out, &summary);
    cpu.push_back(CpuSeconds() - cpu_start);
    seconds.push_back(summary.seconds);
    surface.push_back(summary.surface.seconds);
  }
  r.peak_mb = PeakMemoryMb();
  r.seconds = Median(seconds);
  r.surface_seconds = Median(surface);
  r.cpu_seconds = Median(cpu);
  r.points_meshed = summary.cleanup.output_points;
  r.faces = r.mesh.faces.size();
  r.web_bytes = summary.web_bytes;
  std::fprintf(stderr, "%s", summary.Report().c_str());
  r.scores = ScoreMesh(r.mesh, truth, args.tau_px * truth.ground_pixel_mm);
  return r;
}

void PrintTable(const std::string& input, const std::vector<Result>& results,
                const TruthSurface& truth, const Args& args) {
  const double px = truth.ground_pixel_mm;
  std::printf(
      "\ninput: %s, %zu points; ground pixel %.4f mm; tau %.1f px = "
      "%.4f mm; voxel %.2f px; %d run(s), %d thread(s) "
      "(hardware_concurrency %u)\n",
      input.c_str(), results.empty() ? 0 : results[0].points_in, px,
      args.tau_px, args.tau_px * px, args.voxel_px, args.runs, args.threads,
      std::thread::hardware_concurrency());
  std::printf("%-30s", "metric");
  for (const Result& r : results) std::printf(" %17s", r.method.c_str());
  std::printf("  %s\n", "target");
  auto row = [&](const char* name, const char* target, auto value) {
    std::printf("%-30s", name);
    for (const Result& r : results) std::printf(" %17s", value(r).c_str());
    std::printf("  %s\n", target);
  };
  auto fmt = [](const char* f, double v) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, f, v);
    return std::string(buffer);
  };
  row("chamfer mm", "",
      [&](const Result& r) { return fmt("%.4f", r.scores.chamfer_mm); });
  row("chamfer ground px", "< 1",
      [&](const Result& r) { return fmt("%.2f", r.scores.chamfer_mm / px); });
  row("  accuracy mean px", "", [&](const Result& r) {
    return fmt("%.2f", r.scores.accuracy_mean_mm / px);
  });
  row("  completeness mean px", "", [&](const Result& r) {
    return fmt("%.2f", r.scores.completeness_mean_mm / px);
  });
  row("hausdorff mm", "",
      [&](const Result& r) { return fmt("%.3f", r.scores.hausdorff_mm); });
  row("hausdorff ground px", "",
      [&](const Result& r) { return fmt("%.1f", r.scores.hausdorff_mm / px); });
  row("accuracy p95 px", "", [&](const Result& r) {
    return fmt("%.2f", r.scores.accuracy_p95_mm / px);
  });
  row("normal consistency", "", [&](const Result& r) {
    return fmt("%.4f", r.scores.normal_consistency);
  });
  for (int label = 1; label < kNumParts; ++label) {
    if (truth.part_area_mm2[label] <= 0) continue;
    const std::string name = PartName(label);
    const bool thin = label != 1;
    std::printf("%-30s", (name + " completeness %").c_str());
    for (const Result& r : results)
      std::printf(" %17.1f", 100 * r.scores.parts[label].completeness);
    std::printf("  %s\n", thin ? ">= 70" : "");
    std::printf("%-30s", (name + " precision %").c_str());
    for (const Result& r : results)
      std::printf(" %17.1f", 100 * r.scores.parts[label].precision);
    std::printf("  %s\n", thin ? "(low: blobs, webs)" : "");
    std::printf("%-30s", (name + " area / true").c_str());
    for (const Result& r : results)
      std::printf(" %17.3f", r.scores.parts[label].area_ratio);
    std::printf("  %s\n", "1 (> 1: inflated)");
    std::printf("%-30s", (name + " inside out %").c_str());
    for (const Result& r : results)
      std::printf(" %17.1f", 100 * r.scores.parts[label].inside_out);
    std::printf("  %s\n", label == 4 ? "50 when two-sided" : "0");
    std::printf("%-30s", (name + " offset px").c_str());
    for (const Result& r : results)
      std::printf(" %17.3f", r.scores.parts[label].offset_mm / px);
    std::printf("  %s\n", "0 (< 0: shrunk)");
    std::printf("%-30s", (name + " offset volume %").c_str());
    for (const Result& r : results)
      std::printf(" %17.2f", 100 * r.scores.parts[label].offset_volume_mm3 /
                                 truth.volume_mm3);
    std::printf("  %s\n", "of true volume");
  }
  row("area error %", "within 2", [&](const Result& r) {
    return fmt("%+.2f", 100 * (r.scores.area_mm2 / truth.area_mm2 - 1));
  });
  // Wings are membranes: their area is a convention (one side or two);
  // the closed parts' area is not.
  row("area error % (body+legs+ant.)", "within 2", [&](const Result& r) {
    double mine = 0.0, true_area = 0.0;
    for (int label = 1; label <= 3; ++label) {
      mine += r.scores.parts[label].area_ratio * truth.part_area_mm2[label];
      true_area += truth.part_area_mm2[label];
    }
    return fmt("%+.2f", 100 * (mine / true_area - 1));
  });
  row("watertight", "", [&](const Result& r) {
    return std::string(r.scores.watertight ? "yes" : "no");
  });
  row("volume error % (if closed)", "within 2", [&](const Result& r) {
    if (!r.scores.watertight) return std::string("open: none");
    return fmt("%+.2f", 100 * (r.scores.volume_mm3 / truth.volume_mm3 - 1));
  });
  row("components", "", [&](const Result& r) {
    return fmt("%.0f", double(r.scores.components));
  });
  row("edges shared when welded", "(two-sided sheets)", [&](const Result& r) {
    return fmt("%.0f", double(r.scores.welded_non_manifold_edges));
  });
  row("points meshed", "",
      [&](const Result& r) { return fmt("%.0f", double(r.points_meshed)); });
  row("faces", "",
      [&](const Result& r) { return fmt("%.0f", double(r.faces)); });
  row("web GLB MB", "<= 10",
      [&](const Result& r) { return fmt("%.2f", r.web_bytes / 1e6); });
  row("surface s (median)", "",
      [&](const Result& r) { return fmt("%.1f", r.surface_seconds); });
  row("total s (median)", "< 120 @ 2M pts",
      [&](const Result& r) { return fmt("%.1f", r.seconds); });
  row("total CPU s (median)", "",
      [&](const Result& r) { return fmt("%.1f", r.cpu_seconds); });
  row("peak RSS MB (VmHWM)", "",
      [&](const Result& r) { return fmt("%.0f", r.peak_mb); });
  row("synth eval chamfer mm (raw)", "",
      [&](const Result& r) { return fmt("%.4f", r.scores.synth_chamfer_mm); });
  row("synth eval NC (raw truth)", "", [&](const Result& r) {
    return fmt("%.4f", r.scores.synth_normal_consistency);
  });
}

void WritePicture(const std::string& input, const std::vector<Result>& results,
                  const TruthSurface& truth, const fs::path& out) {
  std::vector<std::string> titles = {"truth"};
  std::vector<const TriangleMesh*> meshes = {&truth.mesh};
  for (const Result& r : results) {
    titles.push_back(r.method + " (" + input + ")");
    meshes.push_back(&r.mesh);
  }
  Eigen::AlignedBox3f box;
  for (const Eigen::Vector3f& v : truth.mesh.vertices) box.extend(v);
  RasterCamera camera;
  camera.centre = box.center();
  camera.radius_mm = 0.55f * box.sizes().head<2>().maxCoeff();
  camera.size_px = 520;
  const fs::path path = out / ("compare_" + input + ".png");
  WriteImage(path, RenderComparison(titles, meshes, camera,
                                    {{-60.0, 25.0}, {-90.0, 88.0}}));
  std::printf("picture: %s\n", path.string().c_str());
}

}  // namespace

// `--picture MESH.ply... OUT.png`: the meshes side by side (real data, no
// truth to compare with).
int PictureOnly(const std::vector<std::string>& files) {
  std::vector<TriangleMesh> meshes;
  std::vector<std::string> titles;
  Eigen::AlignedBox3f box;
  for (size_t i = 0; i + 1 < files.size(); ++i) {
    meshes.push_back(ReadPlyMesh(files[i]));
    titles.push_back(fs::path(files[i]).parent_path().filename().string());
    for (const Eigen::Vector3f& v : meshes.back().vertices) box.extend(v);
  }
  Require<OptionError>(!meshes.empty(), "--picture MESH.ply... OUT.png");
  std::vector<const TriangleMesh*> pointers;
  for (const TriangleMesh& m : meshes) pointers.push_back(&m);
  RasterCamera camera;
  camera.centre = box.center();
  camera.radius_mm = 0.6f * box.sizes().maxCoeff();
  WriteImage(files.back(), RenderComparison(titles, pointers, camera,
                                            {{-60.0, 25.0}, {30.0, 60.0}}));
  std::printf("picture: %s\n", files.back().c_str());
  return 0;
}

int main(int argc, char** argv) {
  Args args;
  CLI::App app{
      "`ento3d mesh` scored against a synthetic specimen's true surface: for "
      "each input cloud and surface method the whole mesh pipeline, with "
      "chamfer and Hausdorff distances, normal consistency, per-part "
      "completeness / precision / area ratio at tau, area and volume "
      "against the truth, watertightness, median time and peak memory, and "
      "a picture of each mesh beside the true one (OUT/compare_INPUT.png).",
      "mesh_quality_bench"};
  bench::SetUpApp(app);
  AddFlags(app, &args);
  if (const std::optional<int> done = bench::Parse(app, argc, argv))
    return *done;
  if (args.out.empty()) args.out = args.folder / "mesh_quality";
  try {
    if (!args.picture.empty()) return PictureOnly(args.picture);
    omp_set_num_threads(args.threads);
    fs::create_directories(args.out);
    const TruthSurface truth = LoadTruthSurface(args.folder, 1000.0);
    std::printf(
        "truth %s: %zu faces; ground pixel %.4f mm; area %.3f mm^2 "
        "(exterior%s; raw mesh %.3f), volume %.4f mm^3 "
        "(union of closed parts; %zu of %zu grid rays dropped; sum of "
        "parts %.4f) [computed here from truth/mesh.ply, %.1f s]\n",
        args.folder.string().c_str(), truth.mesh.faces.size(),
        truth.ground_pixel_mm, truth.area_mm2,
        truth.sheet_wings ? "; wing sheets both sides" : "", truth.raw_area_mm2,
        truth.volume_mm3, truth.volume_rays_dropped, truth.volume_rays,
        truth.sum_of_primitive_volumes_mm3, truth.seconds);
    for (int label = 1; label < kNumParts; ++label)
      std::printf("  true %s area %.3f mm^2\n", PartName(label),
                  truth.part_area_mm2[label]);

    if (!args.score.empty()) {
      std::vector<Result> results;
      for (const std::string& path : args.score) {
        Result r;
        r.method = fs::path(path).parent_path().filename().string();
        r.mesh = ReadPlyMesh(path);
        r.faces = r.mesh.faces.size();
        r.scores =
            ScoreMesh(r.mesh, truth, args.tau_px * truth.ground_pixel_mm);
        results.push_back(std::move(r));
      }
      PrintTable("given meshes", results, truth, args);
      WritePicture("given", results, truth, args.out);
      return 0;
    }
    auto wanted = [&](const std::string& name) {
      return std::find(args.inputs.begin(), args.inputs.end(), name) !=
             args.inputs.end();
    };
    std::vector<std::pair<std::string, PointCloud>> inputs;
    if (wanted("true-depth"))
      inputs.emplace_back(
          "true-depth",
          CloudFromTrueDepth(args.folder, truth, args.points,
                             args.noise_px * truth.ground_pixel_mm, 3));
    const fs::path fused = args.folder / "dense" / "fused.ply";
    std::error_code ec;
    if (wanted("densify") && fs::exists(fused, ec))
      inputs.emplace_back("densify", ReadPlyPointCloud(fused));
    for (const auto& [name, cloud] : inputs) {
      std::vector<Result> results;
      for (const std::string& method : args.methods) {
        try {  // a failed method is a row of the report, not the end of it
          results.push_back(RunMethod(cloud, method, truth, args,
                                      args.out / (name + "_" + method)));
        } catch (const Error& e) {
          std::printf("\ninput %s, method %s: FAILED: %s\n", name.c_str(),
                      method.c_str(), e.what());
        }
      }
      if (results.empty()) continue;
      PrintTable(name, results, truth, args);
      std::fflush(stdout);
      WritePicture(name, results, truth, args.out);
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mesh_quality_bench: %s\n", e.what());
    return 1;
  }
}
