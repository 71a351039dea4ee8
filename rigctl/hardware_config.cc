#include "rigctl/hardware_config.h"

#include <map>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "core/atomic_file.h"
#include "core/error.h"

namespace ento3d {
namespace {

// Reads keys of one mapping, then rejects the ones nobody asked for.
class Keys {
 public:
  Keys(const YAML::Node& node, std::string where, const std::string& source)
      : node_(node), where_(std::move(where)), source_(source) {
    if (node_ && !node_.IsNull() && !node_.IsMap())
      Fail(node_, "must be a mapping of keys to values");
  }
  // Throws for the first key nobody read (a typo never falls back to a
  // default).
  void RejectUnknown() const {
    if (!node_.IsMap()) return;
    for (const auto& entry : node_) {
      const std::string key = entry.first.as<std::string>();
      if (!known_.count(key)) {
        std::string hint;
        for (const auto& [k, unused] : known_) hint += " " + k;
        Fail(entry.first,
             "unknown key '" + key + "' (known keys:" + hint + ")");
      }
    }
  }

  template <typename T>
  void Get(const char* key, T* value) {
    const YAML::Node child = Child(key);
    if (!child || child.IsNull()) return;
    if (!child.IsScalar()) Fail(child, std::string(key) + ": expected a value");
    try {
      *value = child.as<T>();
    } catch (const YAML::Exception&) {
      Fail(child, StrCat(key, ": '", child.Scalar(), "' is not ",
                         std::is_same<T, bool>::value       ? "true or false"
                         : std::is_integral<T>::value       ? "a whole number"
                         : std::is_floating_point<T>::value ? "a number"
                                                            : "text"));
    }
  }

  void Axis(const char* key, GrblAxis* axis) {
    Keys keys(Child(key), where_ + key + ".", source_);
    std::string letter(1, axis->letter);
    keys.Get("axis", &letter);
    keys.Get("scale", &axis->scale);
    keys.RejectUnknown();
    if (letter.size() != 1)
      keys.Fail(keys.node_["axis"], "axis: use X, Y or Z");
    axis->letter = static_cast<char>(std::toupper(letter[0]));
  }

  YAML::Node Child(const char* key) {
    known_[key] = true;
    return node_ && node_.IsMap() ? node_[key] : YAML::Node();
  }
  const std::string& where() const { return where_; }

  [[noreturn]] void Fail(const YAML::Node& node,
                         const std::string& what) const {
    const YAML::Mark mark = node.Mark();
    throw FormatError(
        StrCat(source_, mark.line >= 0 ? ":" : "",
               mark.line >= 0 ? std::to_string(mark.line + 1) : "", ": ",
               where_, what));
  }

 private:
  YAML::Node node_;
  std::string where_;
  const std::string& source_;
  std::map<std::string, bool> known_;
};

}  // namespace

bool RunPolicy::Check(std::string* error) const {
  if (max_retries >= 0 && retry_wait_ms >= 0 && settle_ms >= 0) return true;
  if (error)
    *error =
        "hardware.run: max_retries, retry_wait_ms and settle_ms must be "
        ">= 0";
  return false;
}

bool HardwareConfig::Check(std::string* error) const {
  SerialOptions serial_checked = serial;
  if (serial_checked.port.empty()) serial_checked.port = "unset";
  return serial_checked.Check(error) && motion.Check(error) && run.Check(error);
}

HardwareConfig ParseHardwareConfig(const std::string& yaml,
                                   const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::ParserException& e) {
    throw FormatError(
        StrCat(source, ":", e.mark.line + 1, ": YAML syntax error: ", e.msg));
  }
  HardwareConfig config;
  if (!root.IsMap() || !root["hardware"]) return config;
  {
    Keys hardware(root["hardware"], "hardware.", source);
    {
      Keys s(hardware.Child("serial"), "hardware.serial.", source);
      s.Get("port", &config.serial.port);
      s.Get("baud", &config.serial.baud);
      s.Get("transport", &config.serial.transport);
      s.RejectUnknown();
    }
    {
      Keys m(hardware.Child("motion"), "hardware.motion.", source);
      GrblOptions& o = config.motion;
      m.Get("on_connect", &o.on_connect);
      m.Axis("tilt", &o.tilt);
      m.Axis("pan", &o.pan);
      m.Axis("rail", &o.rail);
      m.Get("boot_wait_ms", &o.boot_wait_ms);
      m.Get("reply_timeout_ms", &o.reply_timeout_ms);
      m.Get("move_timeout_s", &o.move_timeout_s);
      m.Get("poll_interval_ms", &o.poll_interval_ms);
      m.Get("position_tolerance", &o.position_tolerance);
      m.RejectUnknown();
    }
    {
      Keys c(hardware.Child("camera"), "hardware.camera.", source);
      Gphoto2Options& o = config.camera;
      c.Get("model", &o.model);
      c.Get("port", &o.port);
      c.Get("iso", &o.iso);
      c.Get("shutter", &o.shutter);
      c.Get("aperture", &o.aperture);
      c.Get("image_format", &o.image_format);
      c.Get("delete_from_card", &o.delete_from_card);
      c.RejectUnknown();
    }
    {
      Keys r(hardware.Child("run"), "hardware.run.", source);
      r.Get("max_retries", &config.run.max_retries);
      r.Get("retry_wait_ms", &config.run.retry_wait_ms);
      r.Get("settle_ms", &config.run.settle_ms);
      r.RejectUnknown();
    }
    hardware.RejectUnknown();
  }
  std::string error;
  if (!config.Check(&error)) throw OptionError(StrCat(source, ": ", error));
  return config;
}

HardwareConfig LoadHardwareConfig(const std::filesystem::path& rig_yaml) {
  return ParseHardwareConfig(ReadFileToString(rig_yaml), rig_yaml.string());
}

std::string HardwareConfigToYaml(const HardwareConfig& c) {
  auto axis = [](const GrblAxis& a) {
    return StrCat("{axis: ", a.letter, ", scale: ", a.scale, "}");
  };
  auto text = [](const std::string& s) { return "\"" + s + "\""; };
  std::ostringstream out;
  out << "hardware:  # read by ento3d acquire (rigctl); see README.md\n"
      << "  serial:\n"
      << "    port: " << text(c.serial.port)
      << "  # /dev/ttyACM0 (ento3d acquire --list-ports)\n"
      << "    baud: " << c.serial.baud << "  # GRBL 1.1: 115200\n"
      << "    transport: " << c.serial.transport
      << "  # auto | libserialport | termios (ptys)\n"
      << "  motion:  # GRBL 1.1; set $100-$102 so 1 unit = 1 degree or mm\n"
      << "    on_connect: " << c.motion.on_connect
      << "  # home ($H) | unlock ($X) | none\n"
      << "    tilt: " << axis(c.motion.tilt)
      << "  # GRBL axis, GRBL units per degree (negative reverses)\n"
      << "    pan: " << axis(c.motion.pan) << "\n"
      << "    rail: " << axis(c.motion.rail) << "  # GRBL units per mm\n"
      << "    boot_wait_ms: " << c.motion.boot_wait_ms
      << "  # an Arduino reboots when the port opens\n"
      << "    reply_timeout_ms: " << c.motion.reply_timeout_ms << "\n"
      << "    move_timeout_s: " << c.motion.move_timeout_s
      << "  # longest move or homing cycle\n"
      << "    poll_interval_ms: " << c.motion.poll_interval_ms
      << "  # `?` status polls while moving\n"
      << "    position_tolerance: " << c.motion.position_tolerance << "\n"
      << "  camera:  # libgphoto2; values as `gphoto2 --get-config NAME` "
         "lists\n"
      << "    model: " << text(c.camera.model)
      << "  # \"Canon EOS 70D\"; empty: the camera found\n"
      << "    port: " << text(c.camera.port)
      << "  # \"usb:001,004\"; empty: any\n"
      << "    iso: " << text(c.camera.iso)
      << "  # empty: as the camera is set\n"
      << "    shutter: " << text(c.camera.shutter) << "  # \"1/10\"\n"
      << "    aperture: " << text(c.camera.aperture) << "  # \"11\"\n"
      << "    image_format: " << text(c.camera.image_format)
      << "  # a JPEG format: ento3d stack reads JPEG, PNG, TIFF\n"
      << "    delete_from_card: "
      << (c.camera.delete_from_card ? "true" : "false")
      << "  # after the file is synced to disk\n"
      << "  run:\n"
      << "    max_retries: " << c.run.max_retries
      << "  # per shot, for transient errors\n"
      << "    retry_wait_ms: " << c.run.retry_wait_ms << "\n"
      << "    settle_ms: " << c.run.settle_ms
      << "  # pause after a move before the shot\n";
  return out.str();
}

}  // namespace ento3d
