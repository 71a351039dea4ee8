// Bad input never crashes ento3d: one clear line naming the file and the
// problem, exit code 2, and nothing half-written.
#include <algorithm>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "core/image_io.h"
#include "core/ply_io.h"
#include "core/test_util.h"
#include "tests/cli_runner.h"

namespace ento3d {
namespace {

using testing::RunEnto3d;

size_t CountLines(const std::string& text) {
  return std::count(text.begin(), text.end(), '\n');
}

// The contract for every bad input: exit 2, a single error line on stderr
// that contains each of `needles`.
void ExpectCleanFailure(const std::vector<std::string>& args,
                        const std::vector<std::string>& needles) {
  const testing::CliResult result = RunEnto3d(args);
  EXPECT_EQ(result.exit_code, 2) << result.err;
  EXPECT_EQ(CountLines(result.err), 1u) << result.err;
  for (const std::string& needle : needles) {
    EXPECT_NE(result.err.find(needle), std::string::npos)
        << "stderr lacks '" << needle << "': " << result.err;
  }
}

std::filesystem::path WriteRig(const std::string& name,
                               const std::string& yaml) {
  const auto dir = testing::FreshTempDir("cli_rig_" + name);
  WriteFileAtomically(dir / "rig.yaml", yaml);
  return dir / "rig.yaml";
}

TEST(CliBadInput, MissingFile) {
  ExpectCleanFailure({"rig", "/nonexistent/rig.yaml"},
                     {"/nonexistent/rig.yaml", "no such file"});
  ExpectCleanFailure({"info", "/nonexistent/cloud.ply"},
                     {"/nonexistent/cloud.ply"});
}

TEST(CliBadInput, UnreadableFile) {
  // A folder where a file is expected cannot be read as one (even by root).
  const auto dir = testing::FreshTempDir("cli_unreadable");
  std::filesystem::create_directories(dir / "cloud.ply");
  ExpectCleanFailure({"info", (dir / "cloud.ply").string()},
                     {"cloud.ply", "is a folder"});
  ExpectCleanFailure({"rig", (dir / "cloud.ply").string()},
                     {"rig.yaml", "no such file"});
}

TEST(CliBadInput, SfmNeedsTwoImages) {
  const auto dir = testing::FreshTempDir("cli_sfm_one_image");
  cv::Mat image(48, 64, CV_8UC3, cv::Scalar(90, 120, 150));
  WriteImage(dir / "only.png", image);
  ExpectCleanFailure({"sfm", dir.string(), "--out", (dir / "out").string()},
                     {"at least 2 images", dir.string()});
}

TEST(CliBadInput, MalformedRigYaml) {
  ExpectCleanFailure(
      {"rig", WriteRig("unknown", "geometry:\n  distanse_mm: 3\n").string()},
      {"rig.yaml:2", "unknown key 'distanse_mm'"});
  ExpectCleanFailure(
      {"rig", WriteRig("type", "camera:\n  width: 12.5.3\n").string()},
      {"rig.yaml:2", "camera.width", "whole number"});
  ExpectCleanFailure(
      {"rig",
       WriteRig("negative", "geometry:\n  distance_mm: -150\n").string()},
      {"rig.yaml", "geometry.distance_mm", "positive"});
  ExpectCleanFailure(
      {"rig", WriteRig("zero", "camera:\n  pixel_size_mm: 0\n").string()},
      {"rig.yaml", "camera.pixel_size_mm", "positive"});
  ExpectCleanFailure({"rig", WriteRig("syntax", "camera: [oops\n").string()},
                     {"rig.yaml", "YAML syntax error"});
}

TEST(CliBadInput, ShortPlyBody) {
  const auto dir = testing::FreshTempDir("cli_short_ply");
  PointCloud cloud;
  for (int i = 0; i < 100; ++i) cloud.points.emplace_back(i, i, i);
  WritePlyPointCloud(dir / "full.ply", cloud);
  std::string bytes = ReadFileToString(dir / "full.ply");
  bytes.resize(bytes.size() - 7);
  WriteFileAtomically(dir / "short.ply", bytes);
  ExpectCleanFailure({"info", (dir / "short.ply").string()},
                     {"short.ply", "body ends early"});
}

TEST(CliBadInput, UnknownSubcommandOrOption) {
  EXPECT_EQ(RunEnto3d({"frobnicate"}).exit_code, 2);
  EXPECT_EQ(RunEnto3d({"rig", "--no-such-flag"}).exit_code, 2);
  // A mistyped subcommand is named, also when help is asked of it.
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"calibrate"},
        std::vector<std::string>{"calibrate", "--help"}}) {
    const testing::CliResult typo = RunEnto3d(args);
    EXPECT_EQ(typo.exit_code, 2);
    EXPECT_NE(typo.err.find("unknown subcommand 'calibrate'"),
              std::string::npos)
        << typo.err;
  }
  // A flag whose value is missing is said so, not "could not convert".
  const testing::CliResult missing =
      RunEnto3d({"synth", "--perturb", "--seed", "3"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("--perturb needs a value"), std::string::npos)
      << missing.err;
  // A negative number is a value, not a flag.
  EXPECT_EQ(RunEnto3d({"synth", "--perturb", "-1"}).err.find("needs a value"),
            std::string::npos);
}

TEST(CliBadInput, NeverOverwritesExistingOutput) {
  const auto dir = testing::FreshTempDir("cli_no_overwrite");
  WriteFileAtomically(dir / "rig.yaml", "precious: true\n");
  ExpectCleanFailure({"rig", "--write-default", (dir / "rig.yaml").string()},
                     {"rig.yaml", "already exists"});
  EXPECT_EQ(ReadFileToString(dir / "rig.yaml"), "precious: true\n");
  EXPECT_EQ(testing::CountFiles(dir), 1u);
}

TEST(Cli, HelpAndVersion) {
  const testing::CliResult version = RunEnto3d({"--version"});
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_NE(version.out.find("ento3d "), std::string::npos);
  const testing::CliResult help = RunEnto3d({"--help"});
  EXPECT_EQ(help.exit_code, 0);
  // Every subcommand listed in the main help prints its own help.
  const std::string listing = help.out.substr(help.out.find("Subcommands:"));
  std::istringstream lines(listing);
  std::string line;
  int subcommands = 0;
  std::getline(lines, line);
  while (std::getline(lines, line)) {
    std::istringstream words(line);
    std::string name;
    if (!(words >> name) || line.rfind("  ", 0) != 0) continue;
    const testing::CliResult sub = RunEnto3d({name, "--help"});
    EXPECT_EQ(sub.exit_code, 0) << name;
    EXPECT_NE(sub.out.find("Usage:"), std::string::npos) << name;
    ++subcommands;
  }
  EXPECT_GE(subcommands, 2);
}

TEST(Cli, RigPrintsPlanAndPoses) {
  const testing::CliResult result = RunEnto3d(
      {"rig", WriteRig("good", "geometry:\n  distance_mm: 100\n").string(),
       "--poses"});
  EXPECT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.out.find("60 = 3 tilts x 20 pans"), std::string::npos)
      << result.out;
  EXPECT_NE(result.out.find("t2_p19"), std::string::npos);
}

}  // namespace
}  // namespace ento3d
