// Vertex colours from the views: per view, a depth buffer rasterised from
// the mesh decides which vertices are visible; each vertex blends the views
// that face it best.
#include "mesh/vertex_colour.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/mesh_topology.h"
#include "core/progress.h"
#include "mesh/cloud_search.h"

namespace ento3d {
namespace {

constexpr int kMaxBlend = 8;

struct Candidate {
  float weight = 0.0f;
  Eigen::Vector3f rgb = Eigen::Vector3f::Zero();
};

// The best `max_views` candidates of one vertex, by weight.
struct VertexCandidates {
  std::array<Candidate, kMaxBlend> best;
  int count = 0;
  void Offer(const Candidate& c, int max_views) {
    if (count < max_views) {
      best[count++] = c;
      return;
    }
    int worst = 0;
    for (int i = 1; i < count; ++i)
      if (best[i].weight < best[worst].weight) worst = i;
    if (c.weight > best[worst].weight) best[worst] = c;
  }
};

// Bilinear BGR sample at a pixel position (COLMAP: centre of the first
// pixel at 0.5, 0.5); returns RGB in 0-255.
Eigen::Vector3f SampleRgb(const cv::Mat& image, const Eigen::Vector2d& xy) {
  const double x = std::clamp(xy.x() - 0.5, 0.0, double(image.cols - 1));
  const double y = std::clamp(xy.y() - 0.5, 0.0, double(image.rows - 1));
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const int x1 = std::min(x0 + 1, image.cols - 1);
  const int y1 = std::min(y0 + 1, image.rows - 1);
  const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
  auto at = [&](int r, int c) {
    const cv::Vec3b& p = image.at<cv::Vec3b>(r, c);
    return Eigen::Vector3f(p[2], p[1], p[0]);
  };
  return (1 - fy) * ((1 - fx) * at(y0, x0) + fx * at(y0, x1)) +
         fy * ((1 - fx) * at(y1, x0) + fx * at(y1, x1));
}

// Z-buffer of the mesh in one view at `scale` times the image size; depth
// is interpolated as 1/z (perspective-correct).
class DepthBuffer {
 public:
  DepthBuffer(int width, int height)
      : width_(width),
        height_(height),
        depth_(size_t(width) * height, std::numeric_limits<float>::infinity()) {
  }

  void Rasterise(const Eigen::Vector2f& a, const Eigen::Vector2f& b,
                 const Eigen::Vector2f& c, float za, float zb, float zc) {
    const float area = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    if (std::abs(area) < 1e-12f) return;
    const int x_lo =
        std::max(0, int(std::floor(std::min({a.x(), b.x(), c.x()}))));
    const int x_hi =
        std::min(width_ - 1, int(std::ceil(std::max({a.x(), b.x(), c.x()}))));
    const int y_lo =
        std::max(0, int(std::floor(std::min({a.y(), b.y(), c.y()}))));
    const int y_hi =
        std::min(height_ - 1, int(std::ceil(std::max({a.y(), b.y(), c.y()}))));
    for (int y = y_lo; y <= y_hi; ++y) {
      for (int x = x_lo; x <= x_hi; ++x) {
        const Eigen::Vector2f p(x + 0.5f, y + 0.5f);
        const float w0 =
            ((b - p).x() * (c - p).y() - (b - p).y() * (c - p).x()) / area;
        const float w1 =
            ((c - p).x() * (a - p).y() - (c - p).y() * (a - p).x()) / area;
        const float w2 = 1.0f - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const float z = 1.0f / (w0 / za + w1 / zb + w2 / zc);
        float& d = depth_[size_t(y) * width_ + x];
        if (z < d) d = z;
      }
    }
  }

  float At(const Eigen::Vector2f& p) const {
    const int x = int(std::floor(p.x())), y = int(std::floor(p.y()));
    if (x < 0 || y < 0 || x >= width_ || y >= height_)
      return std::numeric_limits<float>::infinity();
    return depth_[size_t(y) * width_ + x];
  }

 private:
  int width_, height_;
  std::vector<float> depth_;
};

void ColourOneView(const Camera& camera, const Image& image, const cv::Mat& bgr,
                   const VertexColourOptions& options,
                   const std::vector<Eigen::Vector3f>& normals,
                   const TriangleMesh& mesh,
                   std::vector<VertexCandidates>* candidates) {
  const double scale =
      std::min(1.0, double(options.max_depth_buffer_side) /
                        double(std::max(camera.width, camera.height)));
  const size_t n = mesh.vertices.size();
  std::vector<Eigen::Vector2d> xy(n);
  std::vector<float> depth(n, -1.0f);  // <= 0: behind or outside
#pragma omp parallel for
  for (long i = 0; i < long(n); ++i) {
    const Eigen::Vector3d in_cam =
        image.cam_from_world * mesh.vertices[i].cast<double>();
    if (in_cam.z() <= 0 || !camera.Project(in_cam, &xy[i])) continue;
    if (xy[i].x() < 0 || xy[i].y() < 0 || xy[i].x() >= camera.width ||
        xy[i].y() >= camera.height)
      continue;
    depth[i] = static_cast<float>(in_cam.z());
  }
  DepthBuffer buffer(std::max(1, int(std::ceil(camera.width * scale))),
                     std::max(1, int(std::ceil(camera.height * scale))));
  for (const Eigen::Vector3i& f : mesh.faces) {
    // Faces with a vertex behind the camera or off the image are skipped:
    // the buffer only needs what the image shows.
    if (depth[f[0]] <= 0 || depth[f[1]] <= 0 || depth[f[2]] <= 0) continue;
    buffer.Rasterise((xy[f[0]] * scale).cast<float>(),
                     (xy[f[1]] * scale).cast<float>(),
                     (xy[f[2]] * scale).cast<float>(), depth[f[0]], depth[f[1]],
                     depth[f[2]]);
  }
  const Eigen::Vector3d centre = image.ProjectionCentre();
  const float min_cos =
      static_cast<float>(std::cos(options.max_angle_deg * M_PI / 180.0));
#pragma omp parallel for
  for (long i = 0; i < long(n); ++i) {
    if (depth[i] <= 0) continue;
    const Eigen::Vector3f to_camera =
        (centre - mesh.vertices[i].cast<double>()).normalized().cast<float>();
    const float cos_angle = normals[i].dot(to_camera);
    if (cos_angle < min_cos) continue;
    const float visible = buffer.At((xy[i] * scale).cast<float>());
    if (depth[i] > visible * (1.0f + float(options.depth_tolerance))) continue;
    Candidate c;
    c.weight = cos_angle * cos_angle;
    c.rgb = SampleRgb(bgr, xy[i]);
    (*candidates)[i].Offer(c, options.max_views);
  }
}

// Gives vertices without a colour the colour of the nearest coloured one.
size_t FillUncoloured(const std::vector<char>& coloured, TriangleMesh* mesh) {
  std::vector<Eigen::Vector3f> sources, targets;
  std::vector<int> source_index, target_index;
  for (size_t i = 0; i < coloured.size(); ++i) {
    if (coloured[i]) {
      sources.push_back(mesh->vertices[i]);
      source_index.push_back(int(i));
    } else {
      targets.push_back(mesh->vertices[i]);
      target_index.push_back(int(i));
    }
  }
  if (targets.empty() || sources.empty()) return targets.size();
  const CloudSearch search(sources);
  std::vector<int> nearest;
  std::vector<float> distances;
  search.Nearest(targets, &nearest, &distances);
  for (size_t j = 0; j < targets.size(); ++j)
    mesh->colors[target_index[j]] = mesh->colors[source_index[nearest[j]]];
  return targets.size();
}

}  // namespace

void DescribeOptions(OptionSet<VertexColourOptions>* set) {
  using O = VertexColourOptions;
  set->Add("max-views", &O::max_views,
           "Views blended per vertex (the best-facing ones that see it)")
      .Range(1, kMaxBlend);
  set->Add("max-angle-deg", &O::max_angle_deg,
           "Views more than this many degrees from the vertex normal are not "
           "used")
      .Above(0)
      .AtMost(90);
  set->Add("depth-tolerance", &O::depth_tolerance,
           "A vertex is occluded in a view when it lies deeper than the "
           "rasterised depth by more than this share of the depth")
      .AtLeast(0);
  set->Add("max-depth-buffer-side", &O::max_depth_buffer_side,
           "Longest side of the occlusion depth buffers, pixels")
      .AtLeast(16);
}

bool VertexColourOptions::Check(std::string* error) const {
  // Each field's range is all there is to check.
  return CheckDeclaredRanges(*this, error);
}

std::string VertexColourSummary::Report() const {
  return StrCat(
      "colour (", source, "): ", coloured_vertices, " vertices coloured",
      source == "views"
          ? StrCat(" from ", views_used, " views, ", uncoloured_vertices,
                   " seen by none (nearest colour copied)")
          : std::string(),
      " (", FormatDuration(seconds), ")");
}

void ColourFromViews(const Reconstruction& reconstruction,
                     const std::map<image_t, cv::Mat>& images,
                     const VertexColourOptions& options, TriangleMesh* mesh,
                     VertexColourSummary* summary) {
  const auto start = std::chrono::steady_clock::now();
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  RequireValidMesh(*mesh, "the mesh to colour");
  Require(!images.empty(), "colour from views: no images given");
  const std::vector<Eigen::Vector3f> normals = ComputeVertexNormals(*mesh);
  std::vector<VertexCandidates> candidates(mesh->vertices.size());
  Progress progress("colour vertices", long(images.size()));
  for (const auto& [image_id, bgr] : images) {
    Require(reconstruction.HasImage(image_id), "colour from views: image id ",
            image_id, " is not in the reconstruction");
    const Image& image = reconstruction.image(image_id);
    const Camera& camera = reconstruction.camera(image.camera_id);
    Require(bgr.type() == CV_8UC3 && bgr.cols == camera.width &&
                bgr.rows == camera.height,
            "colour from views: image ", image.name, " is ", bgr.cols, "x",
            bgr.rows, " (type ", bgr.type(), "), its camera ", camera.camera_id,
            " is ", camera.width, "x", camera.height,
            "; give the 8-bit colour images the poses were estimated on");
    ColourOneView(camera, image, bgr, options, normals, *mesh, &candidates);
    progress.Advance();
  }
  progress.Finish();
  mesh->colors.assign(mesh->vertices.size(), Vector3ub(128, 128, 128));
  std::vector<char> coloured(mesh->vertices.size(), 0);
  VertexColourSummary s;
  s.source = "views";
  s.views_used = images.size();
  for (size_t i = 0; i < candidates.size(); ++i) {
    const VertexCandidates& c = candidates[i];
    float total = 0.0f;
    Eigen::Vector3f rgb = Eigen::Vector3f::Zero();
    for (int k = 0; k < c.count; ++k) {
      total += c.best[k].weight;
      rgb += c.best[k].weight * c.best[k].rgb;
    }
    if (total <= 0.0f) continue;
    rgb = (rgb / total).array().round().min(255.0f).max(0.0f);
    mesh->colors[i] = rgb.cast<uint8_t>();
    coloured[i] = 1;
    ++s.coloured_vertices;
  }
  s.uncoloured_vertices = FillUncoloured(coloured, mesh);
  s.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  if (summary) *summary = s;
}

void ColourFromCloud(const PointCloud& cloud, TriangleMesh* mesh,
                     VertexColourSummary* summary) {
  const auto start = std::chrono::steady_clock::now();
  Require(cloud.HasColors() && cloud.colors.size() == cloud.size(),
          "colour from the cloud: the cloud has no colours");
  const CloudSearch search(cloud.points);
  std::vector<int> nearest;
  std::vector<float> distances;
  search.Nearest(mesh->vertices, &nearest, &distances);
  mesh->colors.resize(mesh->vertices.size());
  for (size_t i = 0; i < nearest.size(); ++i)
    mesh->colors[i] = cloud.colors[nearest[i]];
  VertexColourSummary s;
  s.source = "cloud";
  s.coloured_vertices = mesh->vertices.size();
  s.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  if (summary) *summary = s;
}

}  // namespace ento3d
