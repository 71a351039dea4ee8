// The report page's frame: styles, the viewer's markup, and the two inlined
// scripts (the data as JSON, the bundled viewer).
#pragma once

#include <string>

namespace ento3d {

struct ReportPage {
  std::string title;
  std::string subtitle;
  std::string body;       // the sections
  std::string data_json;  // read by the viewer (#ento3d-data)
  std::string viewer_js;  // the bundle; "" shows a note instead of the viewer
};

// The viewer's canvas and layer toggles (ids the bundle looks for).
std::string ViewerMarkup();

// The whole page.
std::string RenderReportPage(const ReportPage& page);

}  // namespace ento3d
