#include "viewer/report_html.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "viewer/base64.h"

namespace ento3d {
namespace {

using nlohmann::json;

bool IsNumberArray(const json& value) {
  return value.is_array() && !value.empty() &&
         std::all_of(value.begin(), value.end(),
                     [](const json& v) { return v.is_number(); });
}

std::string FormatLeaf(const json& value) {
  if (value.is_string()) return value.get<std::string>();
  if (value.is_number_float()) {
    char text[32];
    std::snprintf(text, sizeof(text), "%.4g", value.get<double>());
    return text;
  }
  if (IsNumberArray(value)) {
    std::string text = "[";
    for (size_t i = 0; i < value.size(); ++i)
      text += (i ? ", " : "") + FormatLeaf(value[i]);
    return text + "]";
  }
  return value.dump();
}

void Flatten(const json& value, const std::string& path,
             std::vector<std::pair<std::string, std::string>>* rows) {
  if (value.is_object() && !value.empty()) {
    for (const auto& [key, child] : value.items())
      Flatten(child, path.empty() ? key : path + "." + key, rows);
  } else if (value.is_array() && !value.empty() && !IsNumberArray(value)) {
    for (size_t i = 0; i < value.size(); ++i)
      Flatten(value[i], path + "[" + std::to_string(i) + "]", rows);
  } else {
    rows->emplace_back(path, FormatLeaf(value));
  }
}

}  // namespace

std::string HtmlEscape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string ScriptSafe(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size(); ++i) {
    out += text[i];
    if (text[i] == '<' && i + 1 < text.size() && text[i + 1] == '/')
      out += '\\';
  }
  return out;
}

std::string JsonToTable(const std::string& json_text, const std::string& id,
                        const std::string& source) {
  json document;
  try {
    document = json::parse(json_text);
  } catch (const json::exception& e) {
    throw FormatError(StrCat(source, ": not JSON (", e.what(), ")"));
  }
  std::vector<std::pair<std::string, std::string>> rows;
  Flatten(document, "", &rows);
  std::string html = "<table id=\"" + HtmlEscape(id) + "\" class=\"kv\">\n";
  for (const auto& [key, value] : rows)
    html += "<tr><th>" + HtmlEscape(key) + "</th><td>" + HtmlEscape(value) +
            "</td></tr>\n";
  return html + "</table>\n";
}

std::string SvgHistogram(const std::vector<double>& values, int bins,
                         const std::string& unit) {
  if (values.empty() || bins < 1) return "<p>No values.</p>";
  std::vector<double> sorted = values;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[sorted.size() / 2];
  // The top 1% would stretch the axis; they go into the last bin.
  const double top = std::max(sorted[(sorted.size() - 1) * 99 / 100], 1e-9);
  std::vector<int> counts(bins, 0);
  for (const double v : values)
    ++counts[std::min(bins - 1, static_cast<int>(v / top * bins))];
  const int highest = *std::max_element(counts.begin(), counts.end());
  constexpr int kWidth = 480, kHeight = 160, kBase = 140;
  std::string svg = StrCat("<svg class=\"hist\" width=\"", kWidth,
                           "\" height=\"", kHeight + 20, "\" viewBox=\"0 0 ",
                           kWidth, " ", kHeight + 20, "\">");
  const double bar = static_cast<double>(kWidth) / bins;
  for (int b = 0; b < bins; ++b) {
    const double h = highest > 0 ? 130.0 * counts[b] / highest : 0.0;
    char rect[160];
    std::snprintf(rect, sizeof(rect),
                  "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" "
                  "fill=\"#4a7ab5\"/>",
                  b * bar, kBase - h, std::max(bar - 1.0, 0.5), h);
    svg += rect;
  }
  char labels[400];
  std::snprintf(labels, sizeof(labels),
                "<line x1=\"%.1f\" y1=\"0\" x2=\"%.1f\" y2=\"%d\" "
                "stroke=\"#c33\"/><text x=\"0\" y=\"%d\">0</text>"
                "<text x=\"%d\" y=\"%d\" text-anchor=\"end\">%.3g %s</text>"
                "<text x=\"%.1f\" y=\"12\" fill=\"#c33\"> median %.3g</text>",
                median / top * kWidth, median / top * kWidth, kBase, kBase + 16,
                kWidth, kBase + 16, top, unit.c_str(), median / top * kWidth,
                median);
  return svg + labels + "</svg>";
}

std::string InlineImage(const cv::Mat& image, int width, int quality,
                        const std::string& title) {
  cv::Mat shown = image;
  if (width > 0 && image.cols > width) {
    const int height = std::max(1, image.rows * width / image.cols);
    cv::resize(image, shown, cv::Size(width, height), 0, 0, cv::INTER_AREA);
  }
  if (shown.depth() != CV_8U) {
    cv::Mat scaled;
    shown.convertTo(scaled, CV_8U, shown.depth() == CV_16U ? 1.0 / 257 : 1.0);
    shown = scaled;
  }
  std::vector<unsigned char> jpeg;
  cv::imencode(".jpg", shown, jpeg, {cv::IMWRITE_JPEG_QUALITY, quality});
  return "<figure><img src=\"data:image/jpeg;base64," + Base64Encode(jpeg) +
         "\" alt=\"" + HtmlEscape(title) + "\"><figcaption>" +
         HtmlEscape(title) + "</figcaption></figure>";
}

}  // namespace ento3d
