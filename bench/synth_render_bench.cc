// Times the synthetic specimen renderer: the 60-view reference protocol at
// 640x480 all-in-focus and with the default focus sweep (1 mm rail steps
// over the specimen's depth), and two views at the reference camera's
// 2736x1824 (ray casting, thin-lens defocus and 8-bit finishing; no files).
// Prints a table: median of several runs, peak memory, core count.
//
//   synth_render_bench [RUNS]     (default 3 runs per row)
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "bench/bench_cli.h"
#include "bench/bench_util.h"
#include "core/rig_model.h"
#include "synth/focus_sweep.h"
#include "synth/render_defocus.h"
#include "synth/render_sensor.h"
#include "synth/render_view.h"
#include "synth/scene_rig.h"
#include "synth/scene_specimen.h"

using ento3d::bench::CpuSeconds;
using ento3d::bench::Median;
using ento3d::bench::PeakRssMiB;
using ento3d::bench::SecondsSince;

namespace {

using namespace ento3d;

const cv::Vec3f kBackground(0.78f, 0.80f, 0.84f);

// Runs `work` `runs` times; prints the median and the per-view time.
void Row(const char* name, int runs, int views,
         const std::function<long()>& work) {
  std::vector<double> seconds;
  long rays = 0;
  const double cpu_start = CpuSeconds();
  for (int i = 0; i < runs; ++i) {
    const auto start = std::chrono::steady_clock::now();
    rays = work();
    seconds.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
            .count());
  }
  const double median = Median(seconds);
  std::printf("%-48s %5d %10.3f %10.3f %10.3f %9.2f %9.0f\n", name, runs,
              median, median / views, (CpuSeconds() - cpu_start) / runs / views,
              rays / 1e6, PeakRssMiB());
  std::fflush(stdout);
}

RigModel MakeRig(int width, int height) {
  SynthRigOptions options;
  options.width = width;
  options.height = height;
  return RigModel(MakeSynthRig(options));
}

// Renders, defocuses and finishes (to 8-bit) every slice of `views`.
// With `spread_over` > 0, the sweep's slices stand for first, middle and
// last of that many.
long RenderSlices(const SpecimenRenderer& renderer, const RigModel& rig,
                  const FocusSweep& sweep, const std::vector<RigView>& views,
                  int spread_over) {
  const Camera camera = rig.MakeCamera();
  DefocusOptions defocus;
  defocus.focus_distance_mm = sweep.focus_distance_mm;
  long rays = 0;
  for (const RigView& view : views) {
    for (int k = 0; k < sweep.slices; ++k) {
      const int s = spread_over > 0
                        ? k * (spread_over - 1) / std::max(1, sweep.slices - 1)
                        : k;
      const Rigid3 lamp = rig.CamFromWorld(view, 0);
      const RenderedView v =
          renderer.Render(camera, rig.CamFromWorld(view, s), &lamp);
      FinishImage(ApplyDefocus(v.color, v.DepthOfCoveredPixels(),
                               camera.MeanFocalLength(), defocus, kBackground),
                  {}, view.index * 100 + s);
      rays += v.rays;
    }
  }
  return rays;
}

// Renders and finishes the all-in-focus image of every view.
long RenderSharp(const SpecimenRenderer& renderer, const RigModel& rig,
                 const std::vector<RigView>& views) {
  const Camera camera = rig.MakeCamera();
  long rays = 0;
  for (const RigView& view : views) {
    const RenderedView v = renderer.Render(camera, rig.CamFromWorld(view));
    FinishImage(v.color, {}, view.index);
    rays += v.rays;
  }
  return rays;
}

struct Args {
  int runs = 3;  // per row (positional RUNS); each row's time is their median
};

void AddFlags(CLI::App& app, Args* args) {
  app.add_option("runs", args->runs,
                 "Runs per row (at least 1); each row's time is their median")
      ->check(bench::AtLeast(1))
      ->capture_default_str();
}

int Run(const Args& args) {
  const int runs = args.runs;
  std::printf("synth_render_bench: %u hardware threads, %d runs per row\n",
              std::thread::hardware_concurrency(), runs);
  std::printf("%-48s %5s %10s %10s %10s %9s %9s\n", "case", "runs", "median_s",
              "per_view_s", "cpu_s/view", "Mrays", "peak_MiB");

  Specimen specimen;
  std::unique_ptr<SpecimenRenderer> renderer;
  Row("scene: specimen mesh + BVHs", runs, 1, [&] {
    specimen = MakeSpecimen({});
    renderer = std::make_unique<SpecimenRenderer>(specimen, RenderOptions{});
    return 0L;
  });
  std::printf("  (%zu triangles, %zu primitives)\n", specimen.NumTriangles(),
              specimen.primitives.size());

  const TriangleMesh mesh = specimen.Mesh();
  for (const auto& [width, height] : {std::pair{640, 480}, {2736, 1824}}) {
    const RigModel rig = MakeRig(width, height);
    const FocusSweep sweep = PlanFocusSweep(rig, mesh.vertices, 0, 1.0);
    std::printf("  %dx%d: default sweep %d slices of 1 mm (depth %.1f mm)\n",
                width, height, sweep.slices,
                sweep.far_depth_mm - sweep.near_depth_mm);
    const bool large = width > 1000;
    const std::string size =
        std::to_string(width) + "x" + std::to_string(height);
    // All 60 views sharp at 640x480; one side view at full size.
    std::vector<RigView> views = rig.views();
    if (large) views = {rig.views()[25]};
    Row((std::to_string(views.size()) + " views " + size + " all-in-focus")
            .c_str(),
        large ? 1 : runs, static_cast<int>(views.size()),
        [&] { return RenderSharp(*renderer, rig, views); });
    // Slices: three views (side, front, top tilt) at 640x480, each with the
    // whole sweep; at full size one side view's first, middle and last
    // slice (the per-view column is then per slice).
    FocusSweep part = sweep;
    std::vector<RigView> slice_views = {rig.views()[25], rig.views()[20],
                                        rig.views()[45]};
    int unit = 3;
    if (large) {
      slice_views = {rig.views()[25]};
      part.slices = 3;
    }
    Row((std::to_string(slice_views.size()) + " views " + size + " x " +
         std::to_string(part.slices) +
         (large ? " slices (per slice)" : " slices (per view)"))
            .c_str(),
        1, unit, [&] {
          return RenderSlices(*renderer, rig, part, slice_views,
                              large ? sweep.slices : 0);
        });
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  CLI::App app{
      "Times the synthetic specimen renderer: the 60-view reference protocol "
      "at 640x480 all-in-focus and with the default focus sweep, and two "
      "views at the reference camera's 2736x1824 (no files). Prints the "
      "median of several runs per row, peak memory and the core count.",
      "synth_render_bench"};
  ento3d::bench::SetUpApp(app);
  AddFlags(app, &args);
  if (const std::optional<int> done = ento3d::bench::Parse(app, argc, argv))
    return *done;
  try {
    return Run(args);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "synth_render_bench: %s\n", e.what());
    return 1;
  }
}
