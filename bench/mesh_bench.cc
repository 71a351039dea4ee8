// mesh_bench: time and accuracy of `ento3d mesh` on a 2-million-point cloud
// sampled from an analytic insect-body-like ellipsoid (10 x 3 x 2.5 mm) with
// noise and 1% outliers: clean-up + Poisson + trim + repair + export, on 2
// threads by default. Prints the median of several runs per stage, peak
// RSS, and area / volume / distance errors against the analytic surface.
//
//   mesh_bench [points=2000000] [runs=3] [threads=2] [voxel_mm=0.05]
//              [--NAME VALUE: the pipeline's other options, as `ento3d mesh`]
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <optional>
#include <random>
#include <thread>
#include <vector>

#include <omp.h>
#include <CLI/CLI.hpp>

#include "bench/bench_cli.h"
#include "bench/bench_util.h"
#include "cli/option_flags.h"
#include "core/mesh_topology.h"
#include "mesh/mesh_pipeline.h"
#include "mesh/test_shapes.h"

using ento3d::bench::Median;
using ento3d::bench::PeakRssMiB;
using ento3d::bench::SecondsSince;

namespace {

using namespace ento3d;

// First-order distance of p to the ellipsoid with semi-axes r.
double EllipsoidDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& r) {
  const Eigen::Vector3d q = p.cwiseQuotient(r);
  const double g = q.norm();
  const Eigen::Vector3d gradient = q.cwiseQuotient(r) / g;
  return std::abs(g - 1.0) / gradient.norm();
}

// The arguments, all positional and optional, in this order.
struct Args {
  size_t points = 2000000;  // of the cloud, 1% of them outliers
  int runs = 3;             // each stage's time is their median
  int threads = 2;          // OpenMP threads
  double voxel_mm = 0.05;   // the clean-up's voxel size
  // The pipeline's other options (--NAME flags, Poisson by default); the
  // voxel size and the threads come from the positional arguments.
  MeshPipelineOptions options = PoissonOptions();

  static MeshPipelineOptions PoissonOptions() {
    MeshPipelineOptions options;
    options.surface.method = SurfaceMethod::kPoisson;
    return options;
  }
};

void AddFlags(CLI::App& app, Args* args) {
  app.add_option("points", args->points,
                 "Points of the cloud sampled from the ellipsoid (1% of them "
                 "outliers)")
      ->check(bench::AtLeast(1))
      ->capture_default_str();
  app.add_option("runs", args->runs,
                 "Runs of the pipeline (at least 1); times are their median")
      ->check(bench::AtLeast(1))
      ->capture_default_str();
  app.add_option("threads", args->threads, "Threads (OpenMP and clean-up)")
      ->check(bench::AtLeast(1))
      ->capture_default_str();
  app.add_option("voxel_mm", args->voxel_mm,
                 "Voxel size of the clean-up's down-sampling, mm")
      ->capture_default_str();
  cli::AddOptionFlags(&app, &args->options, "Mesh options",
                      {"voxel", "num-threads"});
}

int Run(const Args& args) {
  const size_t points = args.points;
  const int runs = args.runs;
  const int threads = args.threads;
  const double voxel = args.voxel_mm;
  omp_set_num_threads(threads);
  const Eigen::Vector3d radii(5.0, 1.5, 1.25);

  PointCloud cloud =
      testing::SampleEllipsoid(points - points / 100, radii, 0.005, 11);
  cloud.normals.clear();  // as from a cloud without normals: estimated
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> box(-6.0f, 6.0f);
  while (cloud.size() < points)
    cloud.points.emplace_back(box(rng), box(rng) * 0.4f, box(rng) * 0.4f);
  for (size_t i = 0; i < cloud.size(); ++i)
    cloud.colors.push_back(Vector3ub(180, 120, 60));

  // Reference area: a fine icosphere mapped onto the ellipsoid.
  TriangleMesh reference = testing::IcoSphere(7);
  for (Eigen::Vector3f& v : reference.vertices)
    v = v.cwiseProduct(radii.cast<float>());
  const double true_area = reference.SurfaceArea();
  const double true_volume = 4.0 / 3.0 * M_PI * radii.prod();

  MeshPipelineOptions options = args.options;
  options.cleanup.voxel_size_mm = voxel;
  options.cleanup.num_threads = threads;
  const std::filesystem::path out =
      std::filesystem::temp_directory_path() / "ento3d_mesh_bench";
  std::vector<double> total, cleanup, surface, repair, colour;
  MeshPipelineSummary summary;
  TriangleMesh mesh;
  for (int run = 0; run < runs; ++run) {
    mesh = RunMeshPipeline(cloud, MeshInputs{}, options, out, &summary);
    total.push_back(summary.seconds);
    cleanup.push_back(summary.cleanup.seconds);
    surface.push_back(summary.surface.seconds);
    repair.push_back(summary.repair.seconds);
    colour.push_back(summary.colour.seconds);
  }
  double mean_distance = 0.0, max_distance = 0.0;
  for (const Eigen::Vector3f& v : mesh.vertices) {
    const double d = EllipsoidDistance(v.cast<double>(), radii);
    mean_distance += d;
    max_distance = std::max(max_distance, d);
  }
  mean_distance /= double(std::max<size_t>(1, mesh.vertices.size()));
  const double volume = SignedVolume(mesh);

  std::printf(
      "mesh_bench: %zu points (1%% outliers, noise 0.005 mm), voxel "
      "%.3f mm, %d run(s), %d thread(s) (hardware_concurrency %u)\n",
      points, voxel, runs, threads, std::thread::hardware_concurrency());
  std::printf("%-34s %12s\n", "stage", "median s");
  std::printf("%-34s %12.2f\n", "clean-up (voxel, SOR, normals, MST)",
              Median(cleanup));
  std::printf("%-34s %12.2f\n", "surface (Poisson + trim)", Median(surface));
  std::printf("%-34s %12.2f\n", "repair", Median(repair));
  std::printf("%-34s %12.2f\n", "colour (from cloud)", Median(colour));
  std::printf("%-34s %12.2f\n", "total incl. export", Median(total));
  std::printf("%-34s %12.1f\n", "peak RSS (MB)", PeakRssMiB());
  std::printf("%-34s %12zu\n", "points after clean-up",
              summary.cleanup.output_points);
  std::printf("%-34s %12zu\n", "faces", mesh.faces.size());
  std::printf("%-34s %12s\n", "watertight",
              summary.topology.IsWatertight() ? "yes" : "no");
  std::printf("%-34s %12.3f\n", "area error (%)",
              100.0 * (mesh.SurfaceArea() - true_area) / true_area);
  std::printf("%-34s %12.3f\n", "volume error (%)",
              100.0 * (volume - true_volume) / true_volume);
  std::printf("%-34s %12.5f\n", "mean vertex distance (mm)", mean_distance);
  std::printf("%-34s %12.5f\n", "max vertex distance (mm)", max_distance);
  std::printf("%-34s %12zu\n", "web GLB bytes", summary.web_bytes);
  std::filesystem::remove_all(out);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  CLI::App app{
      "Time and accuracy of `ento3d mesh` (clean-up + Poisson + trim + "
      "repair + export) on a cloud sampled from an insect-body-like "
      "ellipsoid (10 x 3 x 2.5 mm) with noise and 1% outliers: the median of "
      "several runs per stage, peak RSS, and area / volume / distance errors "
      "against the analytic surface.",
      "mesh_bench"};
  ento3d::bench::SetUpApp(app);
  AddFlags(app, &args);
  if (const std::optional<int> done = ento3d::bench::Parse(app, argc, argv))
    return *done;
  try {
    return Run(args);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mesh_bench: %s\n", e.what());
    return 1;
  }
}
