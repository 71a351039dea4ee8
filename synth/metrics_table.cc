// Table half of metrics_report.h.
#include <cmath>
#include <cstdarg>
#include <cstdio>

#include "synth/metrics_report.h"

namespace ento3d {
namespace {

// printf into a std::string.
std::string Format(const char* format, ...) {
  va_list args;
  va_start(args, format);
  char buffer[512];
  std::vsnprintf(buffer, sizeof(buffer), format, args);
  va_end(args);
  return buffer;
}

// A space, then the number in a 10-wide column ("-" when undefined).
std::string Cell(double value, const char* format = "%10.4f") {
  if (std::isnan(value)) return Format(" %10s", "-");
  if (std::isinf(value)) return Format(" %10s", value > 0 ? "inf" : "-inf");
  return " " + Format(format, value);
}

std::string StatsRow(const char* name, const ErrorStats& s) {
  return Format("%-22s %8zu", name, s.count) + Cell(s.mean) + Cell(s.median) +
         Cell(s.rms) + Cell(s.max) + "\n";
}

std::string StatsHeader(const char* first) {
  return Format("%-22s %8s %10s %10s %10s %10s\n", first, "count", "mean",
                "median", "rms", "max");
}

std::string TopologyRow(const char* name, const MeshShape& m) {
  const MeshTopology& t = m.topology;
  const bool closed = t.IsWatertight();
  return Format("%-9s %9zu %9zu %6zu %6zu %6zu %5zu %4s %12.4f ", name,
                t.vertices, t.faces, t.border_edges, t.non_manifold_edges,
                t.inconsistent_edges, t.components, closed ? "yes" : "no",
                m.area_mm2) +
         (closed ? Format("%12.4f", m.signed_volume_mm3)
                 : Format("%12s", "(open)")) +
         "\n";
}

}  // namespace

std::string CloudMetricsTable(const CloudMetrics& m) {
  std::string out = Format(
      "cloud: %zu points; truth: %.4f mm^2, %zu surface samples (%.1f / "
      "mm^2); %.2f s\n",
      m.num_points, m.surface_area_mm2, m.num_surface_samples,
      m.samples_per_mm2, m.seconds);
  out += Format("%-10s %8s %10s %10s %10s %10s %8s %10s %10s %10s\n", "part",
                "points", "acc_mean", "acc_med", "comp_mean", "comp_med",
                "tau_mm", "precision", "complete", "F");
  for (const CloudPartMetrics& part : m.parts) {
    for (size_t k = 0; k < part.scores.size(); ++k) {
      const ThresholdScores& s = part.scores[k];
      if (k == 0) {
        out += Format("%-10s %8zu", part.name.c_str(), part.accuracy.count) +
               Cell(part.accuracy.mean) + Cell(part.accuracy.median) +
               Cell(part.completeness.mean) + Cell(part.completeness.median);
      } else {
        out += Format("%-10s %8s %10s %10s %10s %10s", "", "", "", "", "", "");
      }
      out += Format(" %8.4f", s.tau_mm) + Cell(s.precision) +
             Cell(s.completeness) + Cell(s.fscore) + "\n";
    }
  }
  return out;
}

std::string MeshMetricsTable(const MeshMetrics& m) {
  std::string out = StatsHeader("distance (mm)");
  out += StatsRow("mesh -> truth", m.accuracy);
  out += StatsRow("truth -> mesh", m.completeness);
  out += "chamfer " + Cell(m.chamfer_mm) + " mm   hausdorff " +
         Cell(m.hausdorff_mm) + " mm   normal consistency " +
         Cell(m.normal_consistency) + "\n";
  for (const ThresholdScores& s : m.scores) {
    out += Format("tau %8.4f mm: precision", s.tau_mm) + Cell(s.precision) +
           "  completeness" + Cell(s.completeness) + "  F" + Cell(s.fscore) +
           "\n";
  }
  out += Format("%-9s %9s %9s %6s %6s %6s %5s %4s %12s %12s\n", "mesh",
                "vertices", "faces", "bound", "nonman", "flip", "comp", "wt",
                "area_mm2", "volume_mm3");
  out += TopologyRow("estimate", m.estimate);
  out += TopologyRow("truth", m.truth);
  return out;
}

std::string PoseMetricsTable(const PoseMetrics& m, bool per_image) {
  std::string out =
      Format("poses: %zu matched of %zu true images (%zu missing, %zu extra)",
             m.images.size(), m.num_truth, m.missing.size(), m.extra.size());
  if (m.aligned) {
    out += Format("; Sim3 aligned, scale %.6f", m.truth_from_estimate.scale);
  }
  out += "\n";
  if (per_image) {
    out += Format("%-30s %12s %12s %12s\n", "image", "rot_deg", "centre_mm",
                  "reproj_px");
    for (const ImagePoseError& e : m.images) {
      out += Format("%-30s", e.name.c_str()) + " " +
             Cell(e.rotation_deg, "%11.5f") + " " +
             Cell(e.centre_mm, "%11.5f") + " " +
             Cell(e.reprojection_px, "%11.4f") + "\n";
    }
  }
  out += StatsHeader("error");
  out += StatsRow("rotation (deg)", m.rotation_deg);
  out += StatsRow("centre (mm)", m.centre_mm);
  out += StatsRow("reprojection (px)", m.reprojection_px);
  return out;
}

std::string ImageFolderMetricsTable(const ImageFolderMetrics& m,
                                    bool per_image) {
  std::string out =
      Format("images: %zu scored, %zu missing%s\n", m.images.size(),
             m.missing.size(), m.masked ? ", inside the true masks" : "");
  if (per_image) {
    out += Format("%-30s %10s %10s %10s\n", "image", "psnr_db", "ssim", "mse");
    for (const NamedImageScores& image : m.images) {
      out += Format("%-30s", image.name.c_str()) + Cell(image.scores.psnr_db) +
             Cell(image.scores.ssim) + Cell(image.scores.mse) + "\n";
    }
  }
  out += StatsHeader("score");
  out += StatsRow("PSNR (dB)", m.psnr_db);
  out += StatsRow("SSIM", m.ssim);
  return out;
}

std::string MaskFolderMetricsTable(const MaskFolderMetrics& m, bool per_image) {
  std::string out = Format("masks: %zu scored, %zu missing\n", m.masks.size(),
                           m.missing.size());
  const auto row = [](const std::string& name, const MaskScores& s) {
    return Format("%-30s", name.c_str()) + Cell(s.iou) + Cell(s.precision) +
           Cell(s.recall) + Cell(s.boundary_f) + Cell(s.thin_recall) + "\n";
  };
  out += Format("%-30s %10s %10s %10s %10s %10s\n", "mask", "iou", "precision",
                "recall", "boundary_f", "thin_rec");
  if (per_image) {
    for (const NamedMaskScores& mask : m.masks)
      out += row(mask.name, mask.scores);
  }
  out += row("pooled", m.pooled);
  out += Format("%-30s %10s\n", "part recall (pooled)", "recall");
  for (const auto& [label, recall] : m.pooled.part_recall) {
    out += Format("%-30s", PartLabelName(label).c_str()) + Cell(recall) + "\n";
  }
  out += StatsHeader("per mask");
  out += StatsRow("IoU", m.iou);
  out += StatsRow("boundary F", m.boundary_f);
  return out;
}

}  // namespace ento3d
