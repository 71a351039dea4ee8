#include "synth/metric_stats.h"

#include <cmath>

#include <gtest/gtest.h>

namespace ento3d {
namespace {

TEST(MetricStats, SummarizeKnownValues) {
  const ErrorStats s = Summarize(std::vector<double>{4, 1, 3, 2});
  EXPECT_EQ(s.count, 4u);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.median, 2.5);
  EXPECT_DOUBLE_EQ(s.max, 4.0);
  EXPECT_DOUBLE_EQ(s.rms, std::sqrt(30.0 / 4));
  EXPECT_DOUBLE_EQ(Summarize(std::vector<double>{5, 1, 3}).median, 3.0);
  EXPECT_TRUE(std::isnan(Summarize(std::vector<double>{}).mean));
}

TEST(MetricStats, SharesAndFScore) {
  const std::vector<float> d = {0.1f, 0.2f, 0.3f, 0.4f};
  EXPECT_DOUBLE_EQ(ShareWithin(d, 0.25), 0.5);
  EXPECT_TRUE(std::isnan(ShareWithin({}, 1.0)));
  EXPECT_DOUBLE_EQ(FScore(1.0, 0.5), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(FScore(0.0, 0.5), 0.0);
  EXPECT_DOUBLE_EQ(FScore(std::nan(""), 0.5), 0.0);
  const ThresholdScores t = ScoreAtThreshold(d, {0.05f, 0.5f}, 0.25);
  EXPECT_DOUBLE_EQ(t.precision, 0.5);
  EXPECT_DOUBLE_EQ(t.completeness, 0.5);
  EXPECT_DOUBLE_EQ(t.fscore, 0.5);
  EXPECT_EQ(PartLabelName(2), "legs");
  EXPECT_EQ(PartLabelName(9), "label 9");
}

}  // namespace
}  // namespace ento3d
