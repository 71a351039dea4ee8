#include "batch/collection.h"

#include <algorithm>
#include <fstream>

#include "core/error.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

std::string Trim(const std::string& s) {
  const size_t begin = s.find_first_not_of(" \t\r");
  if (begin == std::string::npos) return "";
  const size_t end = s.find_last_not_of(" \t\r");
  return s.substr(begin, end - begin + 1);
}

}  // namespace

bool IsSpecimenFolder(const fs::path& folder) {
  std::error_code ec;
  return fs::is_regular_file(folder / "rig.yaml", ec) ||
         fs::is_directory(folder / "images", ec) ||
         fs::is_directory(folder / "raw", ec);
}

std::vector<SpecimenFolder> FindSpecimens(const fs::path& collection) {
  std::error_code ec;
  Require<FileError>(fs::exists(collection, ec), collection.string(),
                     ": no such collection folder or list file");
  std::vector<SpecimenFolder> specimens;
  if (fs::is_directory(collection, ec)) {
    for (const auto& entry : fs::directory_iterator(collection)) {
      const std::string name = entry.path().filename().string();
      if (!entry.is_directory() || name.empty() || name[0] == '.') continue;
      if (!IsSpecimenFolder(entry.path())) continue;
      specimens.push_back({name, fs::absolute(entry.path())});
    }
  } else {
    std::ifstream in(collection);
    Require<FileError>(static_cast<bool>(in), collection.string(),
                       ": cannot read the specimen list");
    const fs::path base = fs::absolute(collection).parent_path();
    std::string line;
    int line_number = 0;
    while (std::getline(in, line)) {
      ++line_number;
      line = Trim(line);
      if (line.empty() || line[0] == '#') continue;
      fs::path path = line;
      if (path.is_relative()) path = base / path;
      path = path.lexically_normal();
      if (!path.has_filename()) path = path.parent_path();
      Require<FileError>(fs::is_directory(path, ec) && IsSpecimenFolder(path),
                         collection.string(), ":", line_number, ": ",
                         path.string(),
                         " is not a specimen folder (no rig.yaml, images/ or "
                         "raw/); fix or remove the line");
      specimens.push_back({path.filename().string(), path});
    }
  }
  std::sort(specimens.begin(), specimens.end(),
            [](const SpecimenFolder& a, const SpecimenFolder& b) {
              return a.name < b.name;
            });
  for (size_t i = 1; i < specimens.size(); ++i) {
    Require<FileError>(
        specimens[i].name != specimens[i - 1].name, collection.string(),
        ": two specimens are named \"", specimens[i].name, "\" (",
        specimens[i - 1].path.string(), " and ", specimens[i].path.string(),
        "); rename one so logs and status stay unambiguous");
  }
  return specimens;
}

fs::path BatchStateFolder(const fs::path& collection) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(collection);
  if (fs::is_directory(absolute, ec)) return absolute / ".ento3d-batch";
  return absolute.parent_path() / ".ento3d-batch";
}

}  // namespace ento3d
