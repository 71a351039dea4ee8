#include "core/atomic_file.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/test_util.h"

namespace ento3d {
namespace {

TEST(AtomicFile, WritesAndReplaces) {
  const auto dir = testing::FreshTempDir("atomic_replace");
  WriteFileAtomically(dir / "a.txt", "first");
  WriteFileAtomically(dir / "a.txt", "second");
  EXPECT_EQ(ReadFileToString(dir / "a.txt"), "second");
  EXPECT_EQ(testing::CountFiles(dir), 1u);
}

TEST(AtomicFile, ExceptionLeavesOldContentAndNoTemporary) {
  const auto dir = testing::FreshTempDir("atomic_throw");
  WriteFileAtomically(dir / "a.txt", "keep me");
  EXPECT_THROW(
      WriteAtomically(dir / "a.txt",
                      [](const std::filesystem::path& temporary) {
                        WriteFileAtomically(temporary, "half");
                        throw FormatError("simulated failure mid-write");
                      }),
      FormatError);
  EXPECT_EQ(ReadFileToString(dir / "a.txt"), "keep me");
  EXPECT_EQ(testing::CountFiles(dir), 1u);
}

TEST(AtomicFile, TemporaryKeepsExtensionAndFolder) {
  const auto temporary = TemporaryPathFor("/x/y/image.png");
  EXPECT_EQ(temporary.extension(), ".png");
  EXPECT_EQ(temporary.parent_path(), "/x/y");
  EXPECT_NE(temporary, TemporaryPathFor("/x/y/image.png"));
}

TEST(AtomicFile, CreatesMissingFolders) {
  const auto dir = testing::FreshTempDir("atomic_mkdir");
  WriteFileAtomically(dir / "deep" / "er" / "a.txt", "x");
  EXPECT_EQ(ReadFileToString(dir / "deep" / "er" / "a.txt"), "x");
}

TEST(AtomicFile, ReadErrorsNameTheFile) {
  try {
    ReadFileToString("/no/such/file.txt");
    FAIL();
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("/no/such/file.txt"),
              std::string::npos);
  }
  const auto dir = testing::FreshTempDir("atomic_dir");
  EXPECT_THROW(ReadFileToString(dir), FileError);
}

}  // namespace
}  // namespace ento3d
