// The benchmark's view of a synthetic specimen's truth, and the scores of a
// reconstructed mesh against it (mesh_quality_bench). Core types only in
// this header: synth/ and mesh/ both define a MeshTopology, so the bench
// keeps synth's headers in the .cc files that score and mesh/'s in main.
//
// The true mesh is a union of overlapping closed primitives (body parts,
// legs, antennae) plus zero-thickness wing sheets. Until synth writes a
// watertight truth with its area and volume, this computes them itself:
//   - exterior samples: area-weighted samples of the true mesh that lie
//     outside every other closed primitive (a leg's base inside the thorax
//     is no surface a camera can see);
//   - true area: exterior area of the closed parts plus both sides of the
//     wings;
//   - true volume: the volume of the union of the closed primitives, exact
//     along each of a grid of rays (all crossings) and summed over the grid.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/point_cloud.h"
#include "core/reconstruction.h"

namespace ento3d::bench {

// Part labels as in synth/truth_io.h (SpecimenPart).
inline constexpr int kNumParts = 5;  // background, body, leg, antenna, wing
const char* PartName(int label);

struct TruthSurface {
  TriangleMesh mesh;     // truth/mesh.ply with face labels
  Reconstruction poses;  // truth/poses.json
  double ground_pixel_mm = 0.0;
  // Exterior samples of the true surface: points, normals, part labels.
  std::vector<Eigen::Vector3f> samples;
  std::vector<Eigen::Vector3f> sample_normals;
  std::vector<int> sample_labels;
  double samples_per_mm2 = 0.0;
  // Areas in mm^2 by part label (wings counted on both sides) and in all.
  std::array<double, kNumParts> part_area_mm2{};
  double area_mm2 = 0.0;
  double raw_area_mm2 = 0.0;  // the mesh's area, interior overlaps included
  bool sheet_wings = false;   // wings are open sheets (counted both sides)
  // Volume of the union of the closed primitives (wings have none), mm^3;
  // and the plain sum of their volumes (counting overlaps twice).
  double volume_mm3 = 0.0;
  double sum_of_primitive_volumes_mm3 = 0.0;
  // Rays of the volume grid dropped because an edge hit left them unbalanced.
  size_t volume_rays = 0;
  size_t volume_rays_dropped = 0;
  double seconds = 0.0;
};

// Reads FOLDER/truth and computes the above. Throws ento3d::Error naming the
// missing file.
TruthSurface LoadTruthSurface(const std::filesystem::path& folder,
                              double samples_per_mm2);

struct PartScores {
  double completeness = 0.0;  // true exterior samples within tau of the mesh
  double precision = 0.0;     // mesh samples within tau of the truth
  double area_ratio = 0.0;    // mesh area nearest this part / true area
  // Of the mesh samples within tau, the share whose face normal points
  // against the nearest true face's (the part is inside out there). Wings
  // made two-sided count half their faces either way.
  double inside_out = 0.0;
  // Mean signed distance of the mesh samples within tau from the nearest
  // true face's plane, along its outward normal, mm (< 0: the part shrank;
  // a bias that the unsigned chamfer hides and the volume shows). For the
  // wings, sheets with no inside, it says which side of the true sheet the
  // mesh lies on, both of its sides alike.
  double offset_mm = 0.0;
  // The same signed distances over all of the part's mesh samples, times
  // the area each stands for, mm^3: about the volume the mesh adds (> 0)
  // or lacks (< 0) there, sags of filled holes included (not for wings).
  double offset_volume_mm3 = 0.0;
  size_t truth_samples = 0;
  size_t mesh_samples = 0;
};

struct MeshScores {
  double tau_mm = 0.0;
  double accuracy_mean_mm = 0.0;      // mesh -> truth
  double completeness_mean_mm = 0.0;  // truth -> mesh
  double chamfer_mm = 0.0;            // mean of the two
  double hausdorff_mm = 0.0;          // larger of the two maxima
  double accuracy_p95_mm = 0.0;
  double normal_consistency = 0.0;  // mean |cos| to the nearest true face
  std::array<PartScores, kNumParts> parts{};
  double area_mm2 = 0.0;
  // Topology as written (indexed): every component closed and manifold.
  bool watertight = false;
  size_t components = 0;
  // With identical positions welded: edges of more than two faces where
  // closed parts touch (a two-sided wing along its root on the body).
  size_t welded_non_manifold_edges = 0;
  double volume_mm3 = 0.0;  // signed volume; a volume only when watertight
  // synth's EvaluateMesh on the raw truth (what `ento3d eval mesh` prints).
  double synth_chamfer_mm = 0.0;
  double synth_hausdorff_mm = 0.0;
  double synth_normal_consistency = 0.0;
};

MeshScores ScoreMesh(const TriangleMesh& mesh, const TruthSurface& truth,
                     double tau_mm);

// The cloud a perfect densify would give: every `stride`-th pixel of the
// true depth maps back-projected with the true poses, thinned at random to
// about `max_points`, coloured from truth/images, with Gaussian noise of
// `noise_mm` along the viewing ray. No normals (the clean-up estimates
// them, as for a real cloud). Deterministic for a seed.
PointCloud CloudFromTrueDepth(const std::filesystem::path& folder,
                              const TruthSurface& truth, size_t max_points,
                              double noise_mm, unsigned seed);

}  // namespace ento3d::bench
