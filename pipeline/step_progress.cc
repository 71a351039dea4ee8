#include "pipeline/step_progress.h"

#include <cctype>
#include <fstream>

namespace ento3d {
namespace {

bool IsDigit(char c) { return std::isdigit(static_cast<unsigned char>(c)); }

// The first "DONE/TOTAL" (digits on both sides of a slash) in the line.
// Hand-written: std::regex costs more to compile than the rest of the file.
bool FindCount(const std::string& line, double* done, double* total) {
  for (size_t slash = line.find('/'); slash != std::string::npos;
       slash = line.find('/', slash + 1)) {
    size_t begin = slash;
    while (begin > 0 && IsDigit(line[begin - 1])) --begin;
    size_t end = slash + 1;
    while (end < line.size() && IsDigit(line[end])) ++end;
    if (begin == slash || end == slash + 1) continue;
    if (done) *done = std::stod(line.substr(begin, slash - begin));
    if (total) *total = std::stod(line.substr(slash + 1, end - slash - 1));
    return true;
  }
  return false;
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
    if (FindCount(line, nullptr, nullptr) &&
        (line.find('%') != std::string::npos ||
         line.find(" done in ") != std::string::npos))
      return line;
    if (begin == 0) break;
    end = begin - 1;
  }
  return "";
}

double ProgressFraction(const std::string& line) {
  double done = 0, total = 0;
  if (!FindCount(line, &done, &total) || total <= 0) return -1.0;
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
