#include "pipeline/step_progress.h"

#include <fstream>
#include <regex>

namespace ento3d {
namespace {

const std::regex& CountPattern() {
  static const std::regex pattern(R"((\d+)/(\d+))");
  return pattern;
}

}  // namespace

std::string LastProgressLine(const std::string& log_text) {
  size_t end = log_text.size();
  while (end > 0) {
    size_t begin = log_text.find_last_of("\n\r", end - 1);
    begin = begin == std::string::npos ? 0 : begin + 1;
    std::string line = log_text.substr(begin, end - begin);
    while (!line.empty() && (line.back() == ' ' || line.back() == '\t'))
      line.pop_back();
    for (size_t at; (at = line.find("\033[K")) != std::string::npos;)
      line.erase(at, 3);
    if (std::regex_search(line, CountPattern()) &&
        (line.find('%') != std::string::npos ||
         line.find(" done in ") != std::string::npos))
      return line;
    if (begin == 0) break;
    end = begin - 1;
  }
  return "";
}

double ProgressFraction(const std::string& line) {
  std::smatch match;
  if (!std::regex_search(line, match, CountPattern())) return -1.0;
  const double done = std::stod(match[1].str());
  const double total = std::stod(match[2].str());
  if (total <= 0) return -1.0;
  return std::min(1.0, done / total);
}

std::string ReadFileTail(const std::filesystem::path& path, size_t max_bytes) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return "";
  const std::streamoff size = in.tellg();
  const std::streamoff start =
      size > static_cast<std::streamoff>(max_bytes) ? size - max_bytes : 0;
  in.seekg(start);
  std::string text(static_cast<size_t>(size - start), '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<size_t>(in.gcount()));
  return text;
}

}  // namespace ento3d
