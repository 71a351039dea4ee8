#include "rigctl/grbl_protocol.h"

#include <gtest/gtest.h>

namespace ento3d {
namespace {

TEST(GrblProtocolTest, ReadsTheBannerVersion) {
  EXPECT_EQ(GrblBannerVersion("Grbl 1.1h ['$' for help]"), "1.1h");
  EXPECT_EQ(GrblBannerVersion("Grbl 0.9j ['$' for help]"), "0.9j");
  EXPECT_EQ(GrblBannerVersion("ok"), "");
  EXPECT_EQ(GrblBannerVersion("[MSG:'$H'|'$X' to unlock]"), "");
}

TEST(GrblProtocolTest, ParsesStatusReports) {
  GrblStatus s;
  ASSERT_TRUE(ParseGrblStatus("<Idle|MPos:1.500,-2.000,0.250|FS:0,0>", &s));
  EXPECT_EQ(s.state, "Idle");
  EXPECT_TRUE(s.has_machine_position);
  EXPECT_DOUBLE_EQ(s.position[0], 1.5);
  EXPECT_DOUBLE_EQ(s.position[1], -2.0);
  EXPECT_DOUBLE_EQ(s.position[2], 0.25);
  EXPECT_FALSE(s.has_work_offset);

  ASSERT_TRUE(ParseGrblStatus(
      "<Hold:0|WPos:3.000,4.000,5.000|Bf:15,128|FS:0,0|WCO:1.000,0.000,0.000>",
      &s));
  EXPECT_EQ(s.state, "Hold:0");
  EXPECT_EQ(s.BaseState(), "Hold");
  EXPECT_FALSE(s.has_machine_position);
  EXPECT_TRUE(s.has_work_offset);
  EXPECT_DOUBLE_EQ(s.work_offset[0], 1.0);
  // Four axes: the fourth is ignored.
  ASSERT_TRUE(ParseGrblStatus("<Run|MPos:1.000,2.000,3.000,4.000>", &s));
  EXPECT_DOUBLE_EQ(s.position[2], 3.0);
}

TEST(GrblProtocolTest, RejectsMalformedStatusReports) {
  GrblStatus s;
  s.state = "unchanged";
  EXPECT_FALSE(ParseGrblStatus("ok", &s));
  EXPECT_FALSE(ParseGrblStatus("<Idle|FS:0,0>", &s));           // no position
  EXPECT_FALSE(ParseGrblStatus("<Idle|MPos:1.0,2.0>", &s));     // two axes
  EXPECT_FALSE(ParseGrblStatus("<Idle|MPos:1.0,x,2.0>", &s));   // not a number
  EXPECT_FALSE(ParseGrblStatus("<Idle|MPos:1.0,2.0,3.0", &s));  // torn
  EXPECT_EQ(s.state, "unchanged");
}

TEST(GrblProtocolTest, ReadsErrorAndAlarmCodes) {
  EXPECT_EQ(GrblErrorCode("error:20"), 20);
  EXPECT_EQ(GrblErrorCode("error:"), -1);
  EXPECT_EQ(GrblErrorCode("error:2x"), -1);
  EXPECT_EQ(GrblErrorCode("ok"), -1);
  EXPECT_EQ(GrblAlarmCode("ALARM:1"), 1);
  EXPECT_EQ(GrblAlarmCode("error:1"), -1);
  EXPECT_NE(GrblErrorText(20).find("unsupported"), std::string::npos);
  EXPECT_NE(GrblErrorText(9).find("alarm"), std::string::npos);
  EXPECT_NE(GrblAlarmText(1).find("hard limit"), std::string::npos);
  EXPECT_EQ(GrblErrorText(999), "unknown error code");
}

}  // namespace
}  // namespace ento3d
