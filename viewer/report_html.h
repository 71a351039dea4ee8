// Small HTML builders for the report page: escaping, tables from JSON,
// an SVG histogram, inlined pictures.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace ento3d {

// Escapes & < > " for text and attribute values.
std::string HtmlEscape(const std::string& text);

// Makes text safe inside <script>: "</" becomes "<\/".
std::string ScriptSafe(const std::string& text);

// A two-column table (key path, value) of every leaf of a JSON document,
// e.g. "bounding_box.size" -> "[3.1, 1.2, 0.8]"; arrays of numbers stay on
// one row. `id` is the table's id attribute. Throws FormatError naming
// `source` when the text is not JSON.
std::string JsonToTable(const std::string& json_text, const std::string& id,
                        const std::string& source);

// An SVG histogram of `values` in `bins` bins, with the median marked.
std::string SvgHistogram(const std::vector<double>& values, int bins,
                         const std::string& unit);

// An <img> of the picture as inline JPEG, scaled to `width` pixels wide (0:
// as it is), with `title` as its caption.
std::string InlineImage(const cv::Mat& image, int width, int quality,
                        const std::string& title);

}  // namespace ento3d
