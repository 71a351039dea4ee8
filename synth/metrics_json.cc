// JSON half of metrics_report.h.
#include <nlohmann/json.hpp>

#include "synth/metrics_report.h"
#include "synth/truth_io.h"

namespace ento3d {
namespace {

using nlohmann::json;

json Header(const char* metric, const std::string& source,
            const std::string& truth) {
  return {{"metric", metric},
          {"units", "mm"},
          {"source", source},
          {"truth", truth}};
}

json StatsJson(const ErrorStats& s) {
  return {{"count", s.count},
          {"mean", s.mean},
          {"median", s.median},
          {"rms", s.rms},
          {"max", s.max}};
}

json ScoresJson(const std::vector<ThresholdScores>& scores) {
  json out = json::array();
  for (const ThresholdScores& s : scores) {
    out.push_back({{"tau_mm", s.tau_mm},
                   {"precision", s.precision},
                   {"completeness", s.completeness},
                   {"fscore", s.fscore}});
  }
  return out;
}

json TopologyJson(const MeshShape& m) {
  const MeshTopology& t = m.topology;
  return {{"vertices", t.vertices},
          {"faces", t.faces},
          {"degenerate_faces", t.degenerate_faces},
          {"edges", t.edges},
          {"boundary_edges", t.border_edges},
          {"nonmanifold_edges", t.non_manifold_edges},
          {"nonmanifold_vertices", t.non_manifold_vertices},
          {"inconsistent_edges", t.inconsistent_edges},
          {"components", t.components},
          {"watertight", t.IsWatertight()},
          {"area_mm2", m.area_mm2},
          {"signed_volume_mm3", m.signed_volume_mm3},
          {"volume_valid", t.IsWatertight()}};
}

json MaskScoresJson(const MaskScores& s) {
  json parts = json::object();
  for (const auto& [label, recall] : s.part_recall) {
    parts[PartLabelName(label)] = {{"label", label}, {"recall", recall}};
  }
  return {{"iou", s.iou},
          {"precision", s.precision},
          {"recall", s.recall},
          {"boundary_precision", s.boundary_precision},
          {"boundary_recall", s.boundary_recall},
          {"boundary_f", s.boundary_f},
          {"thin_recall", s.thin_recall},
          {"parts", parts}};
}

std::string Dump(const json& j) { return j.dump(1) + "\n"; }

}  // namespace

std::string CloudMetricsJson(const CloudMetrics& m, const std::string& source,
                             const std::string& truth) {
  json j = Header("cloud", source, truth);
  j["points"] = m.num_points;
  j["surface_samples"] = m.num_surface_samples;
  j["surface_area_mm2"] = m.surface_area_mm2;
  j["samples_per_mm2"] = m.samples_per_mm2;
  j["seconds"] = m.seconds;
  j["parts"] = json::array();
  for (const CloudPartMetrics& part : m.parts) {
    j["parts"].push_back({{"name", part.name},
                          {"labels", part.labels},
                          {"accuracy", StatsJson(part.accuracy)},
                          {"completeness", StatsJson(part.completeness)},
                          {"thresholds", ScoresJson(part.scores)}});
  }
  return Dump(j);
}

std::string MeshMetricsJson(const MeshMetrics& m, const std::string& source,
                            const std::string& truth) {
  json j = Header("mesh", source, truth);
  j["accuracy"] = StatsJson(m.accuracy);
  j["completeness"] = StatsJson(m.completeness);
  j["chamfer_mm"] = m.chamfer_mm;
  j["hausdorff_mm"] = m.hausdorff_mm;
  j["normal_consistency"] = m.normal_consistency;
  j["thresholds"] = ScoresJson(m.scores);
  j["estimate_samples"] = m.estimate_samples;
  j["truth_samples"] = m.truth_samples;
  j["estimate_topology"] = TopologyJson(m.estimate);
  j["truth_topology"] = TopologyJson(m.truth);
  j["seconds"] = m.seconds;
  return Dump(j);
}

std::string PoseMetricsJson(const PoseMetrics& m, const std::string& source,
                            const std::string& truth) {
  json j = Header("poses", source, truth);
  j["truth_images"] = m.num_truth;
  j["estimate_images"] = m.num_estimate;
  j["matched_images"] = m.images.size();
  j["missing"] = m.missing;
  j["extra"] = m.extra;
  j["aligned"] = m.aligned;
  const Sim3& s = m.truth_from_estimate;
  j["truth_from_estimate"] = {
      {"scale", s.scale},
      {"qvec",
       {s.rotation.w(), s.rotation.x(), s.rotation.y(), s.rotation.z()}},
      {"tvec", {s.translation.x(), s.translation.y(), s.translation.z()}}};
  j["rotation_deg"] = StatsJson(m.rotation_deg);
  j["centre_mm"] = StatsJson(m.centre_mm);
  j["reprojection_px"] = StatsJson(m.reprojection_px);
  j["images"] = json::array();
  for (const ImagePoseError& e : m.images) {
    j["images"].push_back({{"name", e.name},
                           {"rotation_deg", e.rotation_deg},
                           {"centre_mm", e.centre_mm},
                           {"reprojection_px", e.reprojection_px},
                           {"reprojected_points", e.reprojected_points}});
  }
  return Dump(j);
}

std::string ImageFolderMetricsJson(const ImageFolderMetrics& m,
                                   const std::string& source,
                                   const std::string& truth) {
  json j = Header("images", source, truth);
  j["masked"] = m.masked;
  j["missing"] = m.missing;
  j["psnr_db"] = StatsJson(m.psnr_db);
  j["ssim"] = StatsJson(m.ssim);
  j["images"] = json::array();
  for (const NamedImageScores& image : m.images) {
    j["images"].push_back({{"name", image.name},
                           {"mse", image.scores.mse},
                           {"psnr_db", image.scores.psnr_db},
                           {"ssim", image.scores.ssim},
                           {"pixels", image.scores.pixels}});
  }
  return Dump(j);
}

std::string MaskFolderMetricsJson(const MaskFolderMetrics& m,
                                  const std::string& source,
                                  const std::string& truth) {
  json j = Header("masks", source, truth);
  j["missing"] = m.missing;
  j["pooled"] = MaskScoresJson(m.pooled);
  j["iou"] = StatsJson(m.iou);
  j["boundary_f"] = StatsJson(m.boundary_f);
  j["masks"] = json::array();
  for (const NamedMaskScores& mask : m.masks) {
    json entry = MaskScoresJson(mask.scores);
    entry["name"] = mask.name;
    j["masks"].push_back(entry);
  }
  return Dump(j);
}

}  // namespace ento3d
