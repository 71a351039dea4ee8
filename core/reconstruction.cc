#include "core/reconstruction.h"

#include <cmath>
#include <limits>

#include "core/error.h"

namespace ento3d {

Eigen::Vector3d Image::ViewingDirection() const {
  return cam_from_world.rotation.conjugate() * Eigen::Vector3d::UnitZ();
}

void Reconstruction::AddCamera(const Camera& camera) {
  Require(!HasCamera(camera.camera_id), "camera ", camera.camera_id,
          " already exists");
  cameras_[camera.camera_id] = camera;
}

void Reconstruction::AddImage(const Image& image) {
  Require(!HasImage(image.image_id), "image ", image.image_id,
          " already exists");
  Require(HasCamera(image.camera_id), "image ", image.image_id, " (",
          image.name, ") refers to camera ", image.camera_id,
          ", which does not exist");
  images_[image.image_id] = image;
}

void Reconstruction::AddPoint3D(point3D_t point3D_id, const Point3D& point) {
  Require(point3D_id != kInvalidPoint3DId, "invalid 3D point id");
  Require(!HasPoint3D(point3D_id), "3D point ", point3D_id, " already exists");
  for (const TrackElement& element : point.track) {
    auto it = images_.find(element.image_id);
    Require(it != images_.end(), "3D point ", point3D_id, " observed in image ",
            element.image_id, ", which does not exist");
    Require(element.point2D_idx < it->second.points2D.size(), "3D point ",
            point3D_id, " observed as 2D point ", element.point2D_idx,
            " of image ", element.image_id, ", which has only ",
            it->second.points2D.size());
  }
  for (const TrackElement& element : point.track) {
    images_[element.image_id].points2D[element.point2D_idx].point3D_id =
        point3D_id;
  }
  points3D_[point3D_id] = point;
  next_point3D_id_ = std::max(next_point3D_id_, point3D_id + 1);
}

point3D_t Reconstruction::AddPoint3D(const Point3D& point) {
  const point3D_t id = next_point3D_id_;
  AddPoint3D(id, point);
  return id;
}

void Reconstruction::DeletePoint3D(point3D_t point3D_id) {
  const Point3D& point = point3D(point3D_id);
  for (const TrackElement& element : point.track) {
    images_[element.image_id].points2D[element.point2D_idx].point3D_id =
        kInvalidPoint3DId;
  }
  points3D_.erase(point3D_id);
}

const Camera& Reconstruction::camera(camera_t id) const {
  auto it = cameras_.find(id);
  Require(it != cameras_.end(), "no camera with id ", id);
  return it->second;
}
const Image& Reconstruction::image(image_t id) const {
  auto it = images_.find(id);
  Require(it != images_.end(), "no image with id ", id);
  return it->second;
}
const Point3D& Reconstruction::point3D(point3D_t id) const {
  auto it = points3D_.find(id);
  Require(it != points3D_.end(), "no 3D point with id ", id);
  return it->second;
}
Camera& Reconstruction::camera(camera_t id) {
  return const_cast<Camera&>(
      static_cast<const Reconstruction*>(this)->camera(id));
}
Image& Reconstruction::image(image_t id) {
  return const_cast<Image&>(
      static_cast<const Reconstruction*>(this)->image(id));
}
Point3D& Reconstruction::point3D(point3D_t id) {
  return const_cast<Point3D&>(
      static_cast<const Reconstruction*>(this)->point3D(id));
}

image_t Reconstruction::FindImageByName(const std::string& name) const {
  for (const auto& [id, image] : images_) {
    if (image.name == name) return id;
  }
  return kInvalidImageId;
}

size_t Reconstruction::NumObservations() const {
  size_t count = 0;
  for (const auto& [id, point] : points3D_) count += point.track.size();
  return count;
}

double Reconstruction::ReprojectionError(point3D_t point3D_id,
                                         const TrackElement& element) const {
  const Point3D& point = point3D(point3D_id);
  const Image& img = image(element.image_id);
  const Camera& cam = camera(img.camera_id);
  Eigen::Vector2d projected;
  if (!cam.Project(img.cam_from_world * point.xyz, &projected)) {
    return std::numeric_limits<double>::infinity();
  }
  return (projected - img.points2D.at(element.point2D_idx).xy).norm();
}

double Reconstruction::UpdateReprojectionErrors() {
  double total = 0.0;
  size_t count = 0;
  for (auto& [id, point] : points3D_) {
    double sum = 0.0;
    for (const TrackElement& element : point.track) {
      sum += ReprojectionError(id, element);
    }
    point.error = point.track.empty() ? -1.0 : sum / point.track.size();
    total += sum;
    count += point.track.size();
  }
  return count == 0 ? 0.0 : total / count;
}

void Reconstruction::Transform(const Sim3& new_from_old) {
  for (auto& [id, point] : points3D_) point.xyz = new_from_old * point.xyz;
  for (auto& [id, img] : images_) {
    img.cam_from_world = new_from_old.TransformPose(img.cam_from_world);
  }
}

bool Reconstruction::Check(std::string* error) const {
  for (const auto& [id, img] : images_) {
    if (!HasCamera(img.camera_id)) {
      *error =
          StrCat("image ", id, " refers to missing camera ", img.camera_id);
      return false;
    }
    for (size_t i = 0; i < img.points2D.size(); ++i) {
      const point3D_t pid = img.points2D[i].point3D_id;
      if (pid == kInvalidPoint3DId) continue;
      auto it = points3D_.find(pid);
      if (it == points3D_.end()) {
        *error = StrCat("image ", id, " 2D point ", i,
                        " refers to missing 3D point ", pid);
        return false;
      }
      bool listed = false;
      for (const TrackElement& e : it->second.track) {
        listed |= (e.image_id == id && e.point2D_idx == i);
      }
      if (!listed) {
        *error = StrCat("3D point ", pid, " does not list image ", id,
                        " 2D point ", i);
        return false;
      }
    }
  }
  for (const auto& [pid, point] : points3D_) {
    for (const TrackElement& e : point.track) {
      auto it = images_.find(e.image_id);
      if (it == images_.end() || e.point2D_idx >= it->second.points2D.size() ||
          it->second.points2D[e.point2D_idx].point3D_id != pid) {
        *error =
            StrCat("3D point ", pid, " has a track element (image ", e.image_id,
                   ", 2D point ", e.point2D_idx, ") that does not point back");
        return false;
      }
    }
  }
  return true;
}

}  // namespace ento3d
