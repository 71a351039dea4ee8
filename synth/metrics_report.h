// The metrics as JSON (for benchmarks and checks; NaN and infinity are
// written as null) and as a table a person can read on stdout.
#pragma once

#include <string>

#include "synth/cloud_metrics.h"
#include "synth/folder_metrics.h"
#include "synth/mesh_metrics.h"
#include "synth/pose_metrics.h"

namespace ento3d {

// JSON documents, with "metric": "cloud" | "mesh" | "poses" | "images" |
// "masks" and "units": "mm"; `source` and `truth` name the inputs.
std::string CloudMetricsJson(const CloudMetrics& metrics,
                             const std::string& source,
                             const std::string& truth);
std::string MeshMetricsJson(const MeshMetrics& metrics,
                            const std::string& source,
                            const std::string& truth);
std::string PoseMetricsJson(const PoseMetrics& metrics,
                            const std::string& source,
                            const std::string& truth);
std::string ImageFolderMetricsJson(const ImageFolderMetrics& metrics,
                                   const std::string& source,
                                   const std::string& truth);
std::string MaskFolderMetricsJson(const MaskFolderMetrics& metrics,
                                  const std::string& source,
                                  const std::string& truth);

// Tables, several lines each, ending in a newline.
std::string CloudMetricsTable(const CloudMetrics& metrics);
std::string MeshMetricsTable(const MeshMetrics& metrics);
std::string PoseMetricsTable(const PoseMetrics& metrics, bool per_image);
std::string ImageFolderMetricsTable(const ImageFolderMetrics& metrics,
                                    bool per_image);
std::string MaskFolderMetricsTable(const MaskFolderMetrics& metrics,
                                   bool per_image);

}  // namespace ento3d
