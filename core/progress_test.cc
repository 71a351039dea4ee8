#include "core/progress.h"

#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace ento3d {
namespace {

TEST(Progress, CountsFromManyThreads) {
  Progress progress("count", 4000);
  std::vector<std::thread> workers;
  for (int t = 0; t < 4; ++t) {
    workers.emplace_back([&] {
      for (int i = 0; i < 1000; ++i) progress.Advance();
    });
  }
  for (auto& w : workers) w.join();
  progress.Finish();
  EXPECT_EQ(progress.done(), 4000);
}

TEST(Progress, FormatsDurations) {
  EXPECT_EQ(FormatDuration(1.25), "1.2 s");
  EXPECT_EQ(FormatDuration(125), "2 min 05 s");
  EXPECT_EQ(FormatDuration(7500), "2 h 05 min");
}

}  // namespace
}  // namespace ento3d
