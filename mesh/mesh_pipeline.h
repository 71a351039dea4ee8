// `ento3d mesh` as a library call: clean-up, surface, repair, decimation,
// colour, and the exports (PLY, OBJ + MTL, STL, web GLB under a size
// budget) with a sidecar JSON of units, scale source and provenance.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/mesh_topology.h"
#include "core/option_set.h"
#include "core/reconstruction.h"
#include "mesh/cloud_cleanup.h"
#include "mesh/mesh_repair.h"
#include "mesh/mesh_simplify.h"
#include "mesh/mesh_smoothing.h"
#include "mesh/surface.h"
#include "mesh/vertex_colour.h"

namespace ento3d {

struct MeshPipelineOptions {
  CloudCleanupOptions cleanup;
  // Skip clean-up (the cloud is already clean and oriented).
  bool skip_cleanup = false;
  SurfaceOptions surface;
  MeshRepairOptions repair;
  // Taubin smoothing of the repaired mesh.
  MeshSmoothingOptions smoothing;
  // Decimation of the full-resolution mesh (0 faces and 0 error: none).
  MeshSimplifyOptions simplify;
  VertexColourOptions colour;
  // Size budget of mesh.glb in bytes; the web mesh is decimated to fit.
  size_t web_budget_bytes = 10u * 1000u * 1000u;
  // What fixes the scale, for the sidecar ("rig model (mm)" for rig
  // folders, "synthetic truth (mm)", ...).
  std::string scale_source = "reconstruction world frame (mm)";
  // Write mesh.obj, mesh.stl and mesh.glb besides mesh.ply.
  bool write_obj = true;
  bool write_stl = true;
  bool write_glb = true;

  bool Check(std::string* error) const;
};

// Its fields, declared once (core/option_set.h): the flags of `ento3d mesh`,
// its rig.yaml keys and its ranges (the nested structs' included).
void DescribeOptions(OptionSet<MeshPipelineOptions>* set);

struct MeshPipelineSummary {
  CloudCleanupSummary cleanup;
  SurfaceSummary surface;
  MeshRepairSummary repair;
  MeshSmoothingSummary smoothing;
  MeshSimplifySummary simplify;
  VertexColourSummary colour;
  MeshSimplifySummary web_simplify;
  MeshTopology topology;
  size_t web_faces = 0;
  size_t web_bytes = 0;
  std::vector<std::filesystem::path> written;
  double seconds = 0.0;
  // One line per step (logged on stderr as each step ends).
  std::string StepsReport() const;
  // The result: topology, files written, total time (what `ento3d mesh`
  // prints on stdout, so that it is not a second copy of the log).
  std::string ResultReport() const;
  std::string Report() const { return StepsReport() + ResultReport(); }
};

// What the pipeline reads besides the cloud (all optional).
struct MeshInputs {
  std::string cloud_source;  // path of the cloud, for messages
  const Reconstruction* reconstruction = nullptr;  // cameras for colour
  std::map<image_t, cv::Mat> images;               // views for colour (BGR)
  std::vector<std::string> input_files;            // recorded in the sidecar
};

// Meshes `cloud` and writes mesh.ply, mesh.obj/.mtl, mesh.stl, mesh.glb and
// mesh.json into `out_dir` (created). Returns the full-resolution mesh.
TriangleMesh RunMeshPipeline(const PointCloud& cloud, const MeshInputs& inputs,
                             const MeshPipelineOptions& options,
                             const std::filesystem::path& out_dir,
                             MeshPipelineSummary* summary);

// Face count whose GLB fits `budget_bytes` for a mesh like `mesh`.
size_t WebFaceBudget(const TriangleMesh& mesh, size_t budget_bytes);

// The web version of `mesh`: decimated (with its colours, which follow the
// nearest full-resolution vertex) until its GLB fits `budget_bytes`, trying
// again with fewer faces where decimation changed the vertex/face ratio;
// `mesh` itself when it fits. The caller checks the size: a mesh that
// cannot be decimated far enough comes back over the budget.
TriangleMesh WebMesh(const TriangleMesh& mesh, size_t budget_bytes,
                     MeshSimplifySummary* summary);

}  // namespace ento3d
