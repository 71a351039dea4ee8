#include "cli/simulated_camera.h"

#include <cmath>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "rigctl/durable_file.h"
#include "synth/render_defocus.h"
#include "synth/render_sensor.h"
#include "synth/render_view.h"
#include "synth/scene_noise.h"
#include "synth/scene_specimen.h"

namespace ento3d::cli {
namespace {

class SimulatedCamera : public StillCamera {
 public:
  SimulatedCamera(const RigConfig& rig, const SimulatedCameraOptions& options)
      : rig_(rig), camera_(rig_.MakeCamera()), seed_(options.seed) {
    // The lens focuses at a fixed distance from the camera; the rail's sweep
    // is centred on the rotation centre, as the reference protocol does.
    const RigAcquisition& a = rig.acquisition;
    defocus_.focus_distance_mm =
        rig.geometry.distance_mm -
        0.5 * (a.focus_slices - 1) * rig.geometry.rail_step_mm;
  }

  std::string Capture(const CaptureRequest& request) override {
    // Built at the first shot: a resumed, complete run renders nothing.
    if (!renderer_) {
      renderer_ = std::make_unique<SpecimenRenderer>(
          MakeSpecimen(SpecimenFor(seed_)), RenderOptions{});
    }
    const RigPosition& at = request.position;
    const double slice = at.rail_mm / rig_.config().geometry.rail_step_mm;
    const RenderedView view = renderer_->Render(
        camera_, rig_.CamFromWorld(at.tilt_deg, at.pan_deg, slice));
    const Eigen::Vector3f& bg = renderer_->options().background;
    const cv::Mat image =
        rig_.config().acquisition.focus_slices > 1
            ? ApplyDefocus(view.color, view.depth, camera_.MeanFocalLength(),
                           defocus_, cv::Vec3f(bg.x(), bg.y(), bg.z()))
            : view.color;
    // Noise seeded by the pose, so a retaken shot is the same file.
    const uint32_t noise_seed =
        HashU32(seed_, static_cast<uint32_t>(std::lround(at.tilt_deg * 1000)),
                static_cast<uint32_t>(std::lround(at.pan_deg * 1000)),
                static_cast<uint32_t>(std::lround(at.rail_mm * 1000)));
    std::vector<uchar> png;
    Require<Error>(
        cv::imencode(".png", FinishImage(image, SensorOptions{}, noise_seed),
                     png),
        "simulated camera: PNG encoding failed");
    const std::string name = request.stem + ".png";
    WriteFileDurably(request.folder / name,
                     reinterpret_cast<const char*>(png.data()), png.size());
    return name;
  }

  std::string Describe() const override {
    return StrCat("simulated camera ", camera_.width, "x", camera_.height,
                  " (synth specimen, seed ", seed_, ")");
  }

 private:
  static SpecimenOptions SpecimenFor(uint32_t seed) {
    SpecimenOptions options;
    options.seed = seed;
    return options;
  }

  RigModel rig_;
  Camera camera_;
  uint32_t seed_;
  std::unique_ptr<SpecimenRenderer> renderer_;
  DefocusOptions defocus_;
};

}  // namespace

std::unique_ptr<StillCamera> MakeSimulatedCamera(
    const RigConfig& rig, const SimulatedCameraOptions& options) {
  return std::make_unique<SimulatedCamera>(rig, options);
}

}  // namespace ento3d::cli
