#include "core/rig_config_io.h"

#include <charconv>
#include <cstring>
#include <functional>
#include <map>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "core/atomic_file.h"
#include "core/error.h"

namespace ento3d {
namespace {

// Reads typed values from a YAML map, remembering which keys were consumed
// so that leftovers can be reported as unknown.
class SectionReader {
 public:
  SectionReader(const YAML::Node& node, std::string section,
                const std::string& source)
      : node_(node), section_(std::move(section)), source_(source) {
    if (!node_.IsMap()) Fail(node_, "must be a mapping of keys to values");
  }

  template <typename T>
  void Scalar(const char* key, T* value) {
    const YAML::Node child = Take(key);
    if (!child) return;
    *value = Convert<T>(child, key);
  }

  void Vector(const char* key, std::vector<double>* value) {
    const YAML::Node child = Take(key);
    if (!child) return;
    if (!child.IsSequence())
      Fail(child, StrCat(key, ": expected a list of numbers"));
    value->clear();
    for (const YAML::Node& item : child)
      value->push_back(Convert<double>(item, key));
  }

  template <int N>
  void Fixed(const char* key, Eigen::Matrix<double, N, 1>* value) {
    std::vector<double> values;
    const YAML::Node child = node_[key];
    Vector(key, &values);
    if (!child) return;
    if (static_cast<int>(values.size()) != N) {
      Fail(child, StrCat(key, ": expected a list of ", N, " numbers, got ",
                         values.size()));
    }
    for (int i = 0; i < N; ++i) (*value)(i) = values[i];
  }

  // A nested section (null when absent); marks the key as known.
  YAML::Node Child(const char* key) { return Take(key); }

  // Throws for the first key that nobody read.
  void RejectUnknownKeys() const {
    for (const auto& entry : node_) {
      const std::string key = entry.first.as<std::string>();
      if (!taken_.count(key)) {
        Fail(entry.first, StrCat("unknown key '", key, "'", KnownKeysHint()));
      }
    }
  }

 private:
  YAML::Node Take(const char* key) {
    taken_[key] = true;
    return node_[key];
  }

  std::string KnownKeysHint() const {
    std::string hint = " (known keys:";
    for (const auto& [key, unused] : taken_) hint += " " + key;
    return hint + ")";
  }

  template <typename T>
  T Convert(const YAML::Node& node, const char* key) const {
    if (!node.IsScalar()) Fail(node, StrCat(key, ": expected a single value"));
    try {
      return node.as<T>();
    } catch (const YAML::Exception&) {
      const char* expected = std::is_same<T, std::string>::value ? "text"
                             : std::is_integral<T>::value ? "a whole number"
                                                          : "a number";
      Fail(node,
           StrCat(key, ": expected ", expected, ", got '", node.Scalar(), "'"));
    }
    return T();
  }

  [[noreturn]] void Fail(const YAML::Node& node,
                         const std::string& what) const {
    const YAML::Mark mark = node.Mark();
    const std::string where =
        mark.line >= 0 ? StrCat(":", mark.line + 1) : std::string();
    throw FormatError(StrCat(source_, where, ": ",
                             section_.empty() ? "" : section_ + ".", what));
  }

  YAML::Node node_;
  std::string section_;
  std::string source_;
  std::map<std::string, bool> taken_;
};

void ReadCamera(SectionReader& r, RigCamera* c) {
  r.Scalar("model", &c->model);
  r.Scalar("width", &c->width);
  r.Scalar("height", &c->height);
  r.Scalar("focal_length_mm", &c->focal_length_mm);
  r.Scalar("pixel_size_mm", &c->pixel_size_mm);
  r.Fixed<2>("principal_point_offset_px", &c->principal_point_offset_px);
  r.Vector("distortion", &c->distortion);
}

void ReadGeometry(SectionReader& r, RigGeometry* g) {
  r.Scalar("distance_mm", &g->distance_mm);
  r.Scalar("tilt_zero_offset_deg", &g->tilt_zero_offset_deg);
  r.Scalar("tilt_scale", &g->tilt_scale);
  r.Scalar("pan_zero_offset_deg", &g->pan_zero_offset_deg);
  r.Scalar("pan_scale", &g->pan_scale);
  r.Fixed<2>("pan_axis_tilt_deg", &g->pan_axis_tilt_deg);
  r.Fixed<3>("pan_axis_offset_mm", &g->pan_axis_offset_mm);
  r.Fixed<3>("camera_rotation_deg", &g->camera_rotation_deg);
  r.Fixed<2>("camera_offset_mm", &g->camera_offset_mm);
  r.Scalar("rail_step_mm", &g->rail_step_mm);
  r.Fixed<2>("rail_direction_deg", &g->rail_direction_deg);
}

void ReadAcquisition(SectionReader& r, RigAcquisition* a) {
  r.Vector("tilts_deg", &a->tilts_deg);
  r.Scalar("first_pan_deg", &a->first_pan_deg);
  r.Scalar("pan_step_deg", &a->pan_step_deg);
  r.Scalar("pan_count", &a->pan_count);
  r.Scalar("focus_slices", &a->focus_slices);
  r.Scalar("reference_slice", &a->reference_slice);
}

void ReadUncertainty(SectionReader& r, RigUncertainty* u) {
  r.Scalar("rotation_deg", &u->rotation_deg);
  r.Scalar("position_mm", &u->position_mm);
}

// The shortest text that reads back as exactly this double ("0.00822", not
// "0.0082199999999999999"), so that rig.yaml round trips are exact.
std::string Num(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

std::string List(const std::vector<double>& values) {
  std::ostringstream out;
  out << "[";
  for (size_t i = 0; i < values.size(); ++i)
    out << (i ? ", " : "") << Num(values[i]);
  out << "]";
  return out.str();
}

template <int N>
std::string List(const Eigen::Matrix<double, N, 1>& v) {
  return List(std::vector<double>(v.data(), v.data() + N));
}

}  // namespace

RigConfig ParseRigConfig(const std::string& yaml,
                         const std::string& source_name) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::ParserException& e) {
    throw FormatError(StrCat(source_name, ":", e.mark.line + 1,
                             ": YAML syntax error: ", e.msg));
  }
  RigConfig config;
  if (root.IsNull()) return config;  // An empty file means all defaults.
  SectionReader top(root, "", source_name);
  using Reader = std::function<void(SectionReader&)>;
  const std::pair<const char*, Reader> sections[] = {
      {"camera", [&](SectionReader& r) { ReadCamera(r, &config.camera); }},
      {"geometry",
       [&](SectionReader& r) { ReadGeometry(r, &config.geometry); }},
      {"acquisition",
       [&](SectionReader& r) { ReadAcquisition(r, &config.acquisition); }},
      {"uncertainty",
       [&](SectionReader& r) { ReadUncertainty(r, &config.uncertainty); }},
  };
  for (const auto& [name, read] : sections) {
    const YAML::Node node = top.Child(name);
    if (!node || node.IsNull()) continue;
    SectionReader reader(node, name, source_name);
    read(reader);
    reader.RejectUnknownKeys();
  }
  for (const char* foreign : kRigYamlForeignSections) {
    top.Child(foreign);
  }
  top.RejectUnknownKeys();
  std::string error;
  if (!config.Check(&error))
    throw OptionError(StrCat(source_name, ": ", error));
  return config;
}

RigConfig LoadRigConfig(const std::filesystem::path& path) {
  return ParseRigConfig(ReadFileToString(path), path.string());
}

std::string RigConfigToYaml(const RigConfig& config) {
  const RigCamera& c = config.camera;
  const RigGeometry& g = config.geometry;
  const RigAcquisition& a = config.acquisition;
  std::ostringstream out;
  out << "# ento3d rig description. Every key is optional; the defaults are "
         "the\n"
         "# reference rig (Canon 70D, 65 mm macro, 3 tilts x 20 pans).\n"
         "# World frame: millimetres, origin at the centre of rotation, z "
         "along\n"
         "# the pan axis.\n"
         "camera:\n"
      << "  model: " << c.model << "  # COLMAP camera model\n"
      << "  width: " << c.width << "  # pixels\n"
      << "  height: " << c.height << "\n"
      << "  focal_length_mm: " << Num(c.focal_length_mm) << "\n"
      << "  pixel_size_mm: " << Num(c.pixel_size_mm)
      << "  # pixel pitch at this resolution\n"
      << "  principal_point_offset_px: " << List(c.principal_point_offset_px)
      << "  # from the image centre\n"
      << "  distortion: " << List(c.distortion)
      << "  # model parameters after f, cx, cy; [] = none\n"
      << "geometry:\n"
      << "  distance_mm: " << Num(g.distance_mm)
      << "  # rotation centre to camera centre at slice 0\n"
      << "  tilt_zero_offset_deg: " << Num(g.tilt_zero_offset_deg)
      << "  # true tilt = tilt_scale * commanded + offset\n"
      << "  tilt_scale: " << Num(g.tilt_scale) << "\n"
      << "  pan_zero_offset_deg: " << Num(g.pan_zero_offset_deg)
      << "  # true pan = pan_scale * commanded + offset\n"
      << "  pan_scale: " << Num(g.pan_scale) << "\n"
      << "  pan_axis_tilt_deg: " << List(g.pan_axis_tilt_deg)
      << "  # pan axis tilt about the tilt stage's x, y\n"
      << "  pan_axis_offset_mm: " << List(g.pan_axis_offset_mm)
      << "  # pan axis offset from the tilt axis\n"
      << "  camera_rotation_deg: " << List(g.camera_rotation_deg)
      << "  # camera mount error about its x, y, z\n"
      << "  camera_offset_mm: " << List(g.camera_offset_mm)
      << "  # camera centre offset along its x, y\n"
      << "  rail_step_mm: " << Num(g.rail_step_mm)
      << "  # camera travel per focus slice\n"
      << "  rail_direction_deg: " << List(g.rail_direction_deg)
      << "  # rail deviation from the optical axis\n"
      << "acquisition:\n"
      << "  tilts_deg: " << List(a.tilts_deg) << "\n"
      << "  first_pan_deg: " << Num(a.first_pan_deg) << "\n"
      << "  pan_step_deg: " << Num(a.pan_step_deg) << "\n"
      << "  pan_count: " << a.pan_count << "\n"
      << "  focus_slices: " << a.focus_slices << "  # slices per view\n"
      << "  reference_slice: " << a.reference_slice
      << "  # slice the fused images are registered to\n"
      << "uncertainty:  # one standard deviation of the a-priori poses\n"
      << "  rotation_deg: " << Num(config.uncertainty.rotation_deg) << "\n"
      << "  position_mm: " << Num(config.uncertainty.position_mm) << "\n";
  return out.str();
}

void SaveRigConfig(const RigConfig& config, const std::filesystem::path& path) {
  WriteFileAtomically(path, RigConfigToYaml(config));
}

}  // namespace ento3d
