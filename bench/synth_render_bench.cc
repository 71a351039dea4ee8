// Times the synthetic specimen renderer: the 60-view reference protocol at
// 640x480, one view at the reference camera's 2736x1824, and focus slices
// (ray casting plus thin-lens defocus). Prints a table: median of several
// runs, peak memory, core count.
//
//   synth_render_bench [RUNS]     (default 3 runs per row)
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "core/rig_model.h"
#include "synth/render_defocus.h"
#include "synth/render_sensor.h"
#include "synth/render_view.h"
#include "synth/scene_rig.h"
#include "synth/scene_specimen.h"

namespace {

using namespace ento3d;

const cv::Vec3f kBackground(0.78f, 0.80f, 0.84f);

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double PeakRssMiB() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;  // kilobytes on Linux
}

// Runs `work` `runs` times; prints the median and the per-view time.
void Row(const char* name, int runs, int views,
         const std::function<long()>& work) {
  std::vector<double> seconds;
  long rays = 0;
  for (int i = 0; i < runs; ++i) {
    const auto start = std::chrono::steady_clock::now();
    rays = work();
    seconds.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
            .count());
  }
  const double median = Median(seconds);
  std::printf("%-44s %5d %10.3f %10.3f %9.2f %9.0f\n", name, runs, median,
              median / views, rays / 1e6, PeakRssMiB());
  std::fflush(stdout);
}

RigModel MakeRig(int width, int height, int slices) {
  SynthRigOptions options;
  options.width = width;
  options.height = height;
  options.slices = slices;
  return RigModel(MakeSynthRig(options));
}

}  // namespace

int main(int argc, char** argv) {
  const int runs = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  std::printf("synth_render_bench: %u hardware threads, %d runs per row\n",
              std::thread::hardware_concurrency(), runs);
  std::printf("%-44s %5s %10s %10s %9s %9s\n", "case", "runs", "median_s",
              "per_view_s", "Mrays", "peak_MiB");

  Specimen specimen;
  std::unique_ptr<SpecimenRenderer> renderer;
  Row("scene: specimen mesh + BVHs", runs, 1, [&] {
    specimen = MakeSpecimen({});
    renderer = std::make_unique<SpecimenRenderer>(specimen, RenderOptions{});
    return 0L;
  });
  std::printf("  (%zu triangles, %zu primitives)\n", specimen.NumTriangles(),
              specimen.primitives.size());

  const RigModel small = MakeRig(640, 480, 10);
  const Camera small_camera = small.MakeCamera();
  Row("render 60 views 640x480 (sharp)", runs, 60, [&] {
    long rays = 0;
    for (const RigView& view : small.views()) {
      rays += renderer->Render(small_camera, small.CamFromWorld(view)).rays;
    }
    return rays;
  });
  Row("render+finish 60 views 640x480 (to 8-bit)", runs, 60, [&] {
    long rays = 0;
    for (const RigView& view : small.views()) {
      const RenderedView v =
          renderer->Render(small_camera, small.CamFromWorld(view));
      FinishImage(v.color, {}, view.index);
      rays += v.rays;
    }
    return rays;
  });

  DefocusOptions defocus;
  defocus.focus_distance_mm = SynthFocusDistance(small.config());
  const RigView& side = small.views()[25];
  Row("10 slices of 1 view 640x480 (render+defocus)", runs, 1, [&] {
    long rays = 0;
    for (int s = 0; s < 10; ++s) {
      const RenderedView v =
          renderer->Render(small_camera, small.CamFromWorld(side, s));
      ApplyDefocus(v.color, v.depth, small_camera.MeanFocalLength(), defocus,
                   kBackground);
      rays += v.rays;
    }
    return rays;
  });

  const RigModel large = MakeRig(2736, 1824, 10);
  const Camera large_camera = large.MakeCamera();
  const RigView& large_side = large.views()[25];
  RenderedView large_view;
  Row("render 1 view 2736x1824 (sharp)", runs, 1, [&] {
    large_view = renderer->Render(large_camera, large.CamFromWorld(large_side));
    return large_view.rays;
  });
  Row("defocus 1 slice 2736x1824", runs, 1, [&] {
    ApplyDefocus(large_view.color, large_view.depth,
                 large_camera.MeanFocalLength(), defocus, kBackground);
    return 0L;
  });
  Row("10 slices of 1 view 2736x1824 (render+defocus)", 1, 1, [&] {
    long rays = 0;
    for (int s = 0; s < 10; ++s) {
      const RenderedView v =
          renderer->Render(large_camera, large.CamFromWorld(large_side, s));
      ApplyDefocus(v.color, v.depth, large_camera.MeanFocalLength(), defocus,
                   kBackground);
      rays += v.rays;
    }
    return rays;
  });
  return 0;
}
