// Times the cloud-vs-true-mesh evaluation (synth/cloud_metrics.h) on a
// specimen-sized scene: a ~200k-triangle mesh (a bumpy ellipsoid body and
// six thin labelled legs) and a 2-million-point noisy cloud sampled from it.
// Prints one table: the median of several runs per stage, the peak RSS and
// the core count.
//   metrics_bench [--points N] [--runs R]
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <omp.h>
#include <CLI/CLI.hpp>

#include "bench/bench_cli.h"
#include "bench/bench_util.h"
#include "synth/cloud_metrics.h"
#include "synth/mesh_distance.h"
#include "synth/point_kd_tree.h"
#include "synth/surface_sampling.h"

using ento3d::bench::Median;
using ento3d::bench::PeakRssMiB;
using ento3d::bench::SecondsSince;

namespace {

using ento3d::TriangleMesh;

// A closed tube or ellipsoid as a (rings x segments) grid with two poles.
// `radius(u, v)` gives the point for u in [0, 1] along, v around.
TriangleMesh Grid(int rings, int segments, int label,
                  const std::function<Eigen::Vector3f(double, double)>& at) {
  TriangleMesh mesh;
  for (int i = 0; i <= rings; ++i) {
    for (int j = 0; j < segments; ++j) {
      mesh.vertices.push_back(
          at(static_cast<double>(i) / rings, 2.0 * M_PI * j / segments));
    }
  }
  for (int i = 0; i < rings; ++i) {
    for (int j = 0; j < segments; ++j) {
      const int a = i * segments + j, b = i * segments + (j + 1) % segments;
      const int c = a + segments, d = b + segments;
      mesh.faces.emplace_back(a, b, d);
      mesh.faces.emplace_back(a, d, c);
    }
  }
  mesh.face_labels.assign(mesh.faces.size(), label);
  return mesh;
}

TriangleMesh MakeSpecimen() {
  // Body: 15 x 5 x 4 mm ellipsoid with bumps, 300 x 500 grid = 300k faces
  // would be too many; 250 x 300 = 150k.
  TriangleMesh mesh = Grid(250, 300, 1, [](double u, double v) {
    const double theta = M_PI * u;
    const double bump = 1.0 + 0.03 * std::sin(9 * theta) * std::cos(7 * v);
    return Eigen::Vector3f(7.5 * std::cos(theta) * bump,
                           2.5 * std::sin(theta) * std::cos(v) * bump,
                           2.0 * std::sin(theta) * std::sin(v) * bump);
  });
  // Six legs: tubes of radius 0.15 mm and 8 mm long, 150 x 24 grids.
  for (int leg = 0; leg < 6; ++leg) {
    const double x0 = -3.0 + 3.0 * (leg / 2);
    const double side = leg % 2 ? 1.0 : -1.0;
    mesh.Append(Grid(150, 24, 2, [=](double u, double v) {
      const double r = 0.15 * (1.0 - 0.5 * u);
      const Eigen::Vector3d axis_point(x0 + 1.5 * u, side * (2.0 + 6.0 * u),
                                       -1.0 - 2.0 * u);
      return Eigen::Vector3f(
          (axis_point + r * Eigen::Vector3d(std::cos(v), 0, std::sin(v)))
              .cast<float>());
    }));
  }
  return mesh;
}

ento3d::PointCloud MakeCloud(const TriangleMesh& mesh, long points) {
  ento3d::SurfaceSamplingOptions sampling;
  sampling.samples_per_mm2 = 1e6;
  sampling.max_samples = points;
  sampling.seed = 42;
  ento3d::PointCloud cloud;
  cloud.points = ento3d::SampleSurface(mesh, sampling).points;
  std::mt19937 rng(5);
  std::normal_distribution<float> noise(0.0f, 0.01f);
  std::uniform_real_distribution<float> outlier(-8.0f, 8.0f);
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    if (i % 20 == 0) {  // 5% outliers
      cloud.points[i] = {outlier(rng), outlier(rng) / 2, outlier(rng) / 2};
    } else {
      cloud.points[i] += Eigen::Vector3f(noise(rng), noise(rng), noise(rng));
    }
  }
  return cloud;
}

struct Args {
  long num_points = 2'000'000;  // of the noisy cloud sampled from the mesh
  int runs = 3;                 // each stage's time is their median
};

void AddFlags(CLI::App& app, Args* args) {
  app.add_option("--points", args->num_points,
                 "Points of the noisy cloud sampled from the true mesh")
      ->check(ento3d::bench::AtLeast(1))
      ->capture_default_str();
  ento3d::bench::AddRunsFlag(app, &args->runs);
}

double Seconds(const std::function<void()>& run) {
  const auto start = std::chrono::steady_clock::now();
  run();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
      .count();
}

int Run(const Args& args) {
  const long num_points = args.num_points;
  const int runs = args.runs;
  const TriangleMesh mesh = MakeSpecimen();
  const ento3d::PointCloud cloud = MakeCloud(mesh, num_points);
  ento3d::CloudMetricsOptions options;
  options.thresholds_mm = {0.02, 0.05};

  std::vector<double> t_bvh, t_acc, t_sample, t_tree, t_comp, t_total;
  ento3d::CloudMetrics metrics;
  for (int run = 0; run < runs; ++run) {
    std::unique_ptr<ento3d::TriangleBvh> bvh;
    std::vector<float> d;
    std::vector<int32_t> f;
    ento3d::SurfaceSamples samples;
    std::unique_ptr<ento3d::PointKdTree> tree;
    t_bvh.push_back(Seconds([&] { bvh.reset(new ento3d::TriangleBvh(mesh)); }));
    t_acc.push_back(
        Seconds([&] { ento3d::ClosestDistances(*bvh, cloud.points, &d, &f); }));
    t_sample.push_back(Seconds(
        [&] { samples = ento3d::SampleSurface(mesh, options.sampling); }));
    t_tree.push_back(
        Seconds([&] { tree.reset(new ento3d::PointKdTree(cloud.points)); }));
    t_comp.push_back(
        Seconds([&] { ento3d::NearestDistances(*tree, samples.points, &d); }));
    t_total.push_back(Seconds(
        [&] { metrics = ento3d::EvaluateCloud(cloud, mesh, options); }));
  }
  std::printf("metrics_bench: cloud vs true mesh, median of %d runs\n", runs);
  std::printf("  mesh %zu triangles, cloud %zu points, %zu surface samples\n",
              mesh.faces.size(), cloud.size(), metrics.num_surface_samples);
  std::printf("  threads %d (OpenMP), hardware cores %u\n",
              omp_get_max_threads(), std::thread::hardware_concurrency());
  std::printf("  %-34s %10s\n", "stage", "seconds");
  std::printf("  %-34s %10.3f\n", "build triangle BVH", Median(t_bvh));
  std::printf("  %-34s %10.3f\n", "accuracy: cloud -> mesh distances",
              Median(t_acc));
  std::printf("  %-34s %10.3f\n", "sample the true surface", Median(t_sample));
  std::printf("  %-34s %10.3f\n", "build k-d tree of the cloud",
              Median(t_tree));
  std::printf("  %-34s %10.3f\n", "completeness: samples -> cloud",
              Median(t_comp));
  std::printf("  %-34s %10.3f\n", "EvaluateCloud, all of it", Median(t_total));
  std::printf("  peak RSS %.1f MiB\n", PeakRssMiB());
  const ento3d::CloudPartMetrics& all = metrics.parts[0];
  std::printf("  check: accuracy median %.4f mm, F@0.05 %.3f\n",
              all.accuracy.median, all.scores[1].fscore);
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  Args args;
  CLI::App app{
      "Times the cloud-vs-true-mesh evaluation (synth/cloud_metrics.h) on a "
      "specimen-sized scene: a ~200k-triangle mesh and a noisy cloud sampled "
      "from it. Prints the median of several runs per stage, the peak RSS "
      "and the core count.",
      "metrics_bench"};
  ento3d::bench::SetUpApp(app);
  AddFlags(app, &args);
  if (const std::optional<int> done = ento3d::bench::Parse(app, argc, argv))
    return *done;
  try {
    return Run(args);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "metrics_bench: %s\n", e.what());
    return 1;
  }
}
