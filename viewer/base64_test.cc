#include "viewer/base64.h"

#include <gtest/gtest.h>

namespace ento3d {
namespace {

TEST(Base64, MatchesRfc4648Vectors) {
  EXPECT_EQ(Base64Encode(std::string("")), "");
  EXPECT_EQ(Base64Encode(std::string("f")), "Zg==");
  EXPECT_EQ(Base64Encode(std::string("fo")), "Zm8=");
  EXPECT_EQ(Base64Encode(std::string("foo")), "Zm9v");
  EXPECT_EQ(Base64Encode(std::string("foob")), "Zm9vYg==");
  EXPECT_EQ(Base64Encode(std::string("fooba")), "Zm9vYmE=");
  EXPECT_EQ(Base64Encode(std::string("foobar")), "Zm9vYmFy");
  EXPECT_EQ(Base64Encode(std::vector<unsigned char>{0xff, 0xfe, 0x00}), "//4A");
}

}  // namespace
}  // namespace ento3d
