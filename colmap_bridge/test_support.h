// Shared helpers for colmap_bridge's tests (not part of the library).
#pragma once

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>

#include "colmap_bridge/colmap_runner.h"
#include "core/test_util.h"

namespace ento3d::testing {

// True when `colmap` is on PATH; tests that need it GTEST_SKIP otherwise.
inline bool HaveColmap() { return FindExecutable("colmap").has_value(); }

#define ENTO3D_SKIP_WITHOUT_COLMAP()                                        \
  if (!::ento3d::testing::HaveColmap()) {                                   \
    GTEST_SKIP() << "colmap is not on PATH (apt install colmap); skipping " \
                    "the test against the real executable";                 \
  }

// The shared datasets folder, or empty when absent.
inline std::filesystem::path DatasetsDir() {
  const std::filesystem::path dir(ENTO3D_DATASETS_DIR);
  std::error_code ec;
  return std::filesystem::is_directory(dir, ec) ? dir : std::filesystem::path();
}

inline std::string FileBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in),
                     std::istreambuf_iterator<char>());
}

inline void WriteBytes(const std::filesystem::path& path,
                       const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// Runs `colmap step args...` with its log in `dir`; fails the test (with the
// log's tail) when colmap fails.
inline ColmapRunSummary RunColmap(const std::string& step,
                                  const std::vector<std::string>& args,
                                  const std::filesystem::path& dir) {
  const ColmapRunner runner;
  const ColmapRunSummary summary =
      runner.Run(step, args, dir / ("colmap_" + step + ".log"));
  EXPECT_TRUE(summary.ok())
      << "colmap " << step << " exit " << summary.exit_code << " signal "
      << summary.signal << "\n"
      << TailOfFile(summary.log_path, 20);
  return summary;
}

}  // namespace ento3d::testing
