#include "stacking/stack_folder.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image_files.h"
#include "core/image_io.h"
#include "core/logging.h"
#include "core/progress.h"
#include "core/rig_config_io.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

void AddFile(std::map<std::string, std::map<int, fs::path>>* views,
             const std::string& view, int slice, const fs::path& file,
             const fs::path& source) {
  Require<FormatError>(slice >= 0 && slice < 1000, source.string(), ": slice ",
                       slice, " of view ", view, " is out of range (0..999)");
  auto [it, inserted] = (*views)[view].emplace(slice, file);
  Require<FormatError>(inserted, source.string(), ": view ", view, " slice ",
                       slice, " is listed twice (", it->second.string(),
                       " and ", file.string(), ")");
}

// NAME_sKK.png (or .jpg, .jpeg, .tif, .tiff; any case): the view NAME and
// the slice KK. Hand-written: std::regex cost more to compile than the rest
// of this file.
bool ParseSliceName(const std::string& name, std::string* view, int* slice) {
  const size_t dot = name.rfind('.');
  if (dot == std::string::npos) return false;
  if (!HasImageExtension(name)) return false;
  size_t digits = dot;
  while (digits > 0 &&
         std::isdigit(static_cast<unsigned char>(name[digits - 1])))
    --digits;
  if (digits == dot || digits < 3 || name[digits - 2] != '_' ||
      std::tolower(static_cast<unsigned char>(name[digits - 1])) != 's') {
    return false;
  }
  *view = name.substr(0, digits - 2);
  // More than 9 digits: out of range, which AddFile reports.
  *slice =
      dot - digits > 9 ? 1000 : std::stoi(name.substr(digits, dot - digits));
  return true;
}

std::map<std::string, std::map<int, fs::path>> FromAcquisition(
    const fs::path& folder) {
  const fs::path path = folder / "acquisition.json";
  json doc;
  try {
    doc = json::parse(ReadFileToString(path));
  } catch (const json::exception& e) {
    throw FormatError(StrCat(path.string(), ": not valid JSON (", e.what(),
                             "); fix or remove it to use raw/ names"));
  }
  Require<FormatError>(doc.contains("records") && doc["records"].is_array(),
                       path.string(), ": expected {\"records\": [...]}");
  std::map<std::string, std::map<int, fs::path>> views;
  int index = 0;
  for (const json& r : doc["records"]) {
    Require<FormatError>(r.is_object() && r.contains("view") &&
                             r["view"].is_string() && r.contains("slice") &&
                             r["slice"].is_number_integer() &&
                             r.contains("file") && r["file"].is_string(),
                         path.string(), ": record ", index,
                         " needs \"view\" (text), \"slice\" (integer) and "
                         "\"file\" (text)");
    AddFile(&views, r["view"].get<std::string>(), r["slice"].get<int>(),
            folder / r["file"].get<std::string>(), path);
    ++index;
  }
  return views;
}

std::map<std::string, std::map<int, fs::path>> FromRawNames(
    const fs::path& folder) {
  const fs::path raw = folder / "raw";
  std::error_code ec;
  Require<FileError>(fs::is_directory(raw, ec), folder.string(),
                     ": neither acquisition.json nor raw/ found; put the "
                     "slices in raw/NAME_sKK.png");
  std::map<std::string, std::map<int, fs::path>> views;
  for (const auto& entry : fs::directory_iterator(raw)) {
    std::string view;
    int slice = 0;
    if (!entry.is_regular_file() ||
        !ParseSliceName(entry.path().filename().string(), &view, &slice)) {
      continue;
    }
    AddFile(&views, view, slice, entry.path(), raw);
  }
  return views;
}

json TransformJson(const cv::Matx23d& m) {
  return json::array({m(0, 0), m(0, 1), m(0, 2), m(1, 0), m(1, 1), m(1, 2)});
}

// Reference slice from rig.yaml when asked to.
int ReferenceSlice(const fs::path& folder, int option) {
  if (option >= 0) return option;
  const fs::path rig = folder / "rig.yaml";
  std::error_code ec;
  if (!fs::exists(rig, ec)) return 0;
  return LoadRigConfig(rig).acquisition.reference_slice;
}

}  // namespace

RailGeometry ReadRailGeometry(const fs::path& folder, const std::string& view,
                              int slices) {
  RailGeometry rail;
  std::error_code ec;
  RigConfig rig;
  const bool have_rig = fs::exists(folder / "rig.yaml", ec);
  if (have_rig) {
    rig = LoadRigConfig(folder / "rig.yaml");
    rail.principal_point_offset_px =
        cv::Point2d(rig.camera.principal_point_offset_px.x(),
                    rig.camera.principal_point_offset_px.y());
  }
  std::vector<double> rail_mm(slices, std::nan(""));
  const fs::path acquisition = folder / "acquisition.json";
  if (fs::exists(acquisition, ec)) {
    try {
      const json doc = json::parse(ReadFileToString(acquisition));
      if (doc.contains("focus_distance_mm") &&
          doc["focus_distance_mm"].is_number()) {
        rail.focus_distance_mm = doc["focus_distance_mm"].get<double>();
      }
      for (const json& r : doc.value("records", json::array())) {
        if (!r.is_object() || r.value("view", "") != view ||
            !r.contains("rail_mm") || !r["rail_mm"].is_number()) {
          continue;
        }
        const int k = r.value("slice", -1);
        if (k >= 0 && k < slices) rail_mm[k] = r["rail_mm"].get<double>();
      }
    } catch (const json::exception&) {
      // FindViewSlices reports a malformed file; no geometry from it.
    }
  }
  for (int k = 0; k < slices; ++k) {
    if (std::isnan(rail_mm[k])) {
      if (!have_rig) return RailGeometry();
      rail_mm[k] = k * rig.geometry.rail_step_mm;
    }
  }
  if (rail.focus_distance_mm <= 0 && have_rig) {
    rail.focus_distance_mm = rig.geometry.distance_mm -
                             0.5 * (slices - 1) * rig.geometry.rail_step_mm;
  }
  if (rail.focus_distance_mm <= 0) return RailGeometry();
  rail.rail_mm = std::move(rail_mm);
  return rail;
}

namespace {

// Transforms per slice index from a few views spread over the plan.
std::vector<SliceFromRef> SharedTransforms(const fs::path& folder,
                                           const std::vector<ViewSlices>& views,
                                           int count, int reference,
                                           const StackFolderOptions& options,
                                           std::vector<std::string>* warnings) {
  std::vector<const ViewSlices*> complete;
  for (const ViewSlices& v : views) {
    const bool all = std::all_of(v.files.begin(), v.files.end(),
                                 [](const fs::path& p) { return !p.empty(); });
    if (all && static_cast<int>(v.files.size()) == count) {
      complete.push_back(&v);
    }
  }
  std::vector<std::vector<SliceFromRef>> estimates;
  const int wanted = std::min<int>(options.reuse_views, complete.size());
  for (int i = 0; i < wanted; ++i) {
    const ViewSlices& v = *complete[i * complete.size() / wanted];
    try {
      cv::Size size;
      const cv::Mat first = ReadImage(v.files[0]);
      const double scale = AlignmentScale(first.cols, options.view.align);
      const std::vector<cv::Mat> grays = LoadAlignmentSlices(
          count, [&](int k) { return k == 0 ? first : ReadImage(v.files[k]); },
          scale, &size);
      AlignOptions align = options.view.align;
      if (!align.rail.Valid(count)) {
        align.rail = ReadRailGeometry(folder, v.name, count);
      }
      estimates.push_back(AlignStackSlices(grays, reference, scale, align));
    } catch (const Error& e) {
      warnings->push_back(StrCat(v.name,
                                 ": not used for the shared "
                                 "transforms: ",
                                 e.what()));
    }
  }
  if (estimates.empty()) return {};
  return MedianTransforms(estimates);
}

}  // namespace

void DescribeOptions(OptionSet<StackFolderOptions>* set) {
  using O = StackFolderOptions;
  set->Add("reference-slice", &O::reference_slice,
           "Slice the fused images are registered to (-1: rig.yaml's "
           "acquisition.reference_slice)")
      .AtLeast(-1);
  set->Add("reuse-transforms", &O::reuse_views,
           "Estimate the per-slice transforms on this many views and reuse "
           "their median for all (same rail steps; much faster); 0 aligns "
           "every view")
      .AtLeast(0);
  set->Include("", &O::view);
}

bool StackFolderOptions::Check(std::string* error) const {
  // The declared ranges of every nested struct; then their checks of
  // several fields.
  if (!CheckDeclaredRanges(*this, error)) return false;
  return view.Check(error);
}

std::vector<ViewSlices> FindViewSlices(const fs::path& folder) {
  std::error_code ec;
  const auto views = fs::exists(folder / "acquisition.json", ec)
                         ? FromAcquisition(folder)
                         : FromRawNames(folder);
  std::vector<ViewSlices> result;
  for (const auto& [name, slices] : views) {
    ViewSlices v;
    v.name = name;
    v.files.resize(slices.rbegin()->first + 1);
    for (const auto& [k, file] : slices) v.files[k] = file;
    result.push_back(std::move(v));
  }
  return result;
}

std::string StackFolderSummary::Report() const {
  std::ostringstream out;
  out << "stack: " << stacked << " of " << views_found << " views stacked";
  if (skipped) out << ", " << skipped << " skipped (images exist; --force)";
  if (failed) out << ", " << failed << " failed";
  out << "; registered to slice " << reference_slice
      << (reused_transforms ? " (shared per-slice transforms)" : "") << "\n";
  if (stacked) {
    out << "time: " << FormatDuration(total_seconds) << " ("
        << FormatDuration(read_seconds) << " reading, "
        << FormatDuration(align_seconds) << " aligning, "
        << FormatDuration(fuse_seconds) << " fusing, "
        << FormatDuration(write_seconds) << " writing), "
        << input_megapixels / std::max(1e-9, total_seconds) << " input MP/s\n";
  }
  for (const std::string& w : warnings) out << "warning: " << w << "\n";
  for (const std::string& e : errors) out << "error: " << e << "\n";
  return out.str();
}

StackFolderSummary StackFolder(const fs::path& folder,
                               const StackFolderOptions& options) {
  std::string error;
  Require<OptionError>(options.Check(&error), "stack: ", error);
  std::error_code ec;
  Require<FileError>(fs::is_directory(folder, ec), folder.string(),
                     ": not a folder; give a specimen folder");
  const Clock::time_point start = Clock::now();
  StackFolderSummary summary;
  summary.reference_slice = ReferenceSlice(folder, options.reference_slice);
  std::vector<ViewSlices> views = FindViewSlices(folder);
  if (!options.views.empty()) {
    std::vector<ViewSlices> chosen;
    for (const std::string& name : options.views) {
      auto it =
          std::find_if(views.begin(), views.end(),
                       [&](const ViewSlices& v) { return v.name == name; });
      if (it == views.end()) {
        summary.errors.push_back(name + ": no slices of this view found");
        ++summary.failed;
      } else {
        chosen.push_back(*it);
      }
    }
    views = chosen;
  }
  summary.views_found = static_cast<int>(views.size()) + summary.failed;
  Require<FileError>(!views.empty() || summary.failed, folder.string(),
                     ": no focus slices found (raw/NAME_sKK.png or "
                     "acquisition.json)");

  std::vector<SliceFromRef> shared;
  if (options.reuse_views > 0 && !views.empty()) {
    std::map<size_t, int> counts;
    for (const ViewSlices& v : views) ++counts[v.files.size()];
    const int count = static_cast<int>(
        std::max_element(counts.begin(), counts.end(), [](auto& a, auto& b) {
          return a.second < b.second;
        })->first);
    if (summary.reference_slice < count) {
      shared = SharedTransforms(folder, views, count, summary.reference_slice,
                                options, &summary.warnings);
    }
    summary.reused_transforms = !shared.empty();
  }

  const fs::path stack_json = folder / "stack.json";
  json doc = {{"views", json::object()}};
  if (fs::exists(stack_json, ec)) {
    try {
      doc = json::parse(ReadFileToString(stack_json));
      if (!doc.contains("views") || !doc["views"].is_object()) {
        doc["views"] = json::object();
      }
    } catch (const json::exception&) {
      summary.warnings.push_back(stack_json.string() +
                                 ": unreadable; its records are replaced");
      doc = {{"views", json::object()}};
    }
  }

  Progress progress("stack views", static_cast<long>(views.size()));
  for (const ViewSlices& v : views) {
    const fs::path image_path = folder / "images" / (v.name + ".png");
    if (!options.force && fs::exists(image_path, ec)) {
      ++summary.skipped;
      summary.skipped_views.push_back(v.name);
      progress.Advance();
      continue;
    }
    try {
      for (size_t k = 0; k < v.files.size(); ++k) {
        Require<FileError>(!v.files[k].empty(), "slice ", k, " of ",
                           v.files.size(), " is missing (e.g. raw/", v.name,
                           "_s", k < 10 ? "0" : "", k,
                           ".png); reshoot it or remove the view's slices");
      }
      cv::Size size;
      const SliceLoader loader = [&](int k) {
        cv::Mat image = ReadImage(v.files[k], ImageReadMode::kColor);
        if (size.area() == 0) size = image.size();
        Require<FormatError>(
            image.size() == size, v.files[k].string(), ": ", image.cols, "x",
            image.rows, " but the view's other slices are ", size.width, "x",
            size.height, "; every slice of a stack must have one size");
        return image;
      };
      StackViewOptions view_options = options.view;
      view_options.reference_slice = summary.reference_slice;
      if (!view_options.align.rail.Valid(static_cast<int>(v.files.size()))) {
        view_options.align.rail =
            ReadRailGeometry(folder, v.name, static_cast<int>(v.files.size()));
      }
      const bool reuse = shared.size() == v.files.size();
      const StackViewResult r =
          StackSlices(static_cast<int>(v.files.size()), loader, view_options,
                      reuse ? &shared : nullptr);
      const Clock::time_point w = Clock::now();
      WriteImage(image_path, r.fusion.image);
      WriteImage(folder / "focus" / (v.name + "_index.png"), r.fusion.index);
      WriteFloatMap(folder / "focus" / (v.name + "_focus.pfm"),
                    r.fusion.focus_ratio);
      // The cleanest slice's distance to the background, in quarter grey
      // levels up to 63.75 (the masks' haze test needs no more).
      const bool clean_map = !r.fusion.cleanest_distance.empty();
      const fs::path clean_path = folder / "focus" / (v.name + "_clean.png");
      if (clean_map) {
        cv::Mat quarters;
        r.fusion.cleanest_distance.convertTo(quarters, CV_8U,
                                             kBackgroundDistanceSteps);
        WriteImage(clean_path, quarters);
      } else {
        fs::remove(clean_path, ec);  // an earlier stack's, now stale
      }
      summary.write_seconds += SecondsSince(w);
      json record = {
          {"image", "images/" + v.name + ".png"},
          {"reference_slice", r.reference_slice},
          {"slices", r.slices},
          {"width", r.size.width},
          {"height", r.size.height},
          {"index_map", "focus/" + v.name + "_index.png"},
          {"focus_map", "focus/" + v.name + "_focus.pfm"},
          {"clean_map", clean_map ? "focus/" + v.name + "_clean.png" : ""},
          {"shared_transforms", reuse},
          {"noise_sigma", r.fusion.noise_sigma},
          {"confident_fraction", r.fusion.confident_fraction},
          // Share of the frame blended from the slices that show
          // the background cleanest (halo suppression; 0: off or
          // no plain background).
          {"halo_suppressed_fraction", r.fusion.background_fraction},
          {"files", json::array()},
          {"slice_from_ref", json::array()},
          {"gain_at_centre", json::array()},
          {"correlation", r.correlations}};
      for (int k = 0; k < r.slices; ++k) {
        record["files"].push_back(
            fs::relative(v.files[k], folder, ec).generic_string());
        record["slice_from_ref"].push_back(TransformJson(r.transforms[k]));
        const cv::Vec3d g = r.gains[k].CentreGain();
        record["gain_at_centre"].push_back({g[0], g[1], g[2]});
      }
      doc["views"][v.name] = record;
      for (const std::string& warning : r.warnings) {
        summary.warnings.push_back(v.name + ": " + warning);
      }
      ++summary.stacked;
      summary.input_megapixels += r.slices * r.size.area() / 1e6;
      summary.read_seconds += r.read_seconds;
      summary.align_seconds += r.align_seconds;
      summary.fuse_seconds += r.fuse_seconds;
    } catch (const Error& e) {
      ++summary.failed;
      summary.errors.push_back(v.name + ": " + e.what());
    }
    progress.Advance();
  }
  progress.Finish();
  if (summary.stacked > 0) {
    doc["reference_slice"] = summary.reference_slice;
    doc["note"] =
        "images/NAME.png is registered to reference_slice of its view: its "
        "pose is the rig's pose at that rail position. slice_from_ref maps a "
        "reference pixel (x, y, 1) to the slice's pixel (2x3, row-major).";
    WriteFileAtomically(stack_json, doc.dump(1) + "\n");
  }
  summary.total_seconds = SecondsSince(start);
  return summary;
}

}  // namespace ento3d
