#include "pipeline/step_progress.h"

#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "core/test_util.h"

namespace ento3d {
namespace {

TEST(StepProgress, FindsTheLastProgressLine) {
  const std::string log =
      "$ ento3d densify f\n"
      "depth maps: 3/60 (5%) 2.0 s, ~38 s left\n"
      "warning: view 7 has no mask\n"
      "depth maps: 12/60 (20%) 8.0 s, ~32 s left\n"
      "some summary line 4/5 without percent\n";
  const std::string line = LastProgressLine(log);
  EXPECT_EQ(line, "depth maps: 12/60 (20%) 8.0 s, ~32 s left");
  EXPECT_DOUBLE_EQ(ProgressFraction(line), 0.2);
  // A terminal's redrawn line: the last redraw counts, without escapes.
  EXPECT_EQ(LastProgressLine(
                "\r\033[Kfuse [#.] 4/10  40%\r\033[Kfuse [#.] 5/10  50%"),
            "fuse [#.] 5/10  50%");
  EXPECT_EQ(LastProgressLine("nothing here\n"), "");
  EXPECT_DOUBLE_EQ(ProgressFraction("no counts"), -1.0);
  EXPECT_DOUBLE_EQ(ProgressFraction("x: 3/0 (0%)"), -1.0);
}

TEST(StepProgress, ReadsTheTailOfAFile) {
  const auto dir = testing::FreshTempDir("step_progress_tail");
  WriteFileAtomically(dir / "log", "0123456789");
  EXPECT_EQ(ReadFileTail(dir / "log", 4), "6789");
  EXPECT_EQ(ReadFileTail(dir / "log", 100), "0123456789");
  EXPECT_EQ(ReadFileTail(dir / "missing", 4), "");
}

}  // namespace
}  // namespace ento3d
