#include "mesh/mesh_pipeline.h"

#include <algorithm>
#include <chrono>
#include <iostream>
#include <numeric>
#include <tuple>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/logging.h"
#include "core/ply_io.h"
#include "core/progress.h"
#include "core/version.h"
#include "mesh/glb_io.h"
#include "mesh/mesh_export.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace ento3d {
namespace {

// Puts the faces in a canonical order: each face starts at its smallest
// vertex index (orientation kept) and the faces are sorted. CGAL's advancing
// front breaks ties by memory address, so the same cloud can come out with
// the same faces in another order; sorting makes the repair's input and the
// written files depend on the cloud alone (a resumed run then writes the
// same bytes as an uninterrupted one).
void SortFaces(TriangleMesh* mesh) {
  for (Eigen::Vector3i& f : mesh->faces) {
    int first = 0;
    for (int k = 1; k < 3; ++k)
      if (f[k] < f[first]) first = k;
    f = Eigen::Vector3i(f[first], f[(first + 1) % 3], f[(first + 2) % 3]);
  }
  std::vector<size_t> order(mesh->faces.size());
  std::iota(order.begin(), order.end(), size_t{0});
  auto key = [&](size_t i) {
    const Eigen::Vector3i& f = mesh->faces[i];
    return std::make_tuple(f[0], f[1], f[2]);
  };
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return key(a) < key(b); });
  std::vector<Eigen::Vector3i> faces;
  std::vector<int32_t> labels;
  faces.reserve(order.size());
  for (size_t i : order) {
    faces.push_back(mesh->faces[i]);
    if (!mesh->face_labels.empty()) labels.push_back(mesh->face_labels[i]);
  }
  mesh->faces = std::move(faces);
  if (!mesh->face_labels.empty()) mesh->face_labels = std::move(labels);
}

double Since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
      .count();
}

PointCloud MeshAsCloud(const TriangleMesh& mesh) {
  PointCloud cloud;
  cloud.points = mesh.vertices;
  cloud.colors = mesh.colors;
  return cloud;
}

}  // namespace

TriangleMesh WebMesh(const TriangleMesh& mesh, size_t budget_bytes,
                     MeshSimplifySummary* summary) {
  size_t target = WebFaceBudget(mesh, budget_bytes);
  if (target >= mesh.faces.size()) return mesh;
  const bool colors = mesh.colors.size() == mesh.vertices.size();
  TriangleMesh web;
  // The face budget assumes decimation keeps the vertex/face ratio. Where
  // it does not (components it cannot collapse, two-sided sheets) the GLB
  // overshoots: decimate again to a target scaled down by the overshoot.
  for (int attempt = 0; attempt < 4; ++attempt) {
    MeshSimplifyOptions options;
    options.target_faces = std::max<size_t>(target, 1);
    web = SimplifyMesh(mesh, options, summary, "the web mesh");
    const size_t bytes =
        GlbSizeBytes(web.vertices.size(), web.faces.size(), true, colors);
    if (bytes <= budget_bytes) break;
    const double fixed = double(GlbSizeBytes(0, 0, true, colors));
    target = static_cast<size_t>(0.97 * double(web.faces.size()) *
                                 (double(budget_bytes) - fixed) /
                                 (double(bytes) - fixed));
  }
  web.normals = ComputeVertexNormals(web);
  if (colors) {
    VertexColourSummary ignored;
    ColourFromCloud(MeshAsCloud(mesh), &web, &ignored);
  }
  return web;
}

namespace {

json SummaryJson(const MeshPipelineSummary& s) {
  return {{"cleanup",
           {{"input_points", s.cleanup.input_points},
            {"removed_invalid", s.cleanup.removed_invalid},
            {"after_voxel", s.cleanup.after_voxel},
            {"removed_statistical", s.cleanup.removed_statistical},
            {"removed_radius", s.cleanup.removed_radius},
            {"output_points", s.cleanup.output_points},
            {"normals_estimated", s.cleanup.normals_estimated},
            {"orientation", s.cleanup.orientation},
            {"seconds", s.cleanup.seconds}}},
          {"surface",
           {{"method", s.surface.method},
            {"spacing_mm", s.surface.spacing_mm},
            {"faces_before_trim", s.surface.faces_before_trim},
            {"faces_trimmed", s.surface.faces_trimmed},
            {"faces", s.surface.faces},
            {"seconds", s.surface.seconds}}},
          {"repair",
           {{"components_removed", s.repair.components_removed},
            {"holes_filled", s.repair.holes_filled},
            {"holes_left", s.repair.holes_left},
            {"self_intersections_found", s.repair.self_intersections_found},
            {"self_intersections_left", s.repair.self_intersections_left},
            {"faces", s.repair.output_faces},
            {"seconds", s.repair.seconds}}},
          {"smoothing",
           {{"iterations", s.smoothing.iterations},
            {"area_before_mm2", s.smoothing.area_before_mm2},
            {"area_after_mm2", s.smoothing.area_after_mm2},
            {"seconds", s.smoothing.seconds}}},
          {"simplify",
           {{"input_faces", s.simplify.input_faces},
            {"output_faces", s.simplify.output_faces},
            {"seconds", s.simplify.seconds}}},
          {"colour",
           {{"source", s.colour.source},
            {"views", s.colour.views_used},
            {"uncoloured_vertices", s.colour.uncoloured_vertices},
            {"seconds", s.colour.seconds}}},
          {"web", {{"faces", s.web_faces}, {"bytes", s.web_bytes}}}};
}

json OptionsJson(const MeshPipelineOptions& o) {
  return {{"cleanup",
           {{"skip", o.skip_cleanup},
            {"voxel_size_mm", o.cleanup.voxel_size_mm},
            {"statistical_k", o.cleanup.statistical_k},
            {"statistical_std_ratio", o.cleanup.statistical_std_ratio},
            {"statistical_local_ratio", o.cleanup.statistical_local_ratio},
            {"smooth_k", o.cleanup.smooth_k},
            {"smooth_robust_rounds", o.cleanup.smooth_robust_rounds},
            {"smooth_spatial_sigma", o.cleanup.smooth_spatial_sigma},
            {"radius_mm", o.cleanup.radius_mm},
            {"radius_min_neighbours", o.cleanup.radius_min_neighbours},
            {"normal_k", o.cleanup.normal_k},
            {"recompute_normals", o.cleanup.recompute_normals}}},
          {"surface",
           {{"method", SurfaceMethodName(o.surface.method)},
            {"poisson_angle_deg", o.surface.poisson_angle_deg},
            {"poisson_radius", o.surface.poisson_radius},
            {"poisson_distance", o.surface.poisson_distance},
            {"trim_factor", o.surface.trim_factor},
            {"af_radius_ratio_bound", o.surface.af_radius_ratio_bound},
            {"af_beta", o.surface.af_beta},
            {"af_max_edge_factor", o.surface.af_max_edge_factor},
            {"af_stop_after_small_components",
             o.surface.af_stop_after_small_components},
            {"af_small_component_fraction",
             o.surface.af_small_component_fraction}}},
          {"repair",
           {{"min_component_fraction", o.repair.min_component_fraction},
            {"max_hole_edges", o.repair.max_hole_edges},
            {"close_max_hole_fraction", o.repair.close_max_hole_fraction},
            {"remove_self_intersections", o.repair.remove_self_intersections}}},
          {"smoothing",
           {{"iterations", o.smoothing.iterations},
            {"lambda", o.smoothing.lambda},
            {"mu", o.smoothing.mu}}},
          {"simplify",
           {{"target_faces", o.simplify.target_faces},
            {"max_error_mm", o.simplify.max_error_mm}}},
          {"colour",
           {{"max_views", o.colour.max_views},
            {"max_angle_deg", o.colour.max_angle_deg},
            {"depth_tolerance", o.colour.depth_tolerance}}},
          {"web_budget_bytes", o.web_budget_bytes}};
}

}  // namespace

void DescribeOptions(OptionSet<MeshPipelineOptions>* set) {
  using O = MeshPipelineOptions;
  // The steps' fields keep the flag names `ento3d mesh` always had, so they
  // come in without a prefix; the colour's get "colour-".
  set->Include("", &O::cleanup);
  set->Add("no-clean", &O::skip_cleanup,
           "Skip the clean-up (the cloud is clean and has oriented normals)");
  set->Include("", &O::surface);
  set->Include("", &O::repair);
  set->Include("", &O::smoothing);
  set->Include("", &O::simplify);
  set->Include("colour", &O::colour);
  set->Add("web-budget-bytes", &O::web_budget_bytes,
           "Size budget of mesh.glb, bytes (the web mesh is decimated to fit)")
      .AtLeast(4096);
  set->Add("write-obj", &O::write_obj, "Write mesh.obj and mesh.mtl");
  set->Add("write-stl", &O::write_stl, "Write mesh.stl");
  set->Add("write-glb", &O::write_glb, "Write mesh.glb (the web mesh)");
}

bool MeshPipelineOptions::Check(std::string* error) const {
  // The declared ranges, the steps' included; then what relates their fields.
  if (!CheckDeclaredRanges(*this, error)) return false;
  return cleanup.Check(error) && surface.Check(error) && repair.Check(error) &&
         smoothing.Check(error) && simplify.Check(error) && colour.Check(error);
}

size_t WebFaceBudget(const TriangleMesh& mesh, size_t budget_bytes) {
  if (mesh.faces.empty()) return 0;
  const bool colors = mesh.colors.size() == mesh.vertices.size();
  if (GlbSizeBytes(mesh.vertices.size(), mesh.faces.size(), true, colors) <=
      budget_bytes)
    return mesh.faces.size();
  // Decimation keeps the vertex/face ratio roughly; solve for the faces.
  const double ratio = double(mesh.vertices.size()) / double(mesh.faces.size());
  const double per_face = 12.0 + ratio * (24.0 + (colors ? 4.0 : 0.0));
  const double fixed = double(GlbSizeBytes(0, 0, true, colors));
  // 3% headroom: collapses do not keep the ratio exactly.
  return static_cast<size_t>(0.97 * (double(budget_bytes) - fixed) / per_face);
}

std::string MeshPipelineSummary::StepsReport() const {
  std::string out;
  if (cleanup.input_points > 0) out += cleanup.Report() + "\n";
  out += surface.Report() + "\n" + repair.Report() + "\n";
  out += smoothing.Report() + "\n";
  if (simplify.collapsed_edges > 0) out += simplify.Report() + "\n";
  out += colour.Report() + "\n";
  return out;
}

std::string MeshPipelineSummary::ResultReport() const {
  std::string out =
      StrCat("result: ", topology.Report(), "; ",
             topology.IsWatertight() ? "watertight" : "open", "\n");
  if (web_faces > 0)
    out += StrCat("web: ", web_faces, " faces, ", web_bytes, " bytes\n");
  for (const fs::path& p : written) out += "wrote " + p.string() + "\n";
  out += StrCat("total ", FormatDuration(seconds), "\n");
  return out;
}

TriangleMesh RunMeshPipeline(const PointCloud& cloud, const MeshInputs& inputs,
                             const MeshPipelineOptions& options,
                             const fs::path& out_dir,
                             MeshPipelineSummary* summary) {
  const auto start = std::chrono::steady_clock::now();
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  const std::string source =
      inputs.cloud_source.empty() ? "the point cloud" : inputs.cloud_source;
  MeshPipelineSummary s;
  std::vector<Eigen::Vector3d> centres;
  if (inputs.reconstruction) {
    for (const auto& [id, image] : inputs.reconstruction->images())
      centres.push_back(image.ProjectionCentre());
  }
  PointCloud clean;
  if (options.skip_cleanup) {
    clean = cloud;
  } else {
    clean = CleanCloud(cloud, options.cleanup, centres, &s.cleanup, source);
    LogInfo(s.cleanup.Report());
  }
  TriangleMesh mesh =
      ReconstructSurface(clean, options.surface, &s.surface, source);
  LogInfo(s.surface.Report());
  SortFaces(&mesh);
  mesh = RepairMesh(mesh, options.repair, &s.repair, source + " (surface)");
  LogInfo(s.repair.Report());
  SmoothMesh(options.smoothing, &mesh, &s.smoothing);
  LogInfo(s.smoothing.Report());
  mesh =
      SimplifyMesh(mesh, options.simplify, &s.simplify, source + " (surface)");
  if (s.simplify.collapsed_edges > 0) LogInfo(s.simplify.Report());
  mesh.normals = ComputeVertexNormals(mesh);
  if (inputs.reconstruction && !inputs.images.empty()) {
    ColourFromViews(*inputs.reconstruction, inputs.images, options.colour,
                    &mesh, &s.colour);
  } else if (clean.HasColors()) {
    ColourFromCloud(clean, &mesh, &s.colour);
  } else {
    s.colour.source = "none";
  }
  LogInfo(s.colour.Report());
  SortFaces(&mesh);
  s.topology = AnalyzeTopology(mesh);

  fs::create_directories(out_dir);
  const fs::path ply = out_dir / "mesh.ply";
  WritePlyMesh(ply, mesh);
  s.written.push_back(ply);
  if (options.write_obj) {
    WriteObjMesh(out_dir / "mesh.obj", mesh);
    s.written.push_back(out_dir / "mesh.obj");
    s.written.push_back(out_dir / "mesh.mtl");
  }
  if (options.write_stl) {
    WriteStlMesh(out_dir / "mesh.stl", mesh);
    s.written.push_back(out_dir / "mesh.stl");
  }
  if (options.write_glb) {
    const TriangleMesh web =
        WebMesh(mesh, options.web_budget_bytes, &s.web_simplify);
    const fs::path glb = out_dir / "mesh.glb";
    WriteGlb(glb, web, StrCat("ento3d ", ENTO3D_VERSION));
    s.web_faces = web.faces.size();
    s.web_bytes = fs::file_size(glb);
    if (s.web_bytes > options.web_budget_bytes)
      std::cerr << "warning: " << glb.string() << " is " << s.web_bytes
                << " bytes, over the budget of " << options.web_budget_bytes
                << ": the mesh could not be decimated further\n";
    s.written.push_back(glb);
  }
  s.seconds = Since(start);

  json sidecar;
  sidecar["units"] = "mm";
  sidecar["scale_source"] = options.scale_source;
  if (options.write_glb) {
    // glTF's unit is the metre: mesh.glb keeps mm vertices under a node
    // scale of 0.001.
    sidecar["glb"] = {{"file", "mesh.glb"},
                      {"units", "m"},
                      {"vertex_units", "mm"},
                      {"node_scale", 0.001},
                      {"faces", s.web_faces},
                      {"bytes", s.web_bytes},
                      {"budget_bytes", options.web_budget_bytes}};
  }
  sidecar["watertight"] = s.topology.IsWatertight();
  sidecar["vertices"] = mesh.vertices.size();
  sidecar["faces"] = mesh.faces.size();
  sidecar["provenance"] = {{"steps", SummaryJson(s)},
                           {"options", OptionsJson(options)},
                           {"versions",
                            {{"ento3d", ENTO3D_VERSION},
                             {"cgal", internal::CgalVersion()},
                             {"pcl", internal::PclVersion()}}},
                           {"input_files", inputs.input_files},
                           {"views", json::array()}};
  if (inputs.reconstruction) {
    for (const auto& [id, image] : inputs.images)
      sidecar["provenance"]["views"].push_back(
          inputs.reconstruction->image(id).name);
  }
  sidecar["files"] = json::array();
  for (const fs::path& p : s.written)
    sidecar["files"].push_back(p.filename().string());
  sidecar["seconds"] = s.seconds;
  const fs::path json_path = out_dir / "mesh.json";
  WriteFileAtomically(json_path, sidecar.dump(2) + "\n");
  s.written.push_back(json_path);
  if (summary) *summary = s;
  return mesh;
}

}  // namespace ento3d
