#include "rigctl/acquisition_log.h"

#include <fstream>

#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/test_util.h"

namespace ento3d {
namespace {

using nlohmann::json;

json Shot(int i) {
  return {{"shot", i}, {"view", "t0_p0" + std::to_string(i)}};
}

TEST(AcquisitionLogTest, IsValidJsonAfterEveryAppendAndReadsBack) {
  const auto dir = testing::FreshTempDir("acq_log_append");
  {
    AcquisitionLog log(dir, {{"shots", 3}});
    EXPECT_TRUE(json::parse(ReadFileToString(log.path()))["records"].empty());
    for (int i = 0; i < 3; ++i) {
      log.Append(Shot(i));
      const json doc = json::parse(ReadFileToString(log.path()));
      ASSERT_EQ(doc["records"].size(), static_cast<size_t>(i + 1));
      EXPECT_EQ(doc["records"][i], Shot(i));
      EXPECT_EQ(doc["shots"], 3);
      EXPECT_EQ(doc["format"], "ento3d-acquisition-1");
    }
  }
  AcquisitionLog again(dir, {{"shots", 99}});  // the header on disk wins
  EXPECT_FALSE(again.repaired());
  EXPECT_EQ(again.header()["shots"], 3);
  EXPECT_FALSE(again.header().contains("records"));
  ASSERT_EQ(again.records().size(), 3u);
  EXPECT_EQ(again.records()[2], Shot(2));
  again.Append(Shot(3));
  const json doc = json::parse(ReadFileToString(again.path()));
  EXPECT_EQ(doc["records"].size(), 4u);
  EXPECT_EQ(doc["shots"], 3);
}

TEST(AcquisitionLogTest, DropsATornLastRecordAndRepairsTheFile) {
  const auto dir = testing::FreshTempDir("acq_log_torn");
  {
    AcquisitionLog log(dir, json::object());
    log.Append(Shot(0));
    log.Append(Shot(1));
  }
  // A kill in the middle of the third append: half a line, no "]}".
  std::string text = ReadFileToString(dir / "acquisition.json");
  text.resize(text.size() - 3);
  text += ",{\"shot\":2,\"vi";
  WriteFileAtomically(dir / "acquisition.json", text);
  EXPECT_THROW((void)json::parse(text), json::exception);

  AcquisitionLog log(dir, json::object());
  EXPECT_TRUE(log.repaired());
  ASSERT_EQ(log.records().size(), 2u);
  const json doc = json::parse(ReadFileToString(log.path()));
  EXPECT_EQ(doc["records"].size(), 2u);
  log.Append(Shot(2));
  EXPECT_EQ(json::parse(ReadFileToString(log.path()))["records"][2], Shot(2));
}

TEST(AcquisitionLogTest, RefusesAFileItDidNotWrite) {
  const auto dir = testing::FreshTempDir("acq_log_foreign");
  WriteFileAtomically(dir / "acquisition.json",
                      "{\"synthetic\": true, \"records\": []}\n");
  try {
    AcquisitionLog log(dir, json::object());
    FAIL() << "accepted a foreign acquisition.json";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("not written by ento3d acquire"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace ento3d
