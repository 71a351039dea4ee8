#include "pipeline/step_stamp.h"

#include <gtest/gtest.h>

#include <fstream>
#include <thread>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/test_util.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

StepStamp MakeStamp(const fs::path& dir) {
  StepStamp stamp;
  stamp.step = "mesh";
  stamp.version = "1.0";
  stamp.commands = {{"mesh", dir.string(), "--voxel", "0.1"}};
  stamp.inputs = FingerprintPaths(dir, {"dense"});
  stamp.outputs = FingerprintPaths(dir, {"mesh/mesh.ply"});
  stamp.digests["rig"] = TextDigest("tilt: 3");
  return stamp;
}

TEST(StepStamp, FingerprintsFilesUnderFoldersAndIgnoresTemporaries) {
  const fs::path dir = testing::FreshTempDir("stamp_prints");
  WriteFileAtomically(dir / "dense" / "fused.ply", "abc");
  WriteFileAtomically(dir / "dense" / "depth" / "v1.pfm", "12345");
  WriteFileAtomically(dir / "dense" / "x.tmp-12-0.ply", "partial");
  const Fingerprints prints = FingerprintPaths(dir, {"dense", "missing"});
  ASSERT_EQ(prints.size(), 2u);
  EXPECT_EQ(prints.at("dense/fused.ply").size, 3u);
  EXPECT_EQ(prints.at("dense/depth/v1.pfm").size, 5u);
}

TEST(StepStamp, MatchesUntilAnInputOutputOptionOrVersionChanges) {
  const fs::path dir = testing::FreshTempDir("stamp_match");
  WriteFileAtomically(dir / "dense" / "fused.ply", "abc");
  WriteFileAtomically(dir / "mesh" / "mesh.ply", "mesh");
  const StepStamp stamp = MakeStamp(dir);
  EXPECT_EQ(StampMismatch(stamp, MakeStamp(dir)), "");

  StepStamp other = MakeStamp(dir);
  other.version = "1.1";
  EXPECT_NE(StampMismatch(stamp, other).find("1.1"), std::string::npos);
  other = MakeStamp(dir);
  other.commands[0][3] = "0.2";
  EXPECT_EQ(StampMismatch(stamp, other), "its options changed");
  other = MakeStamp(dir);
  other.digests["rig"] = TextDigest("tilt: 4");
  EXPECT_EQ(StampMismatch(stamp, other), "the rig changed");

  WriteFileAtomically(dir / "dense" / "fused.ply", "abcd");
  EXPECT_NE(StampMismatch(stamp, MakeStamp(dir)).find("dense/fused.ply"),
            std::string::npos);
  const StepStamp fresh = MakeStamp(dir);
  fs::remove(dir / "mesh" / "mesh.ply");
  EXPECT_EQ(StampMismatch(fresh, MakeStamp(dir)),
            "output mesh/mesh.ply is gone");
}

TEST(StepStamp, RoundTripsThroughJsonAndRejectsGarbage) {
  const fs::path dir = testing::FreshTempDir("stamp_json");
  WriteFileAtomically(dir / "dense" / "fused.ply", "abc");
  StepStamp stamp = MakeStamp(dir);
  stamp.seconds = 2.5;
  WriteStamp(dir, stamp);
  StepStamp read;
  ASSERT_TRUE(ReadStamp(dir, "mesh", &read));
  EXPECT_EQ(StampMismatch(read, stamp), "");
  EXPECT_DOUBLE_EQ(read.seconds, 2.5);
  EXPECT_FALSE(ReadStamp(dir, "densify", &read));
  WriteFileAtomically(StampPath(dir, "mesh"), "{\"step\": 3}");
  EXPECT_FALSE(ReadStamp(dir, "mesh", &read));
  EXPECT_THROW(StampFromJson("not json", "x.json"), FormatError);
}

TEST(StepStamp, DigestIsStableAndSensitive) {
  EXPECT_EQ(TextDigest(""), "cbf29ce484222325");  // FNV-1a offset basis
  EXPECT_NE(TextDigest("a"), TextDigest("b"));
  EXPECT_EQ(TextDigest("rig").size(), 16u);
}

}  // namespace
}  // namespace ento3d
