#include "daisy_mvs/daisy_mvs.h"

#include <chrono>
#include <list>
#include <map>
#include <memory>
#include <optional>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/logging.h"
#include "core/ply_io.h"
#include "core/progress.h"
#include "daisy_mvs/colmap_depth_map.h"
#include "daisy_mvs/depth_consistency.h"
#include "daisy_mvs/epipolar_matcher.h"
#include "daisy_mvs/image_preparation.h"
#include "daisy_mvs/photometric_refinement.h"
#include "daisy_mvs/thin_part_depth.h"

namespace ento3d {
namespace {

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since)
      .count();
}

// Dense descriptors of the views in flight, least recently used evicted
// first once over the memory budget.
class DescriptorCache {
 public:
  DescriptorCache(const std::vector<MvsView>& views,
                  const std::vector<cv::Mat>& masks,
                  const DaisyMvsOptions& options, double* seconds)
      : views_(views), masks_(masks), options_(options), seconds_(seconds) {}

  const DenseDaisy& Get(int view, const std::vector<int>& keep) {
    auto it = entries_.find(view);
    if (it == entries_.end()) {
      const auto start = std::chrono::steady_clock::now();
      const cv::Rect roi = cv::boundingRect(masks_[view]);
      const MvsView& v = views_[view];
      auto dense = std::make_unique<DenseDaisy>(
          ComputeDenseDaisy(RemoveShading(options_.fill_background
                                              ? FillBackground(v.gray, v.mask)
                                              : v.gray,
                                          options_.shading_removal_sigma),
                            masks_[view], roi, options_.daisy));
      *seconds_ += Seconds(start);
      bytes_ += dense->MemoryBytes();
      it = entries_.emplace(view, std::move(dense)).first;
      peak_bytes_ = std::max(peak_bytes_, bytes_);
      Evict(keep);
    }
    order_.remove(view);
    order_.push_front(view);
    return *it->second;
  }

  double peak_gb() const { return peak_bytes_ / 1e9; }

 private:
  void Evict(const std::vector<int>& keep) {
    const double budget = options_.descriptor_cache_gb * 1e9;
    const std::vector<int> oldest_first(order_.rbegin(), order_.rend());
    for (int victim : oldest_first) {
      if (bytes_ <= budget) break;
      if (std::find(keep.begin(), keep.end(), victim) != keep.end()) continue;
      bytes_ -= entries_[victim]->MemoryBytes();
      entries_.erase(victim);
      order_.remove(victim);
    }
  }

  const std::vector<MvsView>& views_;
  const std::vector<cv::Mat>& masks_;
  const DaisyMvsOptions& options_;
  double* seconds_;
  std::map<int, std::unique_ptr<DenseDaisy>> entries_;
  std::list<int> order_;  // most recent first
  double bytes_ = 0, peak_bytes_ = 0;
};

std::vector<cv::Mat> DilatedMasks(const std::vector<MvsView>& views,
                                  int radius) {
  std::vector<cv::Mat> masks(views.size());
  const cv::Mat kernel = cv::getStructuringElement(
      cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1));
  for (size_t i = 0; i < views.size(); ++i) {
    const MvsView& v = views[i];
    if (v.mask.empty()) {
      masks[i] = cv::Mat(v.gray.size(), CV_8U, cv::Scalar(255));
    } else if (radius > 0) {
      cv::dilate(v.mask, masks[i], kernel);
    } else {
      masks[i] = v.mask.clone();
    }
  }
  return masks;
}

void CheckViews(const std::vector<MvsView>& views) {
  for (const MvsView& v : views) {
    Require<OptionError>(!v.gray.empty() && v.gray.type() == CV_8UC1, "view ",
                         v.name, ": needs an 8-bit grey image");
    Require<OptionError>(
        v.mask.empty() ||
            (v.mask.type() == CV_8UC1 && v.mask.size() == v.gray.size()),
        "view ", v.name, ": the mask must be 8-bit and the size of the image");
    Require<OptionError>(v.color.empty() || v.color.size() == v.gray.size(),
                         "view ", v.name,
                         ": the colour image must be the size of the grey one");
    Require<OptionError>(
        v.camera.width == v.gray.cols && v.camera.height == v.gray.rows,
        "view ", v.name, ": camera is ", v.camera.width, "x", v.camera.height,
        " but the image is ", v.gray.cols, "x", v.gray.rows);
  }
}

BoundingSphere ChooseSphere(const std::vector<MvsView>& views,
                            const DaisyMvsOptions& options,
                            const std::vector<Eigen::Vector3d>& sparse_points) {
  if (options.bounding_sphere_radius > 0) {
    BoundingSphere sphere;
    sphere.centre = Eigen::Vector3d(options.bounding_sphere_centre[0],
                                    options.bounding_sphere_centre[1],
                                    options.bounding_sphere_centre[2]);
    sphere.radius = options.bounding_sphere_radius;
    return sphere;
  }
  if (sparse_points.size() >= 20)
    return SphereFromPoints(sparse_points, 0.98, 1.25);
  return SphereFromCameras(views, 0.25);
}

// Back-projects the depth maps and keeps points inside the dilated masks of
// all views that see them but `allowed_misses` (the paper's equation 5 with
// a tolerance that spares thin parts).
PointCloud FuseDepths(const std::vector<MvsView>& views,
                      const std::vector<ViewDepth>& depths,
                      const std::vector<cv::Mat>& masks, int allowed_misses,
                      long* removed) {
  std::vector<PointCloud> per_view(views.size());
  long removed_total = 0;
#pragma omp parallel for schedule(dynamic) reduction(+ : removed_total)
  for (int i = 0; i < static_cast<int>(views.size()); ++i) {
    const ViewDepth& vd = depths[i];
    if (vd.depth.empty()) continue;
    const MvsView& view = views[i];
    const Rigid3 world_from_cam = view.cam_from_world.Inverse();
    PointCloud& cloud = per_view[i];
    for (int r = 0; r < vd.depth.rows; ++r) {
      for (int c = 0; c < vd.depth.cols; ++c) {
        const float d = vd.depth.at<float>(r, c);
        if (d <= 0) continue;
        const int x = c * vd.stride, y = r * vd.stride;
        const Eigen::Vector3d in_cam =
            view.camera.RayFromPixel(Eigen::Vector2d(x + 0.5, y + 0.5)) * d;
        const Eigen::Vector3d world = world_from_cam * in_cam;
        int misses = 0;
        for (size_t j = 0; j < views.size() && misses <= allowed_misses; ++j) {
          Eigen::Vector2d xy;
          if (!views[j].camera.Project(views[j].cam_from_world * world, &xy))
            continue;
          const int px = static_cast<int>(std::floor(xy.x())),
                    py = static_cast<int>(std::floor(xy.y()));
          if (px < 0 || py < 0 || px >= masks[j].cols || py >= masks[j].rows)
            continue;
          misses += masks[j].at<uint8_t>(py, px) == 0;
        }
        if (misses > allowed_misses) {
          ++removed_total;
          continue;
        }
        cloud.points.push_back(world.cast<float>());
        const cv::Vec3f n = vd.normal.empty() ? cv::Vec3f(0, 0, 0)
                                              : vd.normal.at<cv::Vec3f>(r, c);
        cloud.normals.push_back(
            (world_from_cam.rotation * Eigen::Vector3d(n[0], n[1], n[2]))
                .cast<float>());
        if (!view.color.empty()) {
          const cv::Vec3b bgr = view.color.at<cv::Vec3b>(y, x);
          cloud.colors.emplace_back(bgr[2], bgr[1], bgr[0]);
        } else {
          const uint8_t g = view.gray.at<uint8_t>(y, x);
          cloud.colors.emplace_back(g, g, g);
        }
      }
    }
  }
  PointCloud fused;
  for (const PointCloud& cloud : per_view) fused.Append(cloud);
  *removed = removed_total;
  return fused;
}

}  // namespace

PointCloud FuseViewDepths(const std::vector<MvsView>& views,
                          const std::vector<ViewDepth>& depths,
                          const DaisyMvsOptions& options,
                          long* removed_by_masks) {
  long removed = 0;
  PointCloud cloud =
      FuseDepths(views, depths, DilatedMasks(views, options.mask_dilation_px),
                 options.allowed_mask_misses, &removed);
  if (removed_by_masks != nullptr) *removed_by_masks = removed;
  return cloud;
}

std::string DaisyMvsSummary::Report() const {
  std::ostringstream out;
  out << "daisy_mvs: " << views_with_depth << "/" << views
      << " views with depth, " << fused_points << " fused points ("
      << removed_by_masks << " removed by the masks)\n"
      << "  pair depths: " << accepted_pair_depths << " of " << matched_pixels
      << " pixels unambiguous; " << consistent_depths << " consistent ("
      << photometrically_refined << " refined by NCC, " << thin_part_depths
      << " moved to a thin part's surface); " << descriptor_comparisons
      << " descriptor comparisons (" << carved_samples
      << " samples outside the hull skipped); " << removed_by_cross_view
      << " removed by cross-view consistency\n"
      << "  DAISY radius: " << daisy_radius << " px; " << matched_views
      << " views matched, " << reused_views << " stored maps reused"
      << (partial ? " (part of the views: not fused)" : "") << "\n"
      << "  depth range: sphere at (" << sphere.centre.transpose()
      << ") radius " << sphere.radius << "\n"
      << "  time: descriptors " << seconds_descriptors << " s, matching "
      << seconds_matching << " s, consistency " << seconds_consistency
      << " s, NCC refinement " << seconds_refinement << " s, fusion "
      << seconds_fusion << " s, total " << seconds_total
      << " s; descriptor memory peak " << peak_descriptor_gb << " GB\n";
  for (const std::string& w : warnings) out << "  warning: " << w << "\n";
  return out.str();
}

DaisyMvsResult RunDaisyMvs(const std::vector<MvsView>& views,
                           const DaisyMvsOptions& options,
                           const std::vector<Eigen::Vector3d>& sparse_points,
                           const DaisyMvsRun& run) {
  std::string error;
  if (!options.Check(&error)) throw OptionError(error);
  CheckViews(views);
  const int num_views = static_cast<int>(views.size());
  const int end_view = run.end_view < 0 ? num_views : run.end_view;
  Require<OptionError>(0 <= run.first_view && run.first_view <= end_view &&
                           end_view <= num_views,
                       "DaisyMvsRun: views [", run.first_view, ", ",
                       run.end_view, ") out of the ", num_views, " views");
  const bool partial = run.first_view > 0 || end_view < num_views;
  Require<OptionError>(!partial || run.store != nullptr,
                       "DaisyMvsRun: a run over part of the views needs a "
                       "store for their depth maps");
  const auto start = std::chrono::steady_clock::now();
  DaisyMvsResult result;
  DaisyMvsSummary& summary = result.summary;
  summary.views = static_cast<int>(views.size());
  summary.sphere = ChooseSphere(views, options, sparse_points);
  result.depths.resize(views.size());
  if (!(summary.sphere.radius > 0)) {
    summary.warnings.push_back(
        "no depth range (empty bounding sphere): nothing matched");
    return result;
  }

  const std::vector<cv::Mat> masks =
      DilatedMasks(views, options.mask_dilation_px);
  std::vector<bool> usable(views.size(), true);
  for (size_t i = 0; i < views.size(); ++i) {
    if (cv::countNonZero(masks[i]) == 0) {
      usable[i] = false;
      summary.warnings.push_back(
          StrCat("view ", views[i].name, ": empty mask, skipped"));
    }
  }
  std::vector<cv::Mat> hull_masks(views.size());
  if (options.search_carving_views > 0) {
    for (size_t i = 0; i < views.size(); ++i) {
      if (!views[i].mask.empty()) hull_masks[i] = HullMask(masks[i]);
    }
  }
  DaisyMvsOptions resolved = options;
  resolved.daisy = options.DaisyForWidth(views.front().gray.cols);
  resolved.shading_removal_sigma =
      options.ShadingSigmaForWidth(views.front().gray.cols);
  summary.daisy_radius = resolved.daisy.radius;
  DescriptorCache cache(views, masks, resolved, &summary.seconds_descriptors);
  // The views as the photometric refinement sees them: shading removed,
  // made when a view is first needed.
  std::vector<MvsView> ncc_views = views;
  std::vector<bool> shading_removed(views.size(), false);
  auto shading_free = [&](int j) -> const MvsView& {
    if (options.ncc_shading_removal_sigma > 0 && !shading_removed[j]) {
      MvsView& v = ncc_views[j];
      v.gray = RemoveShading(FillBackground(v.gray, v.mask),
                             options.ncc_shading_removal_sigma);
      shading_removed[j] = true;
    }
    return ncc_views[j];
  };
  std::vector<std::vector<int>> view_neighbours(views.size());
  Progress progress("densify views", static_cast<long>(views.size()));
  for (int i = 0; i < static_cast<int>(views.size()); ++i) {
    if (!usable[i] || i < run.first_view || i >= end_view) {
      progress.Advance();
      continue;
    }
    std::vector<int> neighbours;
    for (int j :
         SelectNeighbours(views, i, summary.sphere, options.num_neighbours + 2,
                          options.min_triangulation_angle_deg,
                          options.max_triangulation_angle_deg)) {
      if (usable[j] &&
          static_cast<int>(neighbours.size()) < options.num_neighbours)
        neighbours.push_back(j);
    }
    if (static_cast<int>(neighbours.size()) < options.min_consistent_pairs) {
      summary.warnings.push_back(
          StrCat("view ", views[i].name, ": ", neighbours.size(),
                 " usable neighbours, needs ", options.min_consistent_pairs,
                 "; skipped"));
      progress.Advance();
      continue;
    }
    view_neighbours[i] = neighbours;
    // The views whose masks bound the search, about 90 degrees away (a view
    // without a mask bounds nothing).
    std::vector<int> carve_views;
    if (options.search_carving_views > 0) {
      for (int j :
           SelectNeighbours(views, i, summary.sphere,
                            options.search_carving_views, 60.0, 120.0, 90.0)) {
        if (usable[j] && !views[j].mask.empty()) carve_views.push_back(j);
      }
    }
    std::string key;
    if (run.store != nullptr) {
      std::vector<int> involved = neighbours;
      involved.insert(involved.end(), carve_views.begin(), carve_views.end());
      key = ViewDepthKey(views, i, involved, resolved, summary.sphere);
      std::optional<ViewDepth> stored;
      if (!run.fresh) stored = run.store->Load(views[i].name, key);
      if (stored.has_value()) {
        ++summary.reused_views;
        summary.consistent_depths += cv::countNonZero(stored->depth > 0);
        result.depths[i] = std::move(*stored);
        progress.Advance();
        continue;
      }
    }
    ++summary.matched_views;
    SearchCarving carving;
    carving.allowed_misses = options.search_carving_misses;
    for (int j : carve_views) carving.Add(views[j], hull_masks[j]);
    std::vector<int> keep = neighbours;
    keep.push_back(i);
    const DenseDaisy& ref_desc = cache.Get(i, keep);
    const cv::Mat match_mask =
        TexturedPixels(views[i].gray, resolved.daisy.radius,
                       options.min_texture_std, masks[i]);
    std::vector<PairDepth> pairs;
    long view_pixels = 0;
    for (int j : neighbours) {
      const DenseDaisy& nbr_desc = cache.Get(j, keep);
      const auto t = std::chrono::steady_clock::now();
      PairMatchStats stats;
      pairs.push_back(MatchPair(views[i], ref_desc, match_mask, views[j],
                                nbr_desc, summary.sphere, carving, resolved,
                                &stats));
      summary.seconds_matching += Seconds(t);
      summary.matched_pixels += stats.pixels;
      view_pixels += stats.pixels_in_range;
      summary.accepted_pair_depths += stats.accepted;
      summary.descriptor_comparisons += stats.samples;
      summary.carved_samples += stats.carved;
    }
    if (view_pixels == 0) {
      summary.warnings.push_back(
          StrCat("view ", views[i].name,
                 ": empty depth range (no masked ray meets the bounding "
                 "sphere); skipped"));
      progress.Advance();
      continue;
    }
    const auto t = std::chrono::steady_clock::now();
    ViewDepth vd =
        CombinePairDepths(pairs, views[i].camera.MeanFocalLength(), options);
    summary.seconds_consistency += Seconds(t);
    summary.consistent_depths += cv::countNonZero(vd.depth > 0);
    {
      const auto t_ncc = std::chrono::steady_clock::now();
      for (int j : neighbours) shading_free(j);
      std::vector<const MvsView*> neighbour_views;
      for (int j : neighbours) neighbour_views.push_back(&ncc_views[j]);
      // The refinement leaves the thin parts' depths alone, so their tube
      // offsets hold after it.
      const cv::Mat tube_offsets = TubeOffsetsPx(
          views[i], options.thin_part_max_half_width * resolved.daisy.radius,
          vd);
      const PhotometricRefinementStats ncc =
          RefineDepthsPhotometrically(shading_free(i), neighbour_views, options,
                                      ThinPartSamples(tube_offsets), &vd);
      summary.photometrically_refined += ncc.refined;
      summary.thin_part_depths +=
          MoveThinPartDepthsToTheSurface(views[i], tube_offsets, &vd).corrected;
      summary.seconds_refinement += Seconds(t_ncc);
    }
    if (run.store != nullptr) run.store->Save(views[i].name, key, vd);
    result.depths[i] = std::move(vd);
    progress.Advance();
  }
  progress.Finish();
  if (partial) {
    // The last run filters and fuses all views' stored maps.
    summary.partial = true;
    summary.peak_descriptor_gb = cache.peak_gb();
    summary.seconds_total = Seconds(start);
    return result;
  }
  {
    const auto t = std::chrono::steady_clock::now();
    // More views than matched each one can confirm and average its depths.
    if (options.cross_view_neighbours > 0) {
      for (int i = 0; i < static_cast<int>(views.size()); ++i) {
        if (view_neighbours[i].empty()) continue;
        view_neighbours[i].clear();
        for (int j : SelectNeighbours(views, i, summary.sphere,
                                      options.cross_view_neighbours,
                                      options.min_triangulation_angle_deg,
                                      options.cross_view_max_angle_deg))
          if (usable[j]) view_neighbours[i].push_back(j);
      }
    }
    const CrossViewConsistencyStats stats = FilterByCrossViewConsistency(
        views, view_neighbours, options, &result.depths);
    summary.removed_by_cross_view = stats.removed;
    for (size_t i = 0; i < views.size(); ++i) {
      ViewDepth& vd = result.depths[i];
      if (vd.depth.empty()) continue;
      ComputeDepthNormals(views[i].camera, &vd);
      const long kept = cv::countNonZero(vd.depth > 0);
      summary.views_with_depth += kept > 0;
    }
    summary.seconds_consistency += Seconds(t);
  }
  const auto t = std::chrono::steady_clock::now();
  result.fused =
      FuseDepths(views, result.depths, masks, options.allowed_mask_misses,
                 &summary.removed_by_masks);
  summary.fused_points = static_cast<long>(result.fused.size());
  summary.seconds_fusion = Seconds(t);
  summary.peak_descriptor_gb = cache.peak_gb();
  summary.seconds_total = Seconds(start);
  return result;
}

void WriteDaisyMvsResult(const DaisyMvsResult& result,
                         const std::vector<MvsView>& views,
                         const std::filesystem::path& dense_dir) {
  std::string fusion_cfg;
  for (size_t i = 0; i < views.size(); ++i) {
    const ViewDepth& vd = result.depths[i];
    if (vd.depth.empty()) continue;
    const std::string& name = views[i].name;
    const std::string colmap_name = views[i].ImageName() + ".geometric.bin";
    const std::filesystem::path stereo = dense_dir / "stereo";
    WriteColmapMap(stereo / "depth_maps" / colmap_name, vd.depth);
    WriteColmapMap(stereo / "confidence_maps" / colmap_name, vd.confidence);
    WriteColmapMap(stereo / "normal_maps" / colmap_name,
                   vd.normal.empty()
                       ? cv::Mat(vd.depth.size(), CV_32FC3, cv::Scalar(0, 0, 0))
                       : vd.normal);
    fusion_cfg += views[i].ImageName() + "\n";
    WriteFloatMap(dense_dir / "depth" / (name + ".pfm"), vd.depth);
    WriteFloatMap(dense_dir / "confidence" / (name + ".pfm"), vd.confidence);
    if (!vd.normal.empty())
      WriteFloatMap(dense_dir / "normal" / (name + ".pfm"), vd.normal);
    // A colour-mapped preview for people: near = warm, far = cool.
    double lo = 0, hi = 0;
    cv::minMaxLoc(vd.depth, &lo, &hi, nullptr, nullptr, vd.depth > 0);
    cv::Mat scaled;
    vd.depth.convertTo(scaled, CV_8U, hi > lo ? -255.0 / (hi - lo) : 0,
                       hi > lo ? 255.0 * hi / (hi - lo) : 0);
    cv::Mat preview;
    cv::applyColorMap(scaled, preview, cv::COLORMAP_TURBO);
    preview.setTo(cv::Scalar(0, 0, 0), vd.depth <= 0);
    WriteImage(dense_dir / "depth_preview" / (name + ".png"), preview);
  }
  WriteFileAtomically(dense_dir / "stereo" / "fusion.cfg", fusion_cfg);
  WritePlyPointCloud(dense_dir / "fused.ply", result.fused);
}

}  // namespace ento3d
