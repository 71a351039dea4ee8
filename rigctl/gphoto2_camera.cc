#include "rigctl/gphoto2_camera.h"

#include <gphoto2/gphoto2.h>

#include <algorithm>
#include <cctype>

#include "core/error.h"
#include "core/logging.h"
#include "rigctl/device_error.h"
#include "rigctl/durable_file.h"

namespace ento3d {
namespace {

// Collects libgphoto2's error messages, which name the camera's own
// complaint ("Canon EOS Capture failed: Perhaps no focus?").
struct ContextText {
  std::string last_error;
};

void OnContextError(GPContext*, const char* text, void* data) {
  static_cast<ContextText*>(data)->last_error = text ? text : "";
}

class Context {
 public:
  Context() : context_(gp_context_new()) {
    gp_context_set_error_func(context_, OnContextError, &text_);
  }
  ~Context() { gp_context_unref(context_); }
  GPContext* get() const { return context_; }
  // gphoto2's text for `result` plus the camera's own, on one line.
  std::string Explain(int result) {
    std::string text = gp_result_as_string(result);
    if (!text_.last_error.empty()) text += ": " + text_.last_error;
    std::replace(text.begin(), text.end(), '\n', ' ');
    text_.last_error.clear();
    return text;
  }

 private:
  GPContext* context_;
  ContextText text_;
};

bool IsTransient(int result) {
  return result == GP_ERROR_CAMERA_BUSY || result == GP_ERROR_TIMEOUT ||
         result == GP_ERROR_IO_READ || result == GP_ERROR_IO_WRITE;
}

std::string Lower(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(c));
  return text;
}

const char kNoCamera[] =
    "no camera found by libgphoto2: connect a gphoto2-supported camera by "
    "USB, switch it on (PTP mode, dial on M) and close programs that claim "
    "it (a desktop's gvfs: gio mount -s gphoto2)";

class Gphoto2Camera : public StillCamera {
 public:
  Gphoto2Camera(const Gphoto2Options& options, const DetectedCamera& which)
      : options_(options), which_(which) {
    gp_camera_new(&camera_);
    CameraAbilitiesList* abilities_list = nullptr;
    gp_abilities_list_new(&abilities_list);
    gp_abilities_list_load(abilities_list, context_.get());
    const int model =
        gp_abilities_list_lookup_model(abilities_list, which.model.c_str());
    if (model >= 0) {
      CameraAbilities abilities;
      gp_abilities_list_get_abilities(abilities_list, model, &abilities);
      gp_camera_set_abilities(camera_, abilities);
    }
    gp_abilities_list_free(abilities_list);
    GPPortInfoList* ports = nullptr;
    gp_port_info_list_new(&ports);
    gp_port_info_list_load(ports);
    const int port = gp_port_info_list_lookup_path(ports, which.port.c_str());
    if (port >= 0) {
      GPPortInfo info;
      gp_port_info_list_get_info(ports, port, &info);
      gp_camera_set_port_info(camera_, info);
    }
    gp_port_info_list_free(ports);
    const int result = gp_camera_init(camera_, context_.get());
    if (result < GP_OK) {
      const std::string why = context_.Explain(result);
      gp_camera_unref(camera_);
      throw DeviceError(StrCat("camera ", Describe(), ": cannot open (", why,
                               "); ", kNoCamera),
                        false);
    }
    Configure({"iso"}, options.iso, "hardware.camera.iso");
    Configure({"shutterspeed", "shutterspeed2"}, options.shutter,
              "hardware.camera.shutter");
    Configure({"aperture", "f-number"}, options.aperture,
              "hardware.camera.aperture");
    Configure({"imageformat", "imagequality"}, options.image_format,
              "hardware.camera.image_format");
  }

  ~Gphoto2Camera() override {
    gp_camera_exit(camera_, context_.get());
    gp_camera_unref(camera_);
  }

  std::string Describe() const override {
    return which_.model + " on " + which_.port;
  }

  std::string Capture(const CaptureRequest& request) override {
    CameraFilePath path{};
    Check(gp_camera_capture(camera_, GP_CAPTURE_IMAGE, &path, context_.get()),
          "capture");
    CameraFile* file = nullptr;
    gp_file_new(&file);
    const int got =
        gp_camera_file_get(camera_, path.folder, path.name, GP_FILE_TYPE_NORMAL,
                           file, context_.get());
    if (got < GP_OK) {
      gp_file_unref(file);
      Check(got, StrCat("download of ", path.folder, "/", path.name).c_str());
    }
    const char* data = nullptr;
    unsigned long size = 0;
    gp_file_get_data_and_size(file, &data, &size);
    const std::string name = path.name;
    const size_t dot = name.rfind('.');
    const std::string extension =
        dot == std::string::npos ? ".jpg" : Lower(name.substr(dot));
    const std::string out = request.stem + extension;
    try {
      WriteFileDurably(request.folder / out, data, size);
    } catch (...) {
      gp_file_unref(file);
      throw;  // the card keeps the picture: nothing is lost
    }
    gp_file_unref(file);
    if (options_.delete_from_card) {
      const int deleted = gp_camera_file_delete(camera_, path.folder, path.name,
                                                context_.get());
      if (deleted < GP_OK) {
        LogWarning("camera: ", path.folder, "/", path.name,
                   " stays on the card (", context_.Explain(deleted), ")");
      }
    }
    return out;
  }

 private:
  void Check(int result, const char* what) {
    if (result >= GP_OK) return;
    throw DeviceError(StrCat("camera ", Describe(), ": ", what, " failed (",
                             context_.Explain(result), ")"),
                      IsTransient(result));
  }

  // Sets the first of `names` the camera offers to `value`.
  void Configure(const std::vector<const char*>& names,
                 const std::string& value, const char* key) {
    if (value.empty()) return;
    for (const char* name : names) {
      CameraWidget* widget = nullptr;
      if (gp_camera_get_single_config(camera_, name, &widget, context_.get()) <
          GP_OK) {
        continue;
      }
      std::string choices;
      bool valid = true;
      CameraWidgetType type;
      gp_widget_get_type(widget, &type);
      if (type != GP_WIDGET_RADIO && type != GP_WIDGET_MENU &&
          type != GP_WIDGET_TEXT) {
        gp_widget_free(widget);  // a range or toggle: not a text value
        continue;
      }
      if (type == GP_WIDGET_RADIO || type == GP_WIDGET_MENU) {
        valid = false;
        for (int i = 0; i < gp_widget_count_choices(widget); ++i) {
          const char* choice = nullptr;
          gp_widget_get_choice(widget, i, &choice);
          choices += StrCat(i ? ", " : "", choice);
          if (value == choice) valid = true;
        }
      }
      if (!valid) {
        gp_widget_free(widget);
        throw DeviceError(
            StrCat(key, " = '", value, "': ", Describe(), " offers ", choices),
            false);
      }
      gp_widget_set_value(widget, value.c_str());
      const int set =
          gp_camera_set_single_config(camera_, name, widget, context_.get());
      gp_widget_free(widget);
      Check(set, StrCat("setting ", name, " to ", value).c_str());
      return;
    }
    LogWarning("camera: ", Describe(), " offers no ", names[0], "; ", key,
               " is left as the camera has it");
  }

  Gphoto2Options options_;
  DetectedCamera which_;
  Context context_;
  ::Camera* camera_ = nullptr;
};

}  // namespace

std::vector<DetectedCamera> DetectGphoto2Cameras() {
  Context context;
  CameraList* list = nullptr;
  gp_list_new(&list);
  std::vector<DetectedCamera> cameras;
  if (gp_camera_autodetect(list, context.get()) >= GP_OK) {
    for (int i = 0; i < gp_list_count(list); ++i) {
      const char* model = nullptr;
      const char* port = nullptr;
      gp_list_get_name(list, i, &model);
      gp_list_get_value(list, i, &port);
      cameras.push_back({model ? model : "", port ? port : ""});
    }
  }
  gp_list_free(list);
  return cameras;
}

std::unique_ptr<StillCamera> OpenGphoto2Camera(const Gphoto2Options& options) {
  const std::vector<DetectedCamera> cameras = DetectGphoto2Cameras();
  if (cameras.empty()) throw DeviceError(kNoCamera, false);
  for (const DetectedCamera& camera : cameras) {
    const bool model_ok =
        options.model.empty() || Lower(camera.model) == Lower(options.model);
    const bool port_ok = options.port.empty() || camera.port == options.port;
    if (model_ok && port_ok)
      return std::make_unique<Gphoto2Camera>(options, camera);
  }
  std::string found;
  for (const DetectedCamera& camera : cameras)
    found +=
        StrCat(found.empty() ? "" : ", ", camera.model, " on ", camera.port);
  throw DeviceError(
      StrCat("no camera matches hardware.camera.model '", options.model,
             "' and port '", options.port, "'; found ", found),
      false);
}

}  // namespace ento3d
