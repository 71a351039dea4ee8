#include "viewer/report_writer.h"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <ctime>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/logging.h"
#include "core/ply_io.h"
#include "core/version.h"
#include "viewer/base64.h"
#include "viewer/report_html.h"
#include "viewer/report_page.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace ento3d {
namespace {

std::vector<fs::path> ListImages(const fs::path& dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return files;
  for (auto it = fs::directory_iterator(dir, ec);
       !ec && it != fs::directory_iterator(); it.increment(ec)) {
    const std::string ext = it->path().extension().string();
    if (it->is_regular_file(ec) &&
        (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".tif"))
      files.push_back(it->path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::vector<fs::path> EvenlySpaced(const std::vector<fs::path>& files,
                                   int most) {
  if (most <= 0 || static_cast<int>(files.size()) <= most) return files;
  std::vector<fs::path> kept;
  for (int k = 0; k < most; ++k) kept.push_back(files[k * files.size() / most]);
  return kept;
}

std::string Gallery(const std::vector<fs::path>& files,
                    const ReportOptions& options, int width) {
  std::string html = "<div class=\"gallery\">";
  for (const fs::path& file : files) {
    try {
      html += InlineImage(ReadImage(file, ImageReadMode::kColor), width,
                          options.jpeg_quality, file.stem().string());
    } catch (const Error& e) {
      html += "<p class=\"note\">" + HtmlEscape(e.what()) + "</p>";
    }
  }
  return html + "</div>\n";
}

std::string Note(const std::string& text) {
  return "<p class=\"note\">" + HtmlEscape(text) + "</p>\n";
}

std::string Section(const std::string& id, const std::string& title,
                    const std::string& body) {
  return "<section id=\"" + id + "\"><h2>" + HtmlEscape(title) + "</h2>\n" +
         body + "</section>\n";
}

// A section with a gallery of the pictures in `dir` (evenly spaced, at most
// max_views), or `missing` when there are none; returns how many it shows.
int GallerySection(const fs::path& dir, const std::string& id,
                   const std::string& title, const std::string& missing,
                   const ReportOptions& options, std::string* body) {
  const std::vector<fs::path> files = ListImages(dir);
  const std::vector<fs::path> shown = EvenlySpaced(files, options.max_views);
  *body +=
      Section(id, StrCat(title, " (", files.size(), ")"),
              files.empty() ? Note(missing)
                            : Gallery(shown, options, options.thumbnail_width));
  return static_cast<int>(shown.size());
}

// The first view's focus slices (raw/NAME_sKK.*) and its fused image.
std::string FocusStackSection(const fs::path& folder,
                              const ReportOptions& options) {
  const std::vector<fs::path> raw = ListImages(folder / "raw");
  if (raw.empty())
    return Note("No focus slices in raw/ (the views were given sharp).");
  const std::string first = raw.front().stem().string();
  const size_t cut = first.rfind("_s");
  const std::string view =
      cut == std::string::npos ? first : first.substr(0, cut);
  std::vector<fs::path> slices;
  for (const fs::path& file : raw)
    if (file.stem().string().rfind(view + "_s", 0) == 0) slices.push_back(file);
  std::string html = "<p>View " + HtmlEscape(view) + ": " +
                     std::to_string(slices.size()) +
                     " focus slices, then the fused image.</p>";
  html += Gallery(EvenlySpaced(slices, 8), options, options.thumbnail_width);
  for (const fs::path& fused : ListImages(folder / "images"))
    if (fused.stem().string() == view)
      html += "<p>Fused:</p>" +
              Gallery({fused}, options, 2 * options.thumbnail_width);
  return html;
}

std::string CameraPlot(const ReportInputs& inputs) {
  if (inputs.cameras_before.empty() && inputs.cameras_after.empty())
    return Note("No camera poses (no colmap/sparse/0 or sparse/ model).");
  // Top (x, y) and side (x, z) views of the camera centres.
  double extent = 1e-9;
  for (const auto* cams : {&inputs.cameras_before, &inputs.cameras_after})
    for (const ReportCamera& c : *cams)
      extent = std::max(extent, c.centre.cwiseAbs().maxCoeff());
  std::string svg =
      "<svg class=\"poses\" width=\"640\" height=\"320\" viewBox=\"0 0 640 "
      "320\">"
      "<rect width=\"640\" height=\"320\" fill=\"#fafafa\"/>"
      "<text x=\"8\" y=\"16\">top (x, y)</text>"
      "<text x=\"328\" y=\"16\">side (x, z)</text>";
  auto dots = [&](const std::vector<ReportCamera>& cams, const char* colour,
                  double r) {
    for (const ReportCamera& c : cams) {
      const double s = 140.0 / extent;
      svg += StrCat("<circle cx=\"", 160 + s * c.centre.x(), "\" cy=\"",
                    160 - s * c.centre.y(), "\" r=\"", r, "\" fill=\"", colour,
                    "\"/><circle cx=\"", 480 + s * c.centre.x(), "\" cy=\"",
                    160 - s * c.centre.z(), "\" r=\"", r, "\" fill=\"", colour,
                    "\"/>");
    }
  };
  dots(inputs.cameras_before, "#888", 4);
  dots(inputs.cameras_after, "#c33", 2.5);
  svg += "</svg>";
  std::string html =
      "<p><span style=\"color:#888\">&#9679;</span> before (" +
      HtmlEscape(inputs.before_source) + ", " +
      std::to_string(inputs.cameras_before.size()) +
      " cameras) &nbsp; <span style=\"color:#c33\">&#9679;</span> "
      "after (" +
      HtmlEscape(inputs.after_source) + ", " +
      std::to_string(inputs.cameras_after.size()) +
      " cameras). Also in the 3D viewer above.</p>";
  // How far refinement moved the cameras (matched by name).
  double sum = 0, most = 0;
  int matched = 0;
  for (const ReportCamera& a : inputs.cameras_after)
    for (const ReportCamera& b : inputs.cameras_before)
      if (a.name == b.name) {
        const double d = (a.centre - b.centre).norm();
        sum += d, most = std::max(most, d), ++matched;
      }
  if (matched > 0)
    html += StrCat("<p>Camera centres moved by ", sum / matched,
                   " on average, at most ", most, " (world units, mm).</p>");
  return html + svg;
}

json CamerasJson(const std::vector<ReportCamera>& cameras) {
  json out = json::array();
  for (const ReportCamera& c : cameras)
    out.push_back({c.centre.x(), c.centre.y(), c.centre.z(), c.direction.x(),
                   c.direction.y(), c.direction.z()});
  return out;
}

// The cloud for the viewer: positions (float32) and colours (uint8), base64.
json CloudJson(const fs::path& path, int most, size_t* count) {
  const PointCloud cloud = ReadPlyPointCloud(path);
  const size_t n = cloud.size();
  const size_t keep = most > 0 ? std::min<size_t>(n, most) : n;
  std::vector<float> xyz;
  std::vector<unsigned char> rgb;
  xyz.reserve(3 * keep);
  rgb.reserve(3 * keep);
  for (size_t k = 0; k < keep; ++k) {
    const size_t i = k * n / keep;
    for (int a = 0; a < 3; ++a) xyz.push_back(cloud.points[i][a]);
    for (int a = 0; a < 3; ++a)
      rgb.push_back(cloud.HasColors() ? cloud.colors[i][a] : 200);
  }
  *count = keep;
  return {{"count", keep},
          {"positions",
           Base64Encode(reinterpret_cast<const unsigned char*>(xyz.data()),
                        xyz.size() * sizeof(float))},
          {"colors", Base64Encode(rgb)}};
}

std::string StepsTable(const fs::path& folder) {
  const fs::path path = folder / "logs" / "run.json";
  std::error_code ec;
  if (!fs::exists(path, ec))
    return Note("No logs/run.json (not made by `ento3d run`).");
  const json run = json::parse(ReadFileToString(path), nullptr, false);
  if (run.is_discarded() || !run.contains("steps"))
    return Note(path.string() + " is not readable");
  std::string html =
      "<table id=\"steps\"><tr><th>step</th><th>state</th>"
      "<th>seconds</th><th>note</th></tr>\n";
  double total = 0;
  for (const auto& [name, step] : run["steps"].items()) {
    const double seconds = step.value("seconds", 0.0);
    total += seconds;
    char value[32];
    std::snprintf(value, sizeof(value), "%.1f", seconds);
    html += "<tr><td>" + HtmlEscape(name) + "</td><td>" +
            HtmlEscape(step.value("state", "")) + "</td><td>" + value +
            "</td><td>" + HtmlEscape(step.value("reason", "")) + "</td></tr>\n";
  }
  char value[32];
  std::snprintf(value, sizeof(value), "%.1f", total);
  return html + "<tr><th>total</th><td></td><th>" + value + "</th><td>" +
         "(this run; the report step itself is not yet "
         "counted)</td></tr></table>\n";
}

// The rig refiner's estimate per parameter (sparse/rig_refined.json), and
// whether it was significant enough to be kept.
std::string RigRefinementTable(const fs::path& folder) {
  const fs::path path = folder / "sparse" / "rig_refined.json";
  std::error_code ec;
  if (!fs::exists(path, ec)) return "";
  const json rig = json::parse(ReadFileToString(path), nullptr, false);
  if (rig.is_discarded() || !rig.contains("parameters"))
    return Note(path.string() + " is not readable");
  auto number = [](const json& p, const char* key, const char* format) {
    if (!p.contains(key) || !p[key].is_number()) return std::string("-");
    char text[48];
    std::snprintf(text, sizeof(text), format, p[key].get<double>());
    return std::string(text);
  };
  char largest[32];
  std::snprintf(largest, sizeof(largest), "%.2f",
                rig.value("largest_change_sigmas", 0.0));
  std::string html = StrCat(
      "<p>Rig refiner: the largest change from rig.yaml's values is ", largest,
      " standard deviations; ",
      rig.value("kept_nominal", false)
          ? "not significant, so the nominal rig is kept and the estimate "
            "below discarded."
          : "the estimate is kept.",
      "</p>\n<table id=\"rig-parameters\"><tr><th>parameter</th>"
      "<th>nominal</th><th>estimate</th><th>std dev</th>"
      "<th>change (std dev)</th><th>kept</th></tr>\n");
  for (const json& p : rig["parameters"]) {
    html += "<tr><td>" + HtmlEscape(p.value("name", "")) + "</td><td>" +
            number(p, "nominal", "%.6g") + "</td><td>" +
            number(p, "estimate", "%.6g") + "</td><td>" +
            number(p, "stddev", "%.2g") + "</td><td>" +
            number(p, "change_sigmas", "%.2f") + "</td><td>" +
            number(p, "kept", "%.6g") + "</td></tr>\n";
  }
  return html + "</table>\n";
}

std::string JsonFileTable(const fs::path& path, const std::string& id,
                          const std::string& missing) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return Note(missing);
  return JsonToTable(ReadFileToString(path), id, path.string());
}

}  // namespace

void DescribeOptions(OptionSet<ReportOptions>* set) {
  using O = ReportOptions;
  set->Add("thumbnail-width", &O::thumbnail_width,
           "Width of the view thumbnails, pixels")
      .Range(16, 4096);
  set->Add("max-views", &O::max_views,
           "Most views shown per gallery (evenly spaced)")
      .AtLeast(1);
  set->Add("max-cloud-points", &O::max_cloud_points,
           "Most cloud points sent to the viewer")
      .AtLeast(0);
  set->Add("max-mesh-mb", &O::max_mesh_mb, "Largest mesh.glb inlined, MB")
      .Above(0);
  set->Add("jpeg-quality", &O::jpeg_quality, "JPEG quality of the pictures")
      .Range(1, 100);
  set->Add("viewer-js", &O::viewer_js,
           "The viewer bundle (default: share/ento3d/ento3d_viewer.js beside "
           "bin/, or $ENTO3D_VIEWER_JS)");
}

bool ReportOptions::Check(std::string* error) const {
  return CheckDeclaredRanges(*this, error);
}

std::string ReportSummary::Report() const {
  std::ostringstream out;
  out << "report: wrote " << path.string() << " (" << bytes / 1000
      << " kB): " << views << " views, " << mask_overlays << " mask overlays, "
      << depth_maps << " depth maps, " << cloud_points << " cloud points, "
      << (mesh ? "mesh" : "no mesh") << ", "
      << (viewer ? "3D viewer" : "NO 3D viewer") << "\n";
  for (const std::string& note : notes) out << "  note: " << note << "\n";
  return out.str();
}

fs::path FindViewerBundle() {
  std::error_code ec;
  if (const char* given = std::getenv("ENTO3D_VIEWER_JS"))
    if (fs::is_regular_file(given, ec)) return given;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path beside = self.parent_path().parent_path() / "share" /
                            "ento3d" / "ento3d_viewer.js";
    if (fs::is_regular_file(beside, ec)) return beside;
  }
  return {};
}

ReportSummary WriteReport(const fs::path& folder, const ReportInputs& inputs,
                          const ReportOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw OptionError("report: " + error);
  std::error_code ec;
  Require<FileError>(fs::is_directory(folder, ec), folder.string(),
                     ": not a folder; give a specimen folder");
  ReportSummary summary;
  summary.path = folder / "report" / "index.html";
  ReportPage page;
  page.title = "ento3d report: " + fs::absolute(folder).filename().string();
  const std::time_t now = std::time(nullptr);
  char date[64];
  std::strftime(date, sizeof(date), "%Y-%m-%d %H:%M", std::localtime(&now));
  page.subtitle = StrCat(fs::absolute(folder).string(), " - ento3d ",
                         ENTO3D_VERSION, " - ", date);

  json data = {{"units", "mm"}};
  const fs::path cloud = folder / "dense" / "fused.ply";
  if (fs::exists(cloud, ec)) {
    data["cloud"] =
        CloudJson(cloud, options.max_cloud_points, &summary.cloud_points);
  } else {
    summary.notes.push_back("no dense/fused.ply");
  }
  const fs::path glb = folder / "mesh" / "mesh.glb";
  if (fs::exists(glb, ec) &&
      fs::file_size(glb, ec) <= options.max_mesh_mb * 1e6) {
    data["mesh_glb"] = Base64Encode(ReadFileToString(glb));
    summary.mesh = true;
  } else {
    summary.notes.push_back(fs::exists(glb, ec) ? "mesh.glb over max_mesh_mb"
                                                : "no mesh/mesh.glb");
  }
  data["cameras"] = {{"before", CamerasJson(inputs.cameras_before)},
                     {"after", CamerasJson(inputs.cameras_after)}};
  page.data_json = data.dump();
  const fs::path bundle = options.viewer_js.empty()
                              ? FindViewerBundle()
                              : fs::path(options.viewer_js);
  if (!bundle.empty() && fs::is_regular_file(bundle, ec)) {
    page.viewer_js = ReadFileToString(bundle);
    summary.viewer = true;
  } else {
    summary.notes.push_back(
        "the viewer bundle (share/ento3d/ento3d_viewer.js) was not found: "
        "run scripts/setup (npm ci in viewer/, esbuild) and rebuild");
  }

  std::string& body = page.body;
  body += Section("viewer-section", "Cloud and mesh", ViewerMarkup());
  body += Section(
      "measurements-section", "Measurements",
      JsonFileTable(folder / "mesh" / "measurements.json", "measurements",
                    "No mesh/measurements.json (run `ento3d measure`)."));
  std::string scores;
  for (const char* kind : {"cloud", "mesh"}) {
    const fs::path path = folder / "report" / StrCat("eval_", kind, ".json");
    if (fs::exists(path, ec))
      scores += StrCat("<h3>", kind, "</h3>") +
                JsonToTable(ReadFileToString(path), StrCat("eval-", kind),
                            path.string());
  }
  if (!scores.empty())
    body += Section("scores-section", "Scores against the simulator's truth",
                    scores);
  body += Section("steps-section", "Steps and timings", StepsTable(folder));

  summary.views = GallerySection(folder / "images", "views-section", "Views",
                                 "No images/.", options, &body);
  summary.mask_overlays = GallerySection(
      folder / "report" / "masks", "masks-section", "Masks",
      "No report/masks/ overlays (run `ento3d mask`).", options, &body);
  body += Section("stack-section", "A focus stack",
                  FocusStackSection(folder, options));
  body += Section("poses-section", "Camera poses before and after refinement",
                  CameraPlot(inputs) + RigRefinementTable(folder));
  body += Section("reprojection-section", "Reprojection errors",
                  inputs.reprojection_errors.empty()
                      ? Note("No refined model with observations in sparse/.")
                      : StrCat("<p>", inputs.reprojection_errors.size(),
                               " observations.</p>") +
                            SvgHistogram(inputs.reprojection_errors, 40, "px"));
  summary.depth_maps = GallerySection(
      folder / "dense" / "depth_preview", "depth-section", "Depth maps",
      "No dense/depth_preview/ (run `ento3d densify`).", options, &body);
  const std::string html = RenderReportPage(page);
  WriteFileAtomically(summary.path, html);
  summary.bytes = html.size();
  return summary;
}

}  // namespace ento3d
