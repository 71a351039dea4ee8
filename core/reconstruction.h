// The sparse scene every module speaks: cameras, posed images with their 2D
// points, and 3D points with colour, error and track. It mirrors COLMAP's
// model (colmap_bridge/ reads and writes it as COLMAP's text and binary
// files) without depending on COLMAP.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/camera.h"
#include "core/rigid3.h"
#include "core/types.h"

namespace ento3d {

struct Point2D {
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();  // pixels, COLMAP convention
  point3D_t point3D_id = kInvalidPoint3DId;      // or kInvalidPoint3DId
  bool HasPoint3D() const { return point3D_id != kInvalidPoint3DId; }
};

struct Image {
  image_t image_id = kInvalidImageId;
  std::string name;  // relative to the images folder, '/' separated
  camera_t camera_id = kInvalidCameraId;
  Rigid3 cam_from_world;
  std::vector<Point2D> points2D;

  Eigen::Vector3d ProjectionCentre() const { return cam_from_world.Centre(); }
  // The viewing direction (camera +z) in world coordinates.
  Eigen::Vector3d ViewingDirection() const;
};

struct TrackElement {
  image_t image_id = kInvalidImageId;
  point2D_t point2D_idx = kInvalidPoint2DIdx;
};

struct Point3D {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  Vector3ub color = Vector3ub::Zero();
  double error = -1.0;  // mean reprojection error in pixels; -1 unknown
  std::vector<TrackElement> track;
};

class Reconstruction {
 public:
  // Adding with an id already present throws Error.
  void AddCamera(const Camera& camera);
  void AddImage(const Image& image);
  // Adds a point with an explicit id (as read from a file); throws when the
  // id exists or the track names an unknown image or 2D point. Links each
  // track element's 2D point to the new 3D point.
  void AddPoint3D(point3D_t point3D_id, const Point3D& point);
  // Adds a point with the next free id and returns it.
  point3D_t AddPoint3D(const Point3D& point);
  // Removes a 3D point and unlinks its observations.
  void DeletePoint3D(point3D_t point3D_id);

  bool HasCamera(camera_t id) const { return cameras_.count(id) > 0; }
  bool HasImage(image_t id) const { return images_.count(id) > 0; }
  bool HasPoint3D(point3D_t id) const { return points3D_.count(id) > 0; }

  // Throw Error naming the id when absent.
  const Camera& camera(camera_t id) const;
  const Image& image(image_t id) const;
  const Point3D& point3D(point3D_t id) const;
  Camera& camera(camera_t id);
  Image& image(image_t id);
  Point3D& point3D(point3D_t id);

  const std::map<camera_t, Camera>& cameras() const { return cameras_; }
  const std::map<image_t, Image>& images() const { return images_; }
  const std::map<point3D_t, Point3D>& points3D() const { return points3D_; }
  std::map<image_t, Image>& images() { return images_; }

  // kInvalidImageId when no image has this name.
  image_t FindImageByName(const std::string& name) const;

  size_t NumObservations() const;
  // Reprojection error of one observation, in pixels (infinity when the
  // point is behind the camera).
  double ReprojectionError(point3D_t point3D_id,
                           const TrackElement& element) const;
  // Recomputes every point's `error` and returns the mean over all
  // observations (0 when there are none).
  double UpdateReprojectionErrors();

  // Applies a similarity to the whole scene (points and poses).
  void Transform(const Sim3& new_from_old);

  // False with the reason when ids are dangling or tracks and 2D points
  // disagree. Used by tests and after reading files.
  bool Check(std::string* error) const;

 private:
  std::map<camera_t, Camera> cameras_;
  std::map<image_t, Image> images_;
  std::map<point3D_t, Point3D> points3D_;
  point3D_t next_point3D_id_ = 1;
};

}  // namespace ento3d
