// Helpers for unit tests only (not linked into the library).
#pragma once

#include <filesystem>
#include <string>

#ifndef ENTO3D_TEST_TMP_DIR
#define ENTO3D_TEST_TMP_DIR "/tmp/ento3d_test"
#endif

namespace ento3d::testing {

// A fresh, empty folder for one test: <build>/test_tmp/<name>.
inline std::filesystem::path FreshTempDir(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::path(ENTO3D_TEST_TMP_DIR) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// Names of the files in a folder, for "nothing else was left behind" checks.
inline size_t CountFiles(const std::filesystem::path& dir) {
  size_t count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    (void)entry;
    ++count;
  }
  return count;
}

}  // namespace ento3d::testing
