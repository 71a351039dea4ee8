// DAISY multi-view stereo on the real calibrated sets of ../shared/datasets,
// which have no true surface: Middlebury templeRing (given calibration) and
// DTU scan24 (given calibration and masks). Per set: fused points, the
// share of them inside the object's box (templeRing's README gives a tight
// one), completeness of the depth maps inside the masks, cross-view depth
// agreement, time (median of --runs), peak memory, and a picture of the
// cloud from three sides.
//   dense_real_bench DATASETS [--only temple|dtu] [--runs R]
//       [--dtu-scale S] [--pictures DIR] [matching flags: those of `ento3d
//       densify`, e.g. --stride N (default 2), --min-texture STD,
//       --shading-sigma S, --ncc-shading-sigma S]
// Masks for scoring: DTU's own. templeRing has none, and is matched without
// (as scripts/demo does): its silhouette for scoring is the bright plaster
// against the black cloth (grey > 40 after a 5x5 median, inside the box's
// projection), an approximation this bench states with the number.
// Cross-view agreement: each depth pixel's point, projected into the 4
// views whose optical axes are nearest; the smallest difference between
// its depth there and that view's own depth map, in that view's pixel
// footprints (depth / focal length), as a median and the shares within 1
// and 2 footprints, over the pixels some neighbour has a depth for.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

#include "bench/bench_cli.h"
#include "bench/bench_util.h"
#include "cli/option_flags.h"
#include "colmap_bridge/dtu.h"
#include "colmap_bridge/middlebury.h"
#include "core/error.h"
#include "core/image_io.h"
#include "daisy_mvs/daisy_mvs.h"

namespace fs = std::filesystem;
using namespace ento3d;
using ento3d::bench::Median;
using ento3d::bench::PeakRssMiB;

namespace {

struct RealSet {
  std::string name;
  std::vector<MvsView> views;
  std::vector<cv::Mat> score_masks;  // the silhouettes completeness is in
  std::string mask_source;
  DaisyMvsOptions options;
  // An axis-aligned box the object lies in (templeRing's README), or empty.
  bool has_box = false;
  Eigen::Vector3d box_min, box_max;
};

MvsView ViewFromImage(const Reconstruction& model, image_t id,
                      const fs::path& path, double scale) {
  const Image& image = model.image(id);
  MvsView view;
  view.image_id = id;
  view.name = path.stem().string();
  view.image_name = image.name;
  view.camera = model.camera(image.camera_id);
  view.cam_from_world = image.cam_from_world;
  view.color = ReadImage(path, ImageReadMode::kColor);
  if (scale != 1.0) {
    Require(view.camera.ModelName() == "PINHOLE", path.string(),
            ": only PINHOLE cameras are rescaled here");
    cv::resize(view.color, view.color, cv::Size(), scale, scale,
               cv::INTER_AREA);
    std::vector<double>& p = view.camera.params;  // fx fy cx cy
    p[0] *= scale;
    p[1] *= scale;
    p[2] = (p[2] + 0.5) * scale - 0.5;
    p[3] = (p[3] + 0.5) * scale - 0.5;
    view.camera.width = view.color.cols;
    view.camera.height = view.color.rows;
  }
  cv::cvtColor(view.color, view.gray, cv::COLOR_BGR2GRAY);
  Require<FormatError>(view.gray.cols == view.camera.width &&
                           view.gray.rows == view.camera.height,
                       path.string(), ": image size differs from its camera");
  return view;
}

// The projection of a box's corners: their convex hull, filled.
cv::Mat BoxSilhouette(const MvsView& view, const Eigen::Vector3d& lo,
                      const Eigen::Vector3d& hi) {
  std::vector<cv::Point> corners;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d x((k & 1) ? hi.x() : lo.x(),
                            (k & 2) ? hi.y() : lo.y(),
                            (k & 4) ? hi.z() : lo.z());
    Eigen::Vector2d xy;
    if (view.camera.Project(view.cam_from_world * x, &xy))
      corners.emplace_back(cvRound(xy.x()), cvRound(xy.y()));
  }
  cv::Mat mask(view.gray.size(), CV_8U, cv::Scalar(0));
  if (corners.size() < 3) return mask;
  std::vector<cv::Point> hull;
  cv::convexHull(corners, hull);
  cv::fillConvexPoly(mask, hull, cv::Scalar(255));
  return mask;
}

RealSet LoadTemple(const fs::path& datasets, const DaisyMvsOptions& options) {
  const fs::path dir = datasets / "middlebury" / "templeRing";
  MiddleburyOptions mo;
  mo.scale = 1000.0;  // metres -> mm
  const Reconstruction model = ReadMiddleburyPar(dir / "templeR_par.txt", mo);
  RealSet set;
  set.name = "templeRing";
  set.has_box = true;  // README.txt, metres, with 2 mm of slack
  set.box_min = Eigen::Vector3d(-23.121, -38.009, -91.940).array() - 2.0;
  set.box_max = Eigen::Vector3d(78.626, 121.636, -17.395).array() + 2.0;
  for (const auto& [id, image] : model.images()) {
    set.views.push_back(ViewFromImage(model, id, dir / image.name, 1.0));
    const MvsView& view = set.views.back();
    cv::Mat smooth, bright;
    cv::medianBlur(view.gray, smooth, 5);
    cv::threshold(smooth, bright, 40, 255, cv::THRESH_BINARY);
    set.score_masks.push_back(bright &
                              BoxSilhouette(view, set.box_min, set.box_max));
  }
  set.mask_source =
      "bright pixels (grey > 40) inside the box's projection; matched "
      "without masks";
  // As scripts/demo: the box lies within 175 mm of the origin (unless
  // --sphere-radius gives a radius).
  set.options = options;
  if (set.options.bounding_sphere_radius <= 0)
    set.options.bounding_sphere_radius = 175.0;
  return set;
}

RealSet LoadDtu(const fs::path& datasets, const DaisyMvsOptions& options,
                double scale) {
  const fs::path dir = datasets / "dtu" / "scan24";
  DtuOptions dto;
  dto.images_dir = dir / "images";
  const Reconstruction model = ReadDtuCameras(dir / "cameras_sphere.npz", dto);
  std::vector<fs::path> masks;
  for (const auto& entry : fs::directory_iterator(dir / "mask"))
    if (entry.path().extension() == ".png") masks.push_back(entry.path());
  std::sort(masks.begin(), masks.end());
  Require<FileError>(masks.size() == model.images().size(),
                     (dir / "mask").string(), ": ", masks.size(), " masks for ",
                     model.images().size(), " images");
  RealSet set;
  set.name = "dtu/scan24";
  size_t k = 0;
  for (const auto& [id, image] : model.images()) {
    MvsView view = ViewFromImage(model, id, dir / "images" / image.name, scale);
    cv::Mat mask = ReadImage(masks[k++], ImageReadMode::kGray);
    cv::resize(mask, mask, view.gray.size(), 0, 0, cv::INTER_NEAREST);
    view.mask = mask > 127;
    set.score_masks.push_back(view.mask.clone());
    set.views.push_back(std::move(view));
  }
  set.mask_source = "DTU's masks (also used for matching)";
  set.options = options;
  return set;
}

struct Agreement {
  long checked = 0;  // depth pixels some neighbour has a depth for
  double median_px = 0, within_1px = 0, within_2px = 0;
};

// The 4 views whose optical axes are nearest to view i's.
std::vector<int> NearestViews(const std::vector<MvsView>& views, int i) {
  auto axis = [&](int k) {
    return views[k].cam_from_world.rotation.inverse() *
           Eigen::Vector3d::UnitZ();
  };
  std::vector<std::pair<double, int>> by_angle;
  for (int k = 0; k < static_cast<int>(views.size()); ++k)
    if (k != i) by_angle.push_back({-axis(i).dot(axis(k)), k});
  std::sort(by_angle.begin(), by_angle.end());
  std::vector<int> nearest;
  for (size_t k = 0; k < by_angle.size() && k < 4; ++k)
    nearest.push_back(by_angle[k].second);
  return nearest;
}

Agreement CrossViewAgreement(const std::vector<MvsView>& views,
                             const std::vector<ViewDepth>& depths) {
  std::vector<std::vector<double>> per_view(views.size());
#pragma omp parallel for schedule(dynamic)
  for (int i = 0; i < static_cast<int>(views.size()); ++i) {
    const ViewDepth& vd = depths[i];
    if (vd.depth.empty()) continue;
    const Rigid3 world_from_cam = views[i].cam_from_world.Inverse();
    const std::vector<int> nearest = NearestViews(views, i);
    for (int r = 0; r < vd.depth.rows; ++r) {
      for (int c = 0; c < vd.depth.cols; ++c) {
        const float d = vd.depth.at<float>(r, c);
        if (d <= 0) continue;
        const Eigen::Vector3d world =
            world_from_cam * (views[i].camera.RayFromPixel(Eigen::Vector2d(
                                  c * vd.stride + 0.5, r * vd.stride + 0.5)) *
                              d);
        double best = -1;
        for (int j : nearest) {
          const ViewDepth& other = depths[j];
          if (other.depth.empty()) continue;
          const Eigen::Vector3d in_j = views[j].cam_from_world * world;
          Eigen::Vector2d xy;
          if (!views[j].camera.Project(in_j, &xy)) continue;
          const int cj = static_cast<int>(
                        std::lround((xy.x() - 0.5) / other.stride)),
                    rj = static_cast<int>(
                        std::lround((xy.y() - 0.5) / other.stride));
          if (cj < 0 || rj < 0 || cj >= other.depth.cols ||
              rj >= other.depth.rows)
            continue;
          const float dj = other.depth.at<float>(rj, cj);
          if (dj <= 0) continue;
          const double footprint = in_j.z() / views[j].camera.MeanFocalLength();
          const double px = std::abs(dj - in_j.z()) / footprint;
          if (best < 0 || px < best) best = px;
        }
        if (best >= 0) per_view[i].push_back(best);
      }
    }
  }
  std::vector<double> all;
  for (const auto& v : per_view) all.insert(all.end(), v.begin(), v.end());
  Agreement a;
  a.checked = static_cast<long>(all.size());
  if (all.empty()) return a;
  a.median_px = Median(all);
  a.within_1px =
      std::count_if(all.begin(), all.end(), [](double v) { return v <= 1.0; }) /
      static_cast<double>(all.size());
  a.within_2px =
      std::count_if(all.begin(), all.end(), [](double v) { return v <= 2.0; }) /
      static_cast<double>(all.size());
  return a;
}

// Share of the silhouettes' pixels (on each view's depth grid) with a
// depth: pooled over views, and the median view's.
void MaskCompleteness(const std::vector<ViewDepth>& depths,
                      const std::vector<cv::Mat>& masks, double* pooled,
                      double* median_view) {
  long inside = 0, covered = 0;
  std::vector<double> per_view;
  for (size_t i = 0; i < depths.size(); ++i) {
    const ViewDepth& vd = depths[i];
    long view_inside = 0, view_covered = 0;
    const int stride = vd.depth.empty() ? 1 : vd.stride;
    for (int y = 0; y < masks[i].rows; y += stride) {
      for (int x = 0; x < masks[i].cols; x += stride) {
        if (!masks[i].at<uchar>(y, x)) continue;
        ++view_inside;
        const int r = y / stride, c = x / stride;
        view_covered += !vd.depth.empty() && r < vd.depth.rows &&
                        c < vd.depth.cols && vd.depth.at<float>(r, c) > 0;
      }
    }
    inside += view_inside;
    covered += view_covered;
    if (view_inside > 0)
      per_view.push_back(static_cast<double>(view_covered) / view_inside);
  }
  *pooled = inside > 0 ? static_cast<double>(covered) / inside : 0;
  *median_view = Median(per_view);
}

// The cloud seen along each of its principal axes (orthographic, nearest
// point per pixel), three panels side by side on white.
cv::Mat ThreeSides(const PointCloud& cloud, int panel) {
  cv::Mat picture(panel, 3 * panel, CV_8UC3, cv::Scalar(255, 255, 255));
  if (cloud.empty()) return picture;
  // Framed on the object, not on stray points: centred on the median, axes
  // from the nearest 80 % of the points, scaled to the 95th percentile.
  Eigen::Vector3d centre;
  for (int k = 0; k < 3; ++k) {
    std::vector<double> values;
    for (const auto& p : cloud.points) values.push_back(p[k]);
    centre[k] = Median(values);
  }
  std::vector<double> distance;
  for (const auto& p : cloud.points)
    distance.push_back((p.cast<double>() - centre).norm());
  std::vector<double> sorted = distance;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() * 8 / 10,
                   sorted.end());
  const double core_radius = sorted[sorted.size() * 8 / 10];
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (distance[i] > core_radius) continue;
    const Eigen::Vector3d d = cloud.points[i].cast<double>() - centre;
    cov += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> pca(cov);
  // Columns by decreasing spread: length, width, height.
  Eigen::Matrix3d axes;
  for (int k = 0; k < 3; ++k) axes.col(k) = pca.eigenvectors().col(2 - k);
  std::vector<Eigen::Vector3d> local(cloud.size());
  std::vector<double> extent;
  for (size_t i = 0; i < cloud.size(); ++i) {
    local[i] = axes.transpose() * (cloud.points[i].cast<double>() - centre);
    extent.push_back(local[i].cwiseAbs().maxCoeff());
  }
  std::nth_element(extent.begin(), extent.begin() + extent.size() * 95 / 100,
                   extent.end());
  const double half = std::max(extent[extent.size() * 95 / 100], 1e-9) * 1.1;
  const double px = (panel / 2.0) / half;
  // Panels: looking along height (top), along width (side), along length
  // (front); u, v are the in-image axes and w the depth.
  const int uvw[3][3] = {{0, 1, 2}, {0, 2, 1}, {1, 2, 0}};
  for (int p = 0; p < 3; ++p) {
    cv::Mat depth(panel, panel, CV_64F, cv::Scalar(-1e300));
    for (size_t i = 0; i < local.size(); ++i) {
      const int u = static_cast<int>(panel / 2.0 + local[i][uvw[p][0]] * px);
      const int v = static_cast<int>(panel / 2.0 - local[i][uvw[p][1]] * px);
      const double w = local[i][uvw[p][2]];
      if (u < 0 || v < 0 || u >= panel || v >= panel) continue;
      if (w <= depth.at<double>(v, u)) continue;
      depth.at<double>(v, u) = w;
      const cv::Vec3b colour =
          cloud.HasColors() ? cv::Vec3b(cloud.colors[i][2], cloud.colors[i][1],
                                        cloud.colors[i][0])
                            : cv::Vec3b(90, 90, 90);
      picture.at<cv::Vec3b>(v, p * panel + u) = colour;
    }
  }
  for (int p = 1; p < 3; ++p)
    cv::line(picture, {p * panel, 0}, {p * panel, panel - 1},
             cv::Scalar(180, 180, 180));
  return picture;
}

// The library's options, matching every second pixel.
DaisyMvsOptions BenchOptions() {
  DaisyMvsOptions options;
  options.stride = 2;
  return options;
}

struct Args {
  fs::path datasets;  // DATASETS: ../shared/datasets
  std::string only;   // "temple" or "dtu"; empty: both
  DaisyMvsOptions options = BenchOptions();
  int runs = 1;  // the time is their median
  double dtu_scale = 0.5;
  fs::path pictures;  // pictures of the clouds from three sides, or none
};

void AddFlags(CLI::App& app, Args* args) {
  app.add_option("DATASETS", args->datasets,
                 "The shared datasets folder (middlebury/templeRing, "
                 "dtu/...); nothing is measured when it is absent")
      ->type_name("DIR")
      ->required();
  app.add_option("--only", args->only, "Match only this set (default: both)")
      ->check(CLI::IsMember({"temple", "dtu"}));
  bench::AddRunsFlag(app, &args->runs,
                     "Runs of the matching per set (at least 1); the time "
                     "is their median");
  app.add_option("--dtu-scale", args->dtu_scale,
                 "DTU's images are scaled by this before matching")
      ->capture_default_str();
  app.add_option("--pictures", args->pictures,
                 "Write a picture of each cloud from three sides into DIR")
      ->type_name("DIR");
  // Those of `ento3d densify`; the temple's sphere radius is 175 mm unless
  // given.
  ento3d::cli::AddOptionFlags(&app, &args->options, "Matching options");
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  CLI::App app{
      "DAISY multi-view stereo on the real calibrated sets of the shared "
      "datasets (Middlebury templeRing, DTU scan24), which have no true "
      "surface: per set the fused points, the share of them inside the "
      "object's box, completeness of the depth maps inside the masks, "
      "cross-view depth agreement, time (median of --runs), peak memory and "
      "a picture of the cloud from three sides.",
      "dense_real_bench"};
  bench::SetUpApp(app);
  AddFlags(app, &args);
  if (const std::optional<int> done = bench::Parse(app, argc, argv))
    return *done;
  const fs::path& datasets = args.datasets;
  const std::string& only = args.only;
  const DaisyMvsOptions& options = args.options;
  const int runs = args.runs;
  const double dtu_scale = args.dtu_scale;
  std::string error;
  if (!options.Check(&error)) {
    std::fprintf(stderr, "dense_real_bench: %s (see --help)\n", error.c_str());
    return ento3d::bench::kExitUsage;
  }
  const fs::path& pictures = args.pictures;
  std::error_code ec;
  if (!fs::is_directory(datasets, ec)) {
    std::printf("dense_real_bench: %s is not there; nothing measured\n",
                datasets.c_str());
    return 0;
  }
  std::printf(
      "dense_real_bench: %u cores; stride %d; DTU scaled by %.2f; minimum "
      "texture %g; shading sigma %g / NCC %g\n"
      "| set | views | size | points | in box | completeness in masks "
      "(pooled / median view) | agreement median (px) | within 1 px | "
      "within 2 px | time (s) | peak (GB) |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|\n",
      std::thread::hardware_concurrency(), options.stride, dtu_scale,
      options.min_texture_std, options.shading_removal_sigma,
      options.ncc_shading_removal_sigma);
  std::vector<std::string> notes;
  try {
    for (const std::string& which :
         {std::string("temple"), std::string("dtu")}) {
      if (!only.empty() && only != which) continue;
      RealSet set = which == "temple" ? LoadTemple(datasets, options)
                                      : LoadDtu(datasets, options, dtu_scale);
      std::vector<double> seconds;
      DaisyMvsResult result;
      for (int r = 0; r < runs; ++r) {
        const auto start = std::chrono::steady_clock::now();
        result = RunDaisyMvs(set.views, set.options);
        seconds.push_back(ento3d::bench::SecondsSince(start));
      }
      double pooled = 0, median_view = 0;
      MaskCompleteness(result.depths, set.score_masks, &pooled, &median_view);
      const Agreement agreement = CrossViewAgreement(set.views, result.depths);
      std::string in_box = "-";
      if (set.has_box) {
        long inside = 0;
        for (const auto& p : result.fused.points) {
          const Eigen::Vector3d x = p.cast<double>();
          inside += (x.array() >= set.box_min.array()).all() &&
                    (x.array() <= set.box_max.array()).all();
        }
        char text[32];
        std::snprintf(text, sizeof(text), "%.3f",
                      result.fused.empty()
                          ? 0.0
                          : static_cast<double>(inside) / result.fused.size());
        in_box = text;
      }
      std::printf(
          "| %s | %d of %zu | %dx%d | %zu | %s | %.3f / %.3f | %.2f | %.3f | "
          "%.3f | %.1f | %.2f |\n",
          set.name.c_str(), result.summary.views_with_depth, set.views.size(),
          set.views[0].gray.cols, set.views[0].gray.rows, result.fused.size(),
          in_box.c_str(), pooled, median_view, agreement.median_px,
          agreement.within_1px, agreement.within_2px, Median(seconds),
          PeakRssMiB() / 1024.0);
      std::fflush(stdout);
      notes.push_back(
          set.name + ": masks for completeness: " + set.mask_source + "; " +
          std::to_string(agreement.checked) +
          " depth pixels checked across views\n" + result.summary.Report());
      if (!pictures.empty()) {
        const fs::path path =
            pictures / (which == "temple" ? "templeRing_three_sides.png"
                                          : "dtu_scan24_three_sides.png");
        WriteImage(path, ThreeSides(result.fused, 600));
        notes.back() += "three sides: " + path.string() + "\n";
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dense_real_bench: %s\n", e.what());
    return 1;
  }
  for (const std::string& note : notes) std::printf("\n%s", note.c_str());
  return 0;
}
