// ColmapRefineSummary's report for a person and its JSON file.
#include <algorithm>
#include <cstdio>
#include <sstream>

#include <nlohmann/json.hpp>

#include "colmap_bridge/colmap_refinement.h"

namespace ento3d {
namespace {

// JSON has no NaN or infinity: write null instead of an invalid file.
nlohmann::json Number(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json();
}

}  // namespace

std::string ColmapRefineSummary::Report() const {
  std::ostringstream out;
  out.precision(4);
  double max_rotation = 0, max_centre = 0, mean_rotation = 0, mean_centre = 0;
  for (const ViewPoseChange& c : changes) {
    max_rotation = std::max(max_rotation, c.rotation_deg);
    max_centre = std::max(max_centre, c.centre_mm);
    mean_rotation += c.rotation_deg / changes.size();
    mean_centre += c.centre_mm / changes.size();
  }
  out << "refine (" << refiner << "): " << num_images << " images, "
      << verified_pairs << " of " << listed_pairs
      << " listed pairs verified (median " << median_view_inliers
      << " inliers per view)\n"
      << "  points: " << first_round_points << " triangulated from the priors, "
      << final_points << " in the final model (" << final_observations
      << " observations)\n"
      << "  mean reprojection error: " << reprojection_before_px
      << " px from the priors -> " << reprojection_after_px << " px\n"
      << "  change against the priors: rotation mean " << mean_rotation
      << " deg (max " << max_rotation << "), centre mean " << mean_centre
      << " mm (max " << max_centre << ")\n"
      << "  aligned onto the prior centres: scale " << alignment_scale
      << ", rms " << alignment_rms_mm << " mm\n";
  auto list = [&](const char* what, const std::vector<std::string>& names) {
    if (names.empty()) return;
    out << "  " << what << " (" << names.size() << "):";
    for (const std::string& n : names) out << " " << n;
    out << "\n";
  };
  if (!stopped_early.empty())
    out << "  stopped early: " << stopped_early << "\n";
  list("views with few matches", weak_views);
  list("views without points (kept at the prior)", unobserved_views);
  list("suspicious views, moved far from the prior", suspicious_views);
  return out.str();
}

std::string ColmapRefineSummary::ToJson() const {
  nlohmann::json j;
  j["refiner"] = refiner;
  j["project"] = project.string();
  j["output"] = output.string();
  j["num_images"] = num_images;
  j["listed_pairs"] = listed_pairs;
  j["verified_pairs"] = verified_pairs;
  j["median_view_inliers"] = median_view_inliers;
  j["weak_views"] = weak_views;
  j["first_round_points"] = first_round_points;
  j["final_points"] = final_points;
  j["final_observations"] = final_observations;
  j["reprojection_before_px"] = Number(reprojection_before_px);
  j["reprojection_after_px"] = Number(reprojection_after_px);
  j["alignment_scale"] = Number(alignment_scale);
  j["alignment_rms_mm"] = Number(alignment_rms_mm);
  j["suspicious_views"] = suspicious_views;
  j["unobserved_views"] = unobserved_views;
  j["adjuster_reports"] = adjuster_reports;
  j["stopped_early"] = stopped_early;
  j["seconds"] = Number(seconds);
  nlohmann::json views = nlohmann::json::array();
  for (const ViewPoseChange& c : changes) {
    views.push_back({{"name", c.name},
                     {"rotation_deg", Number(c.rotation_deg)},
                     {"centre_mm", Number(c.centre_mm)},
                     {"observations", c.observations},
                     {"suspicious", c.suspicious}});
  }
  j["views"] = views;
  nlohmann::json steps_json = nlohmann::json::array();
  for (const ColmapRunSummary& s : steps) {
    steps_json.push_back({{"step", s.step},
                          {"exit_code", s.exit_code},
                          {"seconds", Number(s.seconds)},
                          {"log", s.log_path.string()}});
  }
  j["colmap_steps"] = steps_json;
  return j.dump(2) + "\n";
}

}  // namespace ento3d
