#include "viewer/report_page.h"

#include "viewer/report_html.h"

namespace ento3d {
namespace {

constexpr const char* kStyle = R"(
body { font: 14px/1.4 system-ui, sans-serif; margin: 0 2em 4em; color: #222; }
h1 { font-size: 1.5em; margin-bottom: 0; } h2 { border-bottom: 1px solid #ccc; }
.subtitle { color: #666; margin-top: 0.2em; }
nav a { margin-right: 1em; }
.gallery { display: flex; flex-wrap: wrap; gap: 6px; }
figure { margin: 0; } figcaption { font-size: 11px; color: #666; }
img { display: block; max-width: 100%; }
table { border-collapse: collapse; } td, th { padding: 2px 8px; text-align: left; }
tr:nth-child(even) { background: #f4f4f4; } table.kv th { font-weight: normal; color: #555; }
.note { color: #a60; }
#viewer { position: relative; width: 100%; max-width: 960px; height: 540px; background: #1d2024; }
#viewer-canvas { width: 100%; height: 100%; display: block; }
#viewer-layers { position: absolute; top: 6px; left: 8px; color: #eee; font-size: 12px; }
#viewer-status { position: absolute; bottom: 6px; left: 8px; color: #aaa; font-size: 12px; }
)";

}  // namespace

std::string ViewerMarkup() {
  return R"(<div id="viewer"><canvas id="viewer-canvas"></canvas>
<div id="viewer-layers">
<label><input type="checkbox" id="layer-mesh" checked> mesh</label>
<label><input type="checkbox" id="layer-cloud"> cloud</label>
<label><input type="checkbox" id="layer-before" checked> cameras before</label>
<label><input type="checkbox" id="layer-after" checked> cameras after</label>
</div><div id="viewer-status">loading the viewer...</div></div>
<p>Drag to rotate, right-drag to pan, scroll to zoom. Units: mm.</p>
)";
}

std::string RenderReportPage(const ReportPage& page) {
  std::string html =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta "
      "charset=\"utf-8\">\n<link rel=\"icon\" href=\"data:,\">\n<title>" +
      HtmlEscape(page.title) + "</title>\n<style>" + kStyle +
      "</style></head><body>\n<h1>" + HtmlEscape(page.title) +
      "</h1><p class=\"subtitle\">" + HtmlEscape(page.subtitle) +
      "</p>\n<nav><a href=\"#viewer-section\">3D</a><a "
      "href=\"#measurements-section\">measurements</a><a "
      "href=\"#steps-section\">steps</a><a "
      "href=\"#views-section\">views</a><a href=\"#masks-section\">masks</a><a "
      "href=\"#stack-section\">focus stack</a><a "
      "href=\"#poses-section\">poses</a><a "
      "href=\"#reprojection-section\">reprojection</a><a "
      "href=\"#depth-section\">depth</a></nav>\n";
  html += page.body;
  html += "<script id=\"ento3d-data\" type=\"application/json\">" +
          ScriptSafe(page.data_json) + "</script>\n";
  if (page.viewer_js.empty()) {
    html +=
        "<script>document.getElementById('viewer-status').textContent = "
        "'3D viewer not available: this ento3d was built without its "
        "viewer bundle (run scripts/setup and rebuild).';</script>\n";
  } else {
    html += "<script>" + ScriptSafe(page.viewer_js) + "</script>\n";
  }
  return html + "</body></html>\n";
}

}  // namespace ento3d
