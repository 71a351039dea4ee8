// The runner against a fake `ento3d` (a shell script that writes each step's
// outputs and logs its calls), so that skipping, staleness, failures and
// step ranges are tested without running the real algorithms.
#include "pipeline/pipeline_runner.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/test_util.h"
#include "pipeline/step_stamp.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

constexpr const char* kFakeEnto3d = R"(#!/bin/sh
# Fake ento3d: records the call, writes the step's outputs.
case "$1" in export|import|eval) cmd="$1 $2"; f="$3" ;; *) cmd="$1"; f="$2" ;; esac
echo "$cmd" >> "$f/calls.txt"
if [ -e "$f/fail_$1" ]; then echo "ento3d: error: $1 broke" >&2; exit 2; fi
case "$1" in
  mask) mkdir -p "$f/masks" && echo m > "$f/masks/a.png" ;;
  export) mkdir -p "$f/colmap/sparse/0" && echo c > "$f/colmap/sparse/0/cameras.txt" ;;
  densify) mkdir -p "$f/dense" && echo "$*" > "$f/dense/fused.ply"
           echo "depth maps: 1/2 (50%) 0.1 s, ~0.1 s left" >&2 ;;
  mesh) mkdir -p "$f/mesh" && cat "$f/dense/fused.ply" > "$f/mesh/mesh.ply" ;;
  measure) echo "{}" > "$f/mesh/measurements.json" ;;
  report) mkdir -p "$f/report" && echo "<html>" > "$f/report/index.html" ;;
esac
)";

struct Fixture {
  fs::path folder;
  RunOptions options;
  PipelineConfig config;
  std::vector<CommandSchema> schemas;
};

Fixture MakeFixture(const std::string& name) {
  Fixture f;
  const fs::path dir = testing::FreshTempDir("runner_" + name);
  f.folder = dir / "specimen";
  WriteFileAtomically(f.folder / "rig.yaml", "pipeline: {}\n");
  WriteFileAtomically(f.folder / "images" / "a.png", "view");
  const fs::path fake = dir / "fake_ento3d";
  WriteFileAtomically(fake, kFakeEnto3d);
  ::chmod(fake.c_str(), 0755);
  f.options.executable = fake.string();
  f.config.refiner = "none";
  for (const char* section :
       {"mask", "pose", "densify", "mesh", "measure", "report"}) {
    CommandSchema schema;
    schema.section = section;
    schema.command = section;
    schema.available = true;
    schema.options.push_back({"stride", "1", "match every N-th pixel"});
    f.schemas.push_back(schema);
  }
  return f;
}

std::vector<std::string> Calls(const fs::path& folder) {
  std::vector<std::string> calls;
  std::istringstream in(ReadFileToString(folder / "calls.txt"));
  for (std::string line; std::getline(in, line);) calls.push_back(line);
  return calls;
}

RunSummary RunFake(const Fixture& f) {
  return RunPipeline(f.folder, f.config, f.schemas, f.options);
}

TEST(PipelineRunner, RunsEveryNeededStepOnceThenSkipsThem) {
  Fixture f = MakeFixture("once");
  const RunSummary first = RunFake(f);
  EXPECT_EQ(first.ran, 6);
  EXPECT_EQ(Calls(f.folder),
            (std::vector<std::string>{"mask", "export colmap", "densify",
                                      "mesh", "measure", "report"}));
  const RunState state =
      RunStateFromJson(ReadFileToString(RunStatePath(f.folder)), "run.json");
  EXPECT_EQ(state.state, "done");
  EXPECT_EQ(state.steps.size(), PipelineStepNames().size());
  EXPECT_NE(ReadFileToString(f.folder / "logs" / "densify.log")
                .find("depth maps: 1/2"),
            std::string::npos);

  const RunSummary second = RunFake(f);
  EXPECT_EQ(second.ran, 0);
  EXPECT_EQ(second.skipped, 6);
  EXPECT_EQ(Calls(f.folder).size(), 6u);
  f.options.check_only = true;
  EXPECT_TRUE(RunFake(f).stale.empty());
}

TEST(PipelineRunner, AChangedOptionRerunsThatStepAndWhatFollows) {
  Fixture f = MakeFixture("option");
  RunFake(f);
  f.config.sections["densify"]["stride"] = {"2"};
  RunOptions check = f.options;
  check.check_only = true;
  const RunSummary checked = RunPipeline(f.folder, f.config, f.schemas, check);
  ASSERT_EQ(checked.stale.size(), 1u);  // mesh is stale only once densify ran
  EXPECT_NE(checked.stale[0].find("densify: its options changed"),
            std::string::npos);
  const RunSummary summary = RunFake(f);
  EXPECT_EQ(summary.ran, 4);  // densify, mesh, measure, report
  EXPECT_NE(ReadFileToString(f.folder / "mesh" / "mesh.ply").find("--stride 2"),
            std::string::npos);
}

TEST(PipelineRunner, ADeletedOutputOrChangedInputRerunsTheStep) {
  Fixture f = MakeFixture("files");
  RunFake(f);
  fs::remove(f.folder / "mesh" / "measurements.json");
  EXPECT_EQ(RunFake(f).ran, 2);  // measure, report
  WriteFileAtomically(f.folder / "images" / "a.png", "another view");
  EXPECT_EQ(RunFake(f).ran, 6);
}

TEST(PipelineRunner, AFailedStepStopsTheRunAndNamesTheError) {
  Fixture f = MakeFixture("fail");
  WriteFileAtomically(f.folder / "fail_densify", "");
  try {
    RunFake(f);
    FAIL() << "expected the run to fail";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("densify broke"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("densify.log"), std::string::npos);
  }
  const RunState state =
      RunStateFromJson(ReadFileToString(RunStatePath(f.folder)), "run.json");
  EXPECT_EQ(state.state, "failed");
  EXPECT_EQ(state.step, "densify");
  EXPECT_EQ(state.error, "ento3d: error: densify broke");
  StepStamp stamp;
  EXPECT_TRUE(ReadStamp(f.folder, "pose", &stamp));
  EXPECT_FALSE(ReadStamp(f.folder, "densify", &stamp));
  fs::remove(f.folder / "fail_densify");
  EXPECT_EQ(RunFake(f).ran, 4);  // resumes at densify
}

TEST(PipelineRunner, HonoursFromUntilAndForce) {
  Fixture f = MakeFixture("range");
  f.options.until = "pose";
  EXPECT_EQ(RunFake(f).ran, 2);
  f.options.until = "";
  f.options.from = "mesh";
  EXPECT_THROW(RunFake(f), Error);  // mesh needs densify's output
  f.options.from = "";
  EXPECT_EQ(RunFake(f).ran, 4);
  f.options.force = {"mask"};
  EXPECT_EQ(RunFake(f).ran, 6);  // mask's new output makes the rest stale
  f.options.force = {"nonsense"};
  EXPECT_THROW(RunFake(f), OptionError);
}

TEST(PipelineRunner, AMissingRefineCommandNeedsAnExplicitRefinerNone) {
  Fixture f = MakeFixture("refine");
  f.config.refiner = "colmap";
  try {
    RunFake(f);
    FAIL() << "expected the run to fail at refine";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("refiner: none"), std::string::npos);
  }
  EXPECT_EQ(Calls(f.folder).back(), "export colmap");
}

TEST(PipelineRunner, FirstErrorLinePrefersErrors) {
  EXPECT_EQ(FirstErrorLine("$ cmd\nworking\nento3d: error: x\nlater\n"),
            "ento3d: error: x");
  EXPECT_EQ(FirstErrorLine("$ cmd\nworking\nlast words\n"), "last words");
}

}  // namespace
}  // namespace ento3d
