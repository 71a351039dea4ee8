// A multithreaded CPU ray caster for the synthetic specimen: colour, mask,
// part labels and true depth of one view, for any core Camera (all COLMAP
// models, distortion included) and pose.
//
// Rays are cast against the specimen's mesh itself, so depth maps and
// truth/mesh.ply agree to float precision. Per view, every primitive (head,
// a leg, a wing...) is binned into 16 x 16 pixel tiles by the projected
// bounding box of its vertices; a pixel only tests the primitives of its
// tile (each with its own BVH). Pixels on silhouettes, part boundaries and
// wings are supersampled with an n x n jittered pattern.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/rigid3.h"
#include "synth/render_bvh.h"
#include "synth/scene_specimen.h"

namespace ento3d {

struct RenderOptions {
  // Samples per pixel side on edge pixels (jittered n x n); 1 disables
  // anti-aliasing.
  int supersampling = 3;
  // Supersample every specimen pixel, not only edges (slower; for checks).
  bool supersample_all = false;
  // Background colour, linear RGB in [0, 1] (a pale blue-grey card).
  Eigen::Vector3f background = {0.78f, 0.80f, 0.84f};
  // Share of ambient light; the head lamp gives the rest.
  float ambient = 0.3f;
  // Head lamp position in camera coordinates (mm): a little above the lens,
  // so that shading shows relief.
  Eigen::Vector3f lamp_in_cam = {0.0f, -25.0f, 0.0f};
  // Blinn-Phong highlight strength and exponent, for glossy specimens.
  float specular = 0.45f;
  float shininess = 60.0f;
  // Surfaces a ray passes through before it stops (each wing is a closed
  // slab: two surfaces).
  int max_layers = 8;

  bool Check(std::string* error) const;
};

struct RenderedView {
  cv::Mat color;     // CV_32FC3, linear RGB (R, G, B) in [0, 1], background in
  cv::Mat depth;     // CV_32F, mm along the optical axis; 0 where mask is 0
  cv::Mat mask;      // CV_8U, 255 where the specimen (wings included) covers
                     // at least half of the pixel, else 0
  cv::Mat labels;    // CV_8U, SpecimenPart; 0 where mask is 0
  cv::Mat coverage;  // CV_32F, share of the pixel's samples on the specimen
  long rays = 0;     // rays cast, for statistics

  // `depth` extended to the pixels the specimen covers only partly (mask 0,
  // coverage > 0), from their nearest neighbour's depth: the defocus must
  // spread their share of specimen light too, or thin parts lose their
  // anti-aliased edges.
  cv::Mat DepthOfCoveredPixels() const;
};

class SpecimenRenderer {
 public:
  // Copies the specimen and builds one BVH per primitive. Throws OptionError
  // for bad options or more than 64 primitives.
  SpecimenRenderer(const Specimen& specimen, const RenderOptions& options);
  ~SpecimenRenderer();

  // Renders one view. Depth and labels are those of the pixel centre's ray;
  // where the centre misses but the pixel is covered, of the covered sample
  // nearest to the centre. Throws OptionError for an invalid camera.
  // The lamp sits at options.lamp_in_cam in the frame of
  // `lamp_cam_from_world` (default: the camera itself); focus slices pass
  // the reference slice's pose, so the lamp stays on the rig while the
  // camera moves along the rail and the slices differ only by focus and
  // magnification.
  RenderedView Render(const Camera& camera, const Rigid3& cam_from_world,
                      const Rigid3* lamp_cam_from_world = nullptr) const;

  const Specimen& specimen() const { return specimen_; }
  const RenderOptions& options() const { return options_; }

 private:
  struct Sample;
  struct ViewSetup;
  void TraceSample(const ViewSetup& view, uint64_t primitive_bits,
                   const Eigen::Vector2d& xy, const Eigen::Vector3d* ray_in_cam,
                   Sample* sample) const;
  // Rays through the pixel centres, in camera coordinates, for the camera
  // last used (every view of a rig shares one camera).
  std::shared_ptr<const std::vector<Eigen::Vector3f>> CentreRays(
      const Camera& camera) const;

  Specimen specimen_;
  RenderOptions options_;
  std::vector<RayBvh> bvhs_;
  mutable std::mutex ray_cache_mutex_;
  mutable Camera ray_cache_camera_;
  mutable std::shared_ptr<const std::vector<Eigen::Vector3f>> ray_cache_;
};

}  // namespace ento3d
