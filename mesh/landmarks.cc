#include "mesh/landmarks.h"

#include <Eigen/Geometry>
#include <cmath>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"

namespace ento3d {
namespace {

constexpr double kMinAngleDeg = 1.0;

struct View {
  const Camera* camera = nullptr;
  Rigid3 cam_from_world;
  Eigen::Vector2d xy;
  const PoseCovariance* covariance = nullptr;
};

// Pixel projection; false when behind the camera.
bool ProjectPoint(const Camera& camera, const Rigid3& cam_from_world,
                  const Eigen::Vector3d& point, Eigen::Vector2d* xy) {
  return camera.Project(cam_from_world * point, xy);
}

// d(pixel)/d(point) by central differences (any camera model).
Eigen::Matrix<double, 2, 3> PointJacobian(const View& view,
                                          const Eigen::Vector3d& point,
                                          double step) {
  Eigen::Matrix<double, 2, 3> jacobian;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d plus = point, minus = point;
    plus[k] += step;
    minus[k] -= step;
    Eigen::Vector2d a = Eigen::Vector2d::Zero(), b = Eigen::Vector2d::Zero();
    ProjectPoint(*view.camera, view.cam_from_world, plus, &a);
    ProjectPoint(*view.camera, view.cam_from_world, minus, &b);
    jacobian.col(k) = (a - b) / (2 * step);
  }
  return jacobian;
}

// d(pixel)/d(pose) for the left-multiplied rotation and the translation.
Eigen::Matrix<double, 2, 6> PoseJacobian(const View& view,
                                         const Eigen::Vector3d& point) {
  Eigen::Matrix<double, 2, 6> jacobian;
  const double rotation_step = 1e-7;
  const double translation_step =
      1e-6 * std::max(1.0, view.cam_from_world.translation.norm());
  for (int k = 0; k < 6; ++k) {
    Rigid3 plus = view.cam_from_world, minus = view.cam_from_world;
    const double step = k < 3 ? rotation_step : translation_step;
    if (k < 3) {
      Eigen::Vector3d axis = Eigen::Vector3d::Zero();
      axis[k] = 1.0;
      plus.rotation = Eigen::AngleAxisd(step, axis) * plus.rotation;
      minus.rotation = Eigen::AngleAxisd(-step, axis) * minus.rotation;
      // The centre must not move with the rotation: t = -R c.
      const Eigen::Vector3d centre = view.cam_from_world.Centre();
      plus.translation = -(plus.rotation * centre);
      minus.translation = -(minus.rotation * centre);
    } else {
      plus.translation[k - 3] += step;
      minus.translation[k - 3] -= step;
    }
    Eigen::Vector2d a = Eigen::Vector2d::Zero(), b = Eigen::Vector2d::Zero();
    ProjectPoint(*view.camera, plus, point, &a);
    ProjectPoint(*view.camera, minus, point, &b);
    jacobian.col(k) = (a - b) / (2 * step);
  }
  return jacobian;
}

Eigen::Vector3d Dlt(const std::vector<View>& views) {
  Eigen::MatrixXd a(2 * views.size(), 4);
  for (size_t i = 0; i < views.size(); ++i) {
    const Eigen::Vector2d uv = views[i].camera->CamFromImg(views[i].xy);
    const Eigen::Matrix<double, 3, 4> p = views[i].cam_from_world.ToMatrix();
    a.row(2 * i) = uv.x() * p.row(2) - p.row(0);
    a.row(2 * i + 1) = uv.y() * p.row(2) - p.row(1);
  }
  const Eigen::Vector4d x =
      Eigen::JacobiSVD<Eigen::MatrixXd>(a, Eigen::ComputeFullV)
          .matrixV()
          .col(3);
  return x.head<3>() / x[3];
}

}  // namespace

void DescribeOptions(OptionSet<TriangulationOptions>* set) {
  using O = TriangulationOptions;
  set->Add("pixel-sigma", &O::pixel_sigma,
           "Standard deviation of a clicked pixel, pixels")
      .Above(0);
  set->Add("max-iterations", &O::max_iterations,
           "Gauss-Newton iterations of a pixel landmark after the DLT")
      .AtLeast(0);
  set->Add("max-reprojection-error-px", &O::max_reprojection_error_px,
           "Reprojection error, pixels, above which a pixel landmark fails")
      .Above(0);
}

bool TriangulationOptions::Check(std::string* error) const {
  // Each field's range is all there is to check.
  return CheckDeclaredRanges(*this, error);
}

TriangulatedPoint TriangulateLandmark(
    const Reconstruction& reconstruction,
    const std::vector<PixelObservation>& observations,
    const TriangulationOptions& options,
    const std::map<image_t, PoseCovariance>& pose_covariances,
    const std::string& name) {
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  Require(observations.size() >= 2, name, ": ", observations.size(),
          " view(s) given; triangulation needs the pixel in two or more views");
  std::vector<View> views;
  for (const PixelObservation& o : observations) {
    Require(reconstruction.HasImage(o.image_id), name, ": image id ",
            o.image_id, " is not in the reconstruction");
    Require(o.xy.allFinite(), name, ": a pixel is not finite");
    const Image& image = reconstruction.image(o.image_id);
    View view;
    view.camera = &reconstruction.camera(image.camera_id);
    view.cam_from_world = image.cam_from_world;
    view.xy = o.xy;
    const auto it = pose_covariances.find(o.image_id);
    if (it != pose_covariances.end()) view.covariance = &it->second;
    views.push_back(view);
  }
  TriangulatedPoint result;
  // Widest angle between two viewing rays: small angles mean depth is
  // ill-determined.
  double widest = 0.0;
  for (size_t i = 0; i < views.size(); ++i) {
    for (size_t j = i + 1; j < views.size(); ++j) {
      const Eigen::Vector3d ri =
          views[i].cam_from_world.rotation.inverse() *
          views[i].camera->RayFromPixel(views[i].xy).normalized();
      const Eigen::Vector3d rj =
          views[j].cam_from_world.rotation.inverse() *
          views[j].camera->RayFromPixel(views[j].xy).normalized();
      widest = std::max(widest, std::acos(std::clamp(ri.dot(rj), -1.0, 1.0)));
    }
  }
  result.triangulation_angle_deg = widest * 180.0 / M_PI;
  Require(result.triangulation_angle_deg >= kMinAngleDeg, name,
          ": the viewing rays are nearly parallel (",
          result.triangulation_angle_deg,
          " degrees); click it in views further apart");
  Eigen::Vector3d x = Dlt(views);
  Require(x.allFinite(), name, ": the triangulation is degenerate");
  // Gauss-Newton on the reprojection error in pixels.
  const double scale = std::max(1.0, x.norm());
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
    Eigen::Vector3d jtr = Eigen::Vector3d::Zero();
    for (const View& v : views) {
      Eigen::Vector2d xy;
      Require(ProjectPoint(*v.camera, v.cam_from_world, x, &xy), name,
              ": the triangulated point is behind a camera; check the "
              "clicked pixels and views");
      const Eigen::Matrix<double, 2, 3> j = PointJacobian(v, x, 1e-6 * scale);
      jtj += j.transpose() * j;
      jtr += j.transpose() * (xy - v.xy);
    }
    const Eigen::Vector3d delta = -jtj.ldlt().solve(jtr);
    if (!delta.allFinite()) break;
    x += delta;
    if (delta.norm() < 1e-12 * scale) break;
  }
  // Covariance: (J^T W J)^-1 with W the inverse observation covariances
  // (pixel noise plus the poses' uncertainty pushed into pixels).
  Eigen::Matrix3d information = Eigen::Matrix3d::Zero();
  double error_sum = 0.0;
  for (const View& v : views) {
    Eigen::Vector2d xy;
    Require(ProjectPoint(*v.camera, v.cam_from_world, x, &xy), name,
            ": the triangulated point is behind a camera; check the clicked "
            "pixels and views");
    const double reprojection = (xy - v.xy).norm();
    Require(reprojection <= options.max_reprojection_error_px, name,
            ": the pixels disagree (reprojection error ", reprojection,
            " px in one view, limit ", options.max_reprojection_error_px,
            "); check that each click is the same landmark");
    error_sum += reprojection;
    Eigen::Matrix2d sigma =
        Eigen::Matrix2d::Identity() * options.pixel_sigma * options.pixel_sigma;
    if (v.covariance) {
      const Eigen::Matrix<double, 2, 6> jp = PoseJacobian(v, x);
      sigma += jp * (*v.covariance) * jp.transpose();
    }
    const Eigen::Matrix<double, 2, 3> j = PointJacobian(v, x, 1e-6 * scale);
    information += j.transpose() * sigma.inverse() * j;
  }
  result.xyz = x;
  result.covariance = information.inverse();
  result.mean_reprojection_error_px = error_sum / double(views.size());
  return result;
}

LandmarkSet ReadLandmarks(const std::filesystem::path& path,
                          const Reconstruction* reconstruction,
                          const TriangulationOptions& defaults) {
  RequireRegularFile(path);
  const std::string name = path.string();
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(ReadFileToString(path));
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(StrCat(name, ": not valid JSON: ", e.what()));
  }
  LandmarkSet set;
  try {
    TriangulationOptions options = defaults;
    options.pixel_sigma = doc.value("pixel_sigma", defaults.pixel_sigma);
    std::map<image_t, PoseCovariance> covariances;
    auto image_id_of = [&](const std::string& image_name,
                           const std::string& what) {
      Require<FormatError>(reconstruction != nullptr, name, ": ", what,
                           " names view '", image_name,
                           "' but no reconstruction was given (a specimen "
                           "folder with sparse/, or --model)");
      const image_t id = reconstruction->FindImageByName(image_name);
      Require<FormatError>(id != kInvalidImageId, name, ": ", what, ": view '",
                           image_name, "' is not in the reconstruction");
      return id;
    };
    if (doc.contains("pose_covariances")) {
      for (const auto& [image_name, values] : doc["pose_covariances"].items()) {
        Require<FormatError>(values.is_array() && values.size() == 36, name,
                             ": pose_covariances['", image_name,
                             "'] needs 36 numbers (6x6, row-major)");
        PoseCovariance c;
        for (int k = 0; k < 36; ++k) c(k / 6, k % 6) = values[k].get<double>();
        covariances[image_id_of(image_name, "pose_covariances")] = c;
      }
    }
    for (const auto& entry : doc.at("landmarks")) {
      Landmark landmark;
      landmark.name = entry.at("name").get<std::string>();
      for (const Landmark& other : set.landmarks)
        Require<FormatError>(other.name != landmark.name, name, ": landmark '",
                             landmark.name, "' is given twice");
      if (entry.contains("xyz")) {
        const auto& xyz = entry["xyz"];
        Require<FormatError>(xyz.is_array() && xyz.size() == 3, name,
                             ": landmark '", landmark.name,
                             "': xyz needs three numbers (mm)");
        landmark.point.xyz = Eigen::Vector3d(
            xyz[0].get<double>(), xyz[1].get<double>(), xyz[2].get<double>());
        Require<FormatError>(landmark.point.xyz.allFinite(), name,
                             ": landmark '", landmark.name,
                             "': xyz is not finite");
      } else {
        std::vector<PixelObservation> observations;
        for (const auto& v : entry.at("views")) {
          PixelObservation o;
          o.image_id = image_id_of(v.at("image").get<std::string>(),
                                   "landmark '" + landmark.name + "'");
          o.xy = Eigen::Vector2d(v.at("xy").at(0).get<double>(),
                                 v.at("xy").at(1).get<double>());
          observations.push_back(o);
        }
        landmark.point = TriangulateLandmark(
            *reconstruction, observations, options, covariances,
            name + ": landmark '" + landmark.name + "'");
        landmark.triangulated = true;
      }
      set.landmarks.push_back(landmark);
    }
    auto find = [&](const std::string& landmark_name) -> const Landmark& {
      for (const Landmark& l : set.landmarks)
        if (l.name == landmark_name) return l;
      throw FormatError(StrCat(name, ": distance names landmark '",
                               landmark_name, "', which is not defined"));
    };
    std::vector<std::pair<std::string, std::string>> pairs;
    if (doc.contains("distances")) {
      for (const auto& pair : doc["distances"])
        pairs.emplace_back(pair.at(0).get<std::string>(),
                           pair.at(1).get<std::string>());
    } else {
      for (size_t i = 0; i < set.landmarks.size(); ++i)
        for (size_t j = i + 1; j < set.landmarks.size(); ++j)
          pairs.emplace_back(set.landmarks[i].name, set.landmarks[j].name);
    }
    for (const auto& [from, to] : pairs) {
      const Landmark& a = find(from);
      const Landmark& b = find(to);
      LandmarkDistance d;
      d.from = from;
      d.to = to;
      const Eigen::Vector3d delta = b.point.xyz - a.point.xyz;
      d.distance_mm = delta.norm();
      if (d.distance_mm > 0.0) {
        const Eigen::Vector3d u = delta / d.distance_mm;
        d.sigma_mm = std::sqrt(std::max(
            0.0, u.dot((a.point.covariance + b.point.covariance) * u)));
      }
      set.distances.push_back(d);
    }
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(StrCat(name, ": malformed landmarks (", e.what(),
                             "); see mesh/landmarks.h for the format"));
  }
  return set;
}

}  // namespace ento3d
