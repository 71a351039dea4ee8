#include "sfm/synthetic_tracks.h"

#include <random>

namespace ento3d::testing {

RigConfig SmallRig() {
  RigConfig config;
  config.camera.model = "SIMPLE_RADIAL";
  config.camera.width = 640;
  config.camera.height = 480;
  config.camera.pixel_size_mm = 0.00822 * 2736 / 640;
  config.camera.focal_length_mm = 65 * 2.0;  // the specimen fills the frame
  config.acquisition.focus_slices = 1;
  return config;
}

RigConfig PerturbedRig(const RigConfig& nominal, bool with_equivalent_parts) {
  RigConfig truth = nominal;
  RigGeometry& g = truth.geometry;
  g.pan_axis_tilt_deg = Eigen::Vector2d(0.4, -0.7);
  g.pan_axis_offset_mm = Eigen::Vector3d(0.3, -0.2, 0.0);
  g.camera_rotation_deg = Eigen::Vector3d(0.5, -0.6, 0.8);
  if (with_equivalent_parts) {
    g.tilt_zero_offset_deg = 0.7;
    g.camera_offset_mm = Eigen::Vector2d(0.3, -0.25);
  }
  truth.camera.focal_length_mm *= 1.01;
  return truth;
}

Reconstruction MakeObservedScene(const RigModel& truth, int num_points,
                                 double noise_px, unsigned seed) {
  Reconstruction scene =
      truth.MakeReconstruction(truth.config().acquisition.reference_slice);
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const Eigen::Vector3d radii(7.0, 3.0, 3.0);
  const Camera& camera = scene.camera(1);
  for (int i = 0; i < num_points; ++i) {
    Eigen::Vector3d d(gauss(rng), gauss(rng), gauss(rng));
    d.normalize();
    const Eigen::Vector3d x = radii.cwiseProduct(d);
    const Eigen::Vector3d normal =
        x.cwiseQuotient(radii.cwiseProduct(radii)).normalized();
    Point3D point;
    point.xyz = x;
    for (auto& [id, image] : scene.images()) {
      if (normal.dot(image.ProjectionCentre() - x) <= 0)
        continue;  // back-facing
      Eigen::Vector2d xy;
      if (!camera.Project(image.cam_from_world * x, &xy)) continue;
      if (xy.x() < 0 || xy.y() < 0 || xy.x() >= camera.width ||
          xy.y() >= camera.height)
        continue;
      xy += noise_px * Eigen::Vector2d(gauss(rng), gauss(rng));
      image.points2D.push_back({xy, kInvalidPoint3DId});
      point.track.push_back(
          {id, static_cast<point2D_t>(image.points2D.size() - 1)});
    }
    if (point.track.size() >= 2) scene.AddPoint3D(point);
  }
  return scene;
}

}  // namespace ento3d::testing
