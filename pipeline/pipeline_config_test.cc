#include "pipeline/pipeline_config.h"

#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/test_util.h"

namespace ento3d {
namespace {

std::vector<CommandSchema> Schemas() {
  CommandSchema densify{"densify", "densify", true, {}};
  densify.options = {{"stride", "1", "Match every N-th pixel"},
                     {"no-masks", "", "Ignore masks", true, false},
                     {"views", "", "Only these views", false, true}};
  CommandSchema refine{"refine", "refine", false, {}};
  return {densify, refine};
}

TEST(PipelineConfig, DefaultsWithoutAPipelineSection) {
  const PipelineConfig config =
      ParsePipelineConfig("camera: {width: 640}\n", "rig.yaml", Schemas());
  EXPECT_EQ(config.refiner, "rig");
  EXPECT_FALSE(config.IsEnabled("acquire"));
  EXPECT_TRUE(config.IsEnabled("mesh"));
  EXPECT_TRUE(config.sections.empty());
  EXPECT_EQ(config.source, "");
}

TEST(PipelineConfig, ReadsOptionsFlagsListsAndPipelineKeys) {
  const PipelineConfig config = ParsePipelineConfig(
      "pipeline:\n"
      "  acquire: {enabled: true, simulate: false}\n"
      "  refine: {refiner: none, anything: 3}\n"
      "  densify:\n"
      "    stride: 2\n"
      "    no-masks: true\n"
      "    views: [v1, v2]\n",
      "rig.yaml", Schemas());
  EXPECT_TRUE(config.IsEnabled("acquire"));
  EXPECT_FALSE(config.acquire_simulate);
  EXPECT_EQ(config.refiner, "none");
  EXPECT_EQ(SectionArguments(config, "densify", Schemas()),
            (std::vector<std::string>{"--no-masks", "--stride", "2", "--views",
                                      "v1", "v2"}));
  // refine is not in this build: its keys are passed on unchecked.
  EXPECT_EQ(SectionArguments(config, "refine", Schemas()),
            (std::vector<std::string>{"--anything", "3"}));
}

TEST(PipelineConfig, RejectsUnknownKeysReservedOptionsAndBadValues) {
  auto parse = [](const std::string& text) {
    return ParsePipelineConfig(text, "rig.yaml", Schemas());
  };
  try {
    parse("pipeline:\n  densify:\n    strid: 2\n");
    FAIL();
  } catch (const FormatError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("rig.yaml:3"), std::string::npos) << message;
    EXPECT_NE(message.find("strid"), std::string::npos);
    EXPECT_NE(message.find("stride"), std::string::npos);  // the known keys
  }
  EXPECT_THROW(parse("pipeline:\n  densfy: {}\n"), FormatError);
  EXPECT_THROW(parse("pipeline:\n  densify: {out: /tmp}\n"), FormatError);
  EXPECT_THROW(parse("pipeline:\n  densify: {stride: [1, 2]}\n"), FormatError);
  EXPECT_THROW(parse("pipeline:\n  densify: {no-masks: maybe}\n"), FormatError);
  EXPECT_THROW(parse("pipeline:\n  refine: {refiner: magic}\n"), OptionError);
  EXPECT_THROW(parse("pipeline: [\n"), FormatError);
}

TEST(PipelineConfig, TheDumpListsEveryOptionAndReadsBack) {
  PipelineConfig config = ParsePipelineConfig(
      "pipeline:\n  densify: {stride: 3}\n  refine: {refiner: rig}\n",
      "rig.yaml", Schemas());
  const std::string dump = PipelineConfigToYaml(config, Schemas());
  EXPECT_NE(dump.find("stride: 3  # Match every N-th pixel (default 1)"),
            std::string::npos)
      << dump;
  EXPECT_NE(dump.find("no-masks: false"), std::string::npos);
  EXPECT_NE(dump.find("refine:  # ento3d refine (not in this build)"),
            std::string::npos);
  EXPECT_NE(dump.find("mesh:"), std::string::npos);
  const PipelineConfig again = ParsePipelineConfig(dump, "dump", Schemas());
  EXPECT_EQ(again.refiner, "rig");
  EXPECT_EQ(again.sections.at("densify").at("stride"),
            std::vector<std::string>{"3"});
}

TEST(PipelineConfig, PrefersRigYamlThenPipelineYaml) {
  const auto dir = testing::FreshTempDir("pipeline_config_files");
  EXPECT_EQ(ReadPipelineConfig(dir, Schemas()).source, "");
  WriteFileAtomically(dir / "pipeline.yaml",
                      "pipeline:\n  refine: {refiner: prior}\n");
  EXPECT_EQ(ReadPipelineConfig(dir, Schemas()).refiner, "prior");
  WriteFileAtomically(dir / "rig.yaml",
                      "pipeline:\n  refine: {refiner: none}\n");
  EXPECT_EQ(ReadPipelineConfig(dir, Schemas()).refiner, "none");
}

}  // namespace
}  // namespace ento3d
