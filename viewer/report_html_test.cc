#include "viewer/report_html.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace ento3d {
namespace {

TEST(ReportHtml, EscapesTextAndScripts) {
  EXPECT_EQ(HtmlEscape("a<b>&\"c\""), "a&lt;b&gt;&amp;&quot;c&quot;");
  EXPECT_EQ(ScriptSafe("x = '</script>';"), "x = '<\\/script>';");
}

TEST(ReportHtml, FlattensJsonIntoATable) {
  const std::string table = JsonToTable(
      R"({"units": "mm", "bounding_box": {"size": [3.5, 1.25, 0.5]},
          "principal_axes": [{"length_mm": 4.0}], "volume_mm3": null})",
      "measurements", "m.json");
  EXPECT_NE(table.find("id=\"measurements\""), std::string::npos);
  EXPECT_NE(table.find("<th>bounding_box.size</th><td>[3.5, 1.25, 0.5]</td>"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("<th>principal_axes[0].length_mm</th><td>4</td>"),
            std::string::npos);
  EXPECT_NE(table.find("<th>volume_mm3</th><td>null</td>"), std::string::npos);
  EXPECT_THROW(JsonToTable("{oops", "t", "m.json"), FormatError);
}

TEST(ReportHtml, HistogramMarksTheMedian) {
  const std::string svg = SvgHistogram({0.1, 0.2, 0.3, 0.4, 5.0}, 10, "px");
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("median 0.3"), std::string::npos) << svg;
  EXPECT_EQ(SvgHistogram({}, 10, "px"), "<p>No values.</p>");
}

TEST(ReportHtml, InlinesAScaledJpeg) {
  const cv::Mat image(40, 80, CV_8UC3, cv::Scalar(10, 200, 30));
  const std::string html = InlineImage(image, 20, 80, "v<1>");
  EXPECT_EQ(html.find("<figure><img src=\"data:image/jpeg;base64,/9j/"), 0u);
  EXPECT_NE(html.find("v&lt;1&gt;"), std::string::npos);
}

}  // namespace
}  // namespace ento3d
