// Reconnection of a sequence whose file order is not its spatial order, on
// real photographs (skips without ../shared/datasets; a binary of its own
// so that the skip hides no other test).
#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>

#include "core/camera.h"
#include "sfm/sequence_sfm.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

fs::path Folder(const std::string& name) {
  const fs::path folder =
      fs::path(ENTO3D_TEST_TMP_DIR) / "sequence_reconnect" / name;
  fs::remove_all(folder);
  fs::create_directories(folder);
  return folder;
}

// Kermit's 11 photographs with the halves of the sequence swapped in file
// order (6..10 then 0..5): nearby files are not all nearby views.
TEST(SequenceSfmTest, ImagesShotOutOfOrderAreReconnected) {
  const fs::path kermit = fs::path(ENTO3D_DATASETS_DIR) / "sfm" / "kermit";
  if (!fs::exists(kermit / "kermit000.jpg")) {
    GTEST_SKIP() << "datasets absent: " << kermit;
  }
  const fs::path folder = Folder("out_of_order");
  std::vector<fs::path> files;
  int i = 0;
  for (int k : {6, 7, 8, 9, 10, 0, 1, 2, 3, 4, 5}) {
    char from[32], to[32];
    std::snprintf(from, sizeof(from), "kermit%03d.jpg", k);
    std::snprintf(to, sizeof(to), "seq%02d.jpg", i++);
    fs::copy_file(kermit / from, folder / to);
    files.push_back(folder / to);
  }
  const Camera camera =
      Camera::FromFocalLength(CameraModelId::kSimpleRadial, 660, 640, 480);
  auto registered = [&](int reconnect_partners) {
    SequenceSfmOptions options;
    options.reconnect_partners = reconnect_partners;
    // Matched in file order only, so that reconnection alone joins them.
    options.pairs.preselect_partners = 0;
    // A window narrower than the swapped halves (11 images: the default
    // of 10 would match every pair in file order already).
    options.pairs.window = 4;
    const SequenceSfmSummary summary =
        RunSequenceSfm(files, folder, &camera, options);
    size_t images = 0;
    for (const SfmPart& part : summary.sfm.parts)
      images += part.reconstruction.images().size();
    return images;
  };
  const size_t in_file_order = registered(0);
  const size_t reconnected = registered(6);
  std::printf("registered: %zu in file order, %zu reconnected\n", in_file_order,
              reconnected);
  EXPECT_LT(in_file_order, files.size());
  EXPECT_EQ(reconnected, files.size());
}

}  // namespace
}  // namespace ento3d
