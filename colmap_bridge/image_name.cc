#include "colmap_bridge/image_name.h"

#include <sstream>

#include "core/error.h"

namespace fs = std::filesystem;

namespace ento3d {

bool IsSafeImageName(const std::string& name, std::string* reason) {
  if (name.empty()) {
    *reason = "is empty";
    return false;
  }
  if (name.front() == '/') {
    *reason =
        "is an absolute path; names must be relative to the images "
        "folder";
    return false;
  }
  for (const char c : name) {
    if (c == '\\') {
      *reason = "contains a backslash; use '/' between folders";
      return false;
    }
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      *reason = "contains a control character";
      return false;
    }
  }
  std::stringstream parts(name);
  std::string part;
  while (std::getline(parts, part, '/')) {
    if (part == "..") {
      *reason = "contains '..' and would leave the images folder";
      return false;
    }
    if (part.empty() || part == ".") {
      *reason = "has an empty or '.' path component";
      return false;
    }
  }
  if (name.back() == '/') {
    *reason = "ends with '/'";
    return false;
  }
  return true;
}

void CheckImageName(const std::string& name, const std::string& context) {
  std::string reason;
  if (!IsSafeImageName(name, &reason)) {
    throw FormatError(StrCat(context, ": image name \"", name, "\" ", reason));
  }
}

std::vector<std::string> MissingImages(const Reconstruction& reconstruction,
                                       const fs::path& images_dir) {
  std::vector<std::string> missing;
  for (const auto& [id, image] : reconstruction.images()) {
    std::error_code ec;
    if (!fs::is_regular_file(images_dir / image.name, ec)) {
      missing.push_back(image.name);
    }
  }
  return missing;
}

void CheckImagesExist(const Reconstruction& reconstruction,
                      const fs::path& images_dir) {
  const std::vector<std::string> missing =
      MissingImages(reconstruction, images_dir);
  if (missing.empty()) return;
  std::string list;
  for (size_t i = 0; i < missing.size() && i < 5; ++i) {
    list += (i > 0 ? ", " : "") + missing[i];
  }
  if (missing.size() > 5) list += ", ...";
  throw FileError(StrCat(images_dir.string(), ": ", missing.size(), " of ",
                         reconstruction.images().size(),
                         " images of the model are missing (", list,
                         "); point to the folder that holds them"));
}

}  // namespace ento3d
