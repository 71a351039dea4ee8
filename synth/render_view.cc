#include "synth/render_view.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "synth/render_shading.h"
#include "synth/scene_noise.h"

namespace ento3d {
namespace {

constexpr int kTileSize = 16;
constexpr int kMaxPrimitives = 64;
constexpr int8_t kNoPrimitive = -1;

bool Fail(std::string* error, const std::string& message) {
  if (error) *error = message;
  return false;
}

}  // namespace

struct SpecimenRenderer::Sample {
  Eigen::Vector3f color = Eigen::Vector3f::Zero();
  float depth = 0;                  // first hit, along the optical axis
  int8_t primitive = kNoPrimitive;  // first hit's primitive
};

struct SpecimenRenderer::ViewSetup {
  const Camera* camera = nullptr;
  Eigen::Matrix3f world_from_cam;
  Eigen::Vector3f centre;         // camera centre in the world
  Eigen::Vector3f lamp;           // head lamp in the world
  float footprint_per_depth = 0;  // mm per pixel per mm of depth
  int tiles_x = 0, tiles_y = 0;
  std::vector<uint64_t> tile_bits;  // primitives overlapping each tile
};

bool RenderOptions::Check(std::string* error) const {
  if (supersampling < 1 || supersampling > 8) {
    return Fail(error, StrCat("render.supersampling = ", supersampling,
                              ": must lie in [1, 8]"));
  }
  if (!(background.minCoeff() >= 0 && background.maxCoeff() <= 1)) {
    return Fail(error, "render.background: each channel must lie in [0, 1]");
  }
  if (!(ambient >= 0 && ambient <= 1)) {
    return Fail(error,
                StrCat("render.ambient = ", ambient, ": must lie in [0, 1]"));
  }
  if (!lamp_in_cam.allFinite()) {
    return Fail(error, "render.lamp_in_cam: must be finite");
  }
  if (!(specular >= 0 && shininess >= 1)) {
    return Fail(error, "render.specular must be >= 0 and shininess >= 1");
  }
  if (max_layers < 1) {
    return Fail(error, StrCat("render.max_layers = ", max_layers,
                              ": must be at least 1"));
  }
  return true;
}

SpecimenRenderer::SpecimenRenderer(const Specimen& specimen,
                                   const RenderOptions& options)
    : specimen_(specimen), options_(options) {
  std::string error;
  if (!options_.Check(&error)) throw OptionError(error);
  Require<OptionError>(
      specimen_.primitives.size() <= static_cast<size_t>(kMaxPrimitives),
      "renderer: ", specimen_.primitives.size(),
      " primitives; at most 64 are supported");
  bvhs_.reserve(specimen_.primitives.size());
  for (const SpecimenPrimitive& p : specimen_.primitives) {
    bvhs_.emplace_back(p.mesh);
  }
}

SpecimenRenderer::~SpecimenRenderer() = default;

std::shared_ptr<const std::vector<Eigen::Vector3f>>
SpecimenRenderer::CentreRays(const Camera& camera) const {
  std::lock_guard<std::mutex> lock(ray_cache_mutex_);
  if (ray_cache_ && ray_cache_camera_.model_id == camera.model_id &&
      ray_cache_camera_.width == camera.width &&
      ray_cache_camera_.height == camera.height &&
      ray_cache_camera_.params == camera.params) {
    return ray_cache_;
  }
  auto rays = std::make_shared<std::vector<Eigen::Vector3f>>(
      static_cast<size_t>(camera.width) * camera.height);
#pragma omp parallel for schedule(static)
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      (*rays)[static_cast<size_t>(y) * camera.width + x] =
          camera.RayFromPixel({x + 0.5, y + 0.5}).cast<float>();
    }
  }
  ray_cache_camera_ = camera;
  ray_cache_ = rays;
  return ray_cache_;
}

void SpecimenRenderer::TraceSample(const ViewSetup& view,
                                   uint64_t primitive_bits,
                                   const Eigen::Vector2d& xy,
                                   const Eigen::Vector3d* ray_in_cam,
                                   Sample* sample) const {
  const Eigen::Vector3f cam_ray =
      ray_in_cam ? ray_in_cam->cast<float>()
                 : view.camera->RayFromPixel(xy).cast<float>();
  // z = 1 in the camera, so the ray parameter is the depth.
  const Eigen::Vector3f dir = view.world_from_cam * cam_ray;
  const Eigen::Vector3f& origin = view.centre;
  const float inf = std::numeric_limits<float>::infinity();
  const SpecimenOptions& so = specimen_.options;
  float transmittance = 1.0f, t_min = 0.0f;
  sample->color.setZero();
  sample->primitive = kNoPrimitive;
  sample->depth = 0;
  for (int layer = 0; layer < options_.max_layers; ++layer) {
    RayHit best, hit;
    best.t = inf;
    int best_primitive = -1;
    for (uint64_t bits = primitive_bits; bits != 0; bits &= bits - 1) {
      const int i = __builtin_ctzll(bits);
      if (bvhs_[i].Intersect(origin, dir, t_min, best.t, &hit)) {
        best = hit;
        best_primitive = i;
      }
    }
    if (best_primitive < 0) break;
    const SpecimenPrimitive& prim = specimen_.primitives[best_primitive];
    const Eigen::Vector3i& f = prim.mesh.faces[best.triangle];
    const Eigen::Vector3f point = origin + best.t * dir;
    Eigen::Vector3f normal =
        ((1 - best.u - best.v) * prim.mesh.normals[f[0]] +
         best.u * prim.mesh.normals[f[1]] + best.v * prim.mesh.normals[f[2]])
            .normalized();
    if (normal.dot(dir) > 0) normal = -normal;  // two-sided (wings)
    if (sample->primitive == kNoPrimitive) {
      sample->primitive = static_cast<int8_t>(best_primitive);
      sample->depth = best.t;
    }
    const float footprint = best.t * view.footprint_per_depth;
    Eigen::Vector3f albedo;
    float opacity = 1.0f;
    if (prim.part == SpecimenPart::kWing) {
      // A ray crosses both faces of the wing's slab: each takes its share
      // so that the two together give the membrane's opacity.
      opacity = 1.0f - std::sqrt(1.0f - WingOpacity(prim, so, point, footprint,
                                                    &albedo));
    } else {
      albedo = SurfaceAlbedo(prim, so, point, footprint);
    }
    const Eigen::Vector3f to_lamp = (view.lamp - point).normalized();
    const float diffuse = std::max(0.0f, normal.dot(to_lamp));
    Eigen::Vector3f shade =
        albedo * (options_.ambient + (1.0f - options_.ambient) * diffuse);
    if (so.glossy && prim.part != SpecimenPart::kWing) {
      const Eigen::Vector3f half =
          (to_lamp + (view.centre - point).normalized()).normalized();
      shade += Eigen::Vector3f::Constant(
          options_.specular *
          std::pow(std::max(0.0f, normal.dot(half)), options_.shininess));
    }
    sample->color += transmittance * opacity * shade;
    transmittance *= 1.0f - opacity;
    if (transmittance < 1e-3f) return;
    // Continue behind a translucent wing (1e-4 mm past it).
    t_min = best.t + 1e-4f;
  }
  sample->color += transmittance * options_.background;
}

cv::Mat RenderedView::DepthOfCoveredPixels() const {
  cv::Mat out = depth.clone();
  for (int y = 0; y < depth.rows; ++y) {
    for (int x = 0; x < depth.cols; ++x) {
      if (depth.at<float>(y, x) > 0 || !(coverage.at<float>(y, x) > 0)) {
        continue;
      }
      float nearest = 0;
      for (int v = std::max(0, y - 1); v <= std::min(depth.rows - 1, y + 1);
           ++v) {
        for (int u = std::max(0, x - 1); u <= std::min(depth.cols - 1, x + 1);
             ++u) {
          const float d = depth.at<float>(v, u);
          if (d > 0 && (nearest == 0 || d < nearest)) nearest = d;
        }
      }
      out.at<float>(y, x) = nearest;
    }
  }
  return out;
}

RenderedView SpecimenRenderer::Render(const Camera& camera,
                                      const Rigid3& cam_from_world,
                                      const Rigid3* lamp_cam_from_world) const {
  camera.CheckOrThrow("render");
  const int width = camera.width, height = camera.height;
  ViewSetup view;
  view.camera = &camera;
  const Eigen::Matrix3d world_from_cam =
      cam_from_world.rotation.toRotationMatrix().transpose();
  view.world_from_cam = world_from_cam.cast<float>();
  const Eigen::Vector3d centre = cam_from_world.Centre();
  view.centre = centre.cast<float>();
  const Rigid3& lamp_mount =
      lamp_cam_from_world ? *lamp_cam_from_world : cam_from_world;
  view.lamp = (lamp_mount.Inverse() * options_.lamp_in_cam.cast<double>())
                  .cast<float>();
  view.footprint_per_depth = static_cast<float>(1.0 / camera.MeanFocalLength());

  // Bin primitives into tiles by the projected bounds of their vertices
  // (2 px margin: a triangle's interior bulges little under distortion).
  view.tiles_x = (width + kTileSize - 1) / kTileSize;
  view.tiles_y = (height + kTileSize - 1) / kTileSize;
  view.tile_bits.assign(static_cast<size_t>(view.tiles_x) * view.tiles_y, 0);
  const Eigen::Matrix3d rotation = cam_from_world.rotation.toRotationMatrix();
  for (size_t i = 0; i < specimen_.primitives.size(); ++i) {
    double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
    bool behind = false;
    for (const Eigen::Vector3f& v : specimen_.primitives[i].mesh.vertices) {
      const Eigen::Vector3d p =
          rotation * v.cast<double>() + cam_from_world.translation;
      if (p.z() <= 1e-6) {
        behind = true;
        break;
      }
      const Eigen::Vector2d xy = camera.ImgFromCam(p.head<2>() / p.z());
      x0 = std::min(x0, xy.x());
      x1 = std::max(x1, xy.x());
      y0 = std::min(y0, xy.y());
      y1 = std::max(y1, xy.y());
    }
    if (behind) x0 = y0 = -1e9, x1 = y1 = 1e9;
    auto tile = [](double v, int last) {
      return static_cast<int>(std::clamp(std::floor(v / kTileSize), 0.0,
                                         static_cast<double>(last)));
    };
    const int tx0 = tile(x0 - 2, view.tiles_x - 1);
    const int tx1 = tile(x1 + 2, view.tiles_x - 1);
    const int ty0 = tile(y0 - 2, view.tiles_y - 1);
    const int ty1 = tile(y1 + 2, view.tiles_y - 1);
    if (x1 + 2 < 0 || y1 + 2 < 0 || x0 - 2 > width || y0 - 2 > height) {
      continue;  // entirely outside the image
    }
    for (int ty = ty0; ty <= ty1; ++ty) {
      for (int tx = tx0; tx <= tx1; ++tx) {
        view.tile_bits[ty * view.tiles_x + tx] |= uint64_t{1} << i;
      }
    }
  }
  auto bits_at = [&](int x, int y) {
    return view.tile_bits[(y / kTileSize) * view.tiles_x + x / kTileSize];
  };

  // Pass 1: one ray through every pixel centre that a primitive may cover.
  const auto rays = CentreRays(camera);
  const size_t n = static_cast<size_t>(width) * height;
  std::vector<Sample> centres(n);
  long rays_cast = 0;
#pragma omp parallel for schedule(dynamic, 4) reduction(+ : rays_cast)
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      Sample& s = centres[static_cast<size_t>(y) * width + x];
      const uint64_t bits = bits_at(x, y);
      if (bits == 0) {
        s.color = options_.background;
        continue;
      }
      const Eigen::Vector3d ray =
          (*rays)[static_cast<size_t>(y) * width + x].cast<double>();
      TraceSample(view, bits, {x + 0.5, y + 0.5}, &ray, &s);
      ++rays_cast;
    }
  }

  // Pass 2: supersample where the centre samples of the 3 x 3 neighbourhood
  // disagree (silhouettes, part boundaries) and on wings (thin veins).
  RenderedView out;
  out.color.create(height, width, CV_32FC3);
  out.depth = cv::Mat::zeros(height, width, CV_32F);
  out.mask = cv::Mat::zeros(height, width, CV_8U);
  out.labels = cv::Mat::zeros(height, width, CV_8U);
  out.coverage = cv::Mat::zeros(height, width, CV_32F);
  const int ss = options_.supersampling;
#pragma omp parallel for schedule(dynamic, 4) reduction(+ : rays_cast)
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const Sample& c = centres[static_cast<size_t>(y) * width + x];
      const uint64_t bits = bits_at(x, y);
      bool edge = false;
      if (bits != 0 && ss > 1) {
        edge = options_.supersample_all && c.primitive != kNoPrimitive;
        if (c.primitive != kNoPrimitive &&
            specimen_.primitives[c.primitive].part == SpecimenPart::kWing) {
          edge = true;
        }
        for (int dy = -1; dy <= 1 && !edge; ++dy) {
          for (int dx = -1; dx <= 1 && !edge; ++dx) {
            const int xx = std::clamp(x + dx, 0, width - 1);
            const int yy = std::clamp(y + dy, 0, height - 1);
            edge = centres[static_cast<size_t>(yy) * width + xx].primitive !=
                   c.primitive;
          }
        }
      }
      Eigen::Vector3f color = c.color;
      float coverage = c.primitive != kNoPrimitive ? 1.0f : 0.0f;
      float depth = c.depth;
      int8_t primitive = c.primitive;
      if (edge) {
        color.setZero();
        int hits = 0;
        double nearest = std::numeric_limits<double>::infinity();
        Sample s;
        for (int j = 0; j < ss; ++j) {
          for (int i = 0; i < ss; ++i) {
            // Stratified jitter, the same for every run.
            const uint32_t h = HashU32(x, y, j * ss + i, 0x51u);
            const double ox = (i + HashToUnit(h)) / ss;
            const double oy = (j + HashToUnit(HashU32(h, 7))) / ss;
            TraceSample(view, bits, {x + ox, y + oy}, nullptr, &s);
            ++rays_cast;
            color += s.color;
            if (s.primitive == kNoPrimitive) continue;
            ++hits;
            const double r2 = (ox - 0.5) * (ox - 0.5) + (oy - 0.5) * (oy - 0.5);
            if (c.primitive == kNoPrimitive && r2 < nearest) {
              nearest = r2;
              depth = s.depth;
              primitive = s.primitive;
            }
          }
        }
        color /= static_cast<float>(ss * ss);
        coverage = static_cast<float>(hits) / (ss * ss);
      }
      out.color.at<cv::Vec3f>(y, x) = {color.x(), color.y(), color.z()};
      out.coverage.at<float>(y, x) = coverage;
      if (coverage >= 0.5f && primitive != kNoPrimitive) {
        out.mask.at<uint8_t>(y, x) = 255;
        out.depth.at<float>(y, x) = depth;
        out.labels.at<uint8_t>(y, x) =
            static_cast<uint8_t>(specimen_.primitives[primitive].part);
      }
    }
  }
  out.rays = rays_cast;
  return out;
}

}  // namespace ento3d
