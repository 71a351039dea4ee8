#include "pipeline/step_plan.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/test_util.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

const PlannedStep& Get(const std::vector<PlannedStep>& plan,
                       const std::string& name) {
  for (const PlannedStep& step : plan)
    if (step.name == name) return step;
  throw Error("no step " + name);
}

std::vector<CommandSchema> AllAvailable() {
  std::vector<CommandSchema> schemas;
  for (const std::string& section : PipelineSectionNames())
    schemas.push_back({section, section, true, {}});
  return schemas;
}

TEST(StepPlan, ARigFolderWithSlicesGetsTheRigSteps) {
  const fs::path dir = testing::FreshTempDir("plan_rig");
  WriteFileAtomically(dir / "rig.yaml", "");
  WriteFileAtomically(dir / "raw" / "v_s00.png", "x");
  WriteFileAtomically(dir / "truth" / "poses.json", "{}");
  const auto plan = PlanSteps(dir, PipelineConfig{}, AllAvailable());
  ASSERT_EQ(plan.size(), PipelineStepNames().size());
  EXPECT_FALSE(Get(plan, "acquire").needed);  // not asked for
  EXPECT_TRUE(Get(plan, "stack").needed);
  EXPECT_EQ(Get(plan, "pose").commands[0][0], "export");
  EXPECT_EQ(Get(plan, "refine").commands[0],
            (std::vector<std::string>{"refine", kFolderPlaceholder, "--refiner",
                                      "rig"}));
  EXPECT_EQ(Get(plan, "eval").commands.size(), 2u);
  EXPECT_TRUE(Get(plan, "densify").reads_rig);
}

TEST(StepPlan, AcquireAlwaysResumes) {
  const fs::path dir = testing::FreshTempDir("plan_acquire");
  WriteFileAtomically(dir / "rig.yaml", "");
  PipelineConfig config;
  config.enabled["acquire"] = true;
  config.acquire_simulate = true;
  const auto plan = PlanSteps(dir, config, AllAvailable());
  const PlannedStep& acquire = Get(plan, "acquire");
  ASSERT_TRUE(acquire.needed);
  const std::vector<std::string>& args = acquire.commands.at(0);
  EXPECT_EQ(std::count(args.begin(), args.end(), "--resume"), 1);
  EXPECT_EQ(std::count(args.begin(), args.end(), "--simulate"), 1);
}

TEST(StepPlan, NoSlicesNoTruthAndRefinerNoneSkipThoseSteps) {
  const fs::path dir = testing::FreshTempDir("plan_views");
  WriteFileAtomically(dir / "rig.yaml", "");
  WriteFileAtomically(dir / "images" / "v.png", "x");
  PipelineConfig config;
  config.refiner = "none";
  config.enabled["mask"] = false;
  std::vector<CommandSchema> schemas = AllAvailable();
  const auto plan = PlanSteps(dir, config, schemas);
  EXPECT_FALSE(Get(plan, "stack").needed);
  EXPECT_FALSE(Get(plan, "mask").needed);
  EXPECT_NE(Get(plan, "refine").reason.find("none"), std::string::npos);
  EXPECT_FALSE(Get(plan, "eval").needed);
  EXPECT_TRUE(Get(plan, "report").needed);
}

TEST(StepPlan, AFolderWithoutARigUsesTheParFileOrTheModel) {
  const fs::path dir = testing::FreshTempDir("plan_norig");
  WriteFileAtomically(dir / "images" / "t0001.png", "x");
  EXPECT_THROW(PlanSteps(dir, PipelineConfig{}, AllAvailable()), FileError);
  WriteFileAtomically(dir / "templeR_par.txt", "1\n");
  auto plan = PlanSteps(dir, PipelineConfig{}, AllAvailable());
  EXPECT_EQ(Get(plan, "pose").commands[0][1], "middlebury");
  EXPECT_FALSE(Get(plan, "refine").needed);
  EXPECT_FALSE(Get(plan, "stack").needed);
  fs::remove(dir / "templeR_par.txt");
  fs::create_directories(dir / "sparse");
  plan = PlanSteps(dir, PipelineConfig{}, AllAvailable());
  EXPECT_FALSE(Get(plan, "pose").needed);
  EXPECT_TRUE(Get(plan, "densify").needed);
}

TEST(StepPlan, ASubcommandMissingFromTheBuildIsNamed) {
  const fs::path dir = testing::FreshTempDir("plan_missing");
  WriteFileAtomically(dir / "rig.yaml", "");
  WriteFileAtomically(dir / "images" / "v.png", "x");
  std::vector<CommandSchema> schemas = AllAvailable();
  for (CommandSchema& schema : schemas)
    if (schema.section == "refine") schema.available = false;
  const auto plan = PlanSteps(dir, PipelineConfig{}, schemas);
  EXPECT_NE(Get(plan, "refine").missing.find("refiner: none"),
            std::string::npos);
  EXPECT_EQ(Get(plan, "densify").missing, "");
}

}  // namespace
}  // namespace ento3d
