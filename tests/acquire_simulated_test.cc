// `ento3d acquire --simulate` on a small plan (3 tilts x 4 pans x 3 slices
// at 320x240): the GRBL emulator on a pty, the rendered camera, and a folder
// that `ento3d stack` turns into one image per view and `ento3d mask` masks.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli/simulated_camera.h"
#include "core/atomic_file.h"
#include "core/rig_config_io.h"
#include "core/test_util.h"
#include "tests/cli_runner.h"

namespace fs = std::filesystem;
extern char** environ;

namespace ento3d {
namespace {

using testing::RunEnto3d;

// The synth rig's geometry at 320x240: 100 mm away, the field of view of
// the 2736 px camera, a 15 mm focus sweep over 3 slices.
RigConfig SmallRig() {
  RigConfig rig;
  rig.camera.width = 320;
  rig.camera.height = 240;
  rig.camera.pixel_size_mm = 0.00822 * 2736 / 320;
  rig.geometry.distance_mm = 100;
  rig.geometry.rail_step_mm = 7.5;
  rig.acquisition.tilts_deg = {-45, 0, 45};
  rig.acquisition.pan_count = 4;
  rig.acquisition.pan_step_deg = 90;
  rig.acquisition.focus_slices = 3;
  return rig;
}

size_t CountFiles(const fs::path& dir, const std::string& extension) {
  size_t n = 0;
  for (const auto& entry : fs::directory_iterator(dir))
    n += entry.path().extension() == extension;
  return n;
}

// acquisition.json's records without their times (they carry the files'
// checksums).
nlohmann::json RecordsWithoutTimes(const fs::path& folder) {
  nlohmann::json records = nlohmann::json::parse(
      ReadFileToString(folder / "acquisition.json"))["records"];
  for (nlohmann::json& r : records) r.erase("time");
  return records;
}

size_t RecordCount(const fs::path& folder) {
  std::error_code ec;
  if (!fs::exists(folder / "acquisition.json", ec)) return 0;
  const std::string text = ReadFileToString(folder / "acquisition.json");
  return std::count(text.begin(), text.end(), '\n') - 2;
}

TEST(AcquireSimulatedTest, WritesAFolderThatStacks) {
  const fs::path dir = testing::FreshTempDir("acquire_simulated");
  SaveRigConfig(SmallRig(), dir / "rig.yaml");
  const testing::CliResult run =
      RunEnto3d({"acquire", dir.string(), "--simulate"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("36/36 shots done"), std::string::npos) << run.out;

  const nlohmann::json doc =
      nlohmann::json::parse(ReadFileToString(dir / "acquisition.json"));
  EXPECT_TRUE(doc["simulated"].get<bool>());
  ASSERT_EQ(doc["records"].size(), 36u);
  EXPECT_EQ(doc["records"][35]["file"], "raw/t2_p03_s02.png");
  EXPECT_EQ(CountFiles(dir / "raw", ".png"), 36u);
  // Slices differ (the rail moved the camera and the focus), views differ.
  const cv::Mat s0 = cv::imread((dir / "raw" / "t1_p00_s00.png").string());
  const cv::Mat s2 = cv::imread((dir / "raw" / "t1_p00_s02.png").string());
  ASSERT_EQ(s0.cols, 320);
  ASSERT_EQ(s0.rows, 240);
  EXPECT_GT(cv::norm(s0, s2, cv::NORM_L1) / s0.total(), 1.0);

  // A second run refuses the started folder; --resume finds nothing to do.
  const testing::CliResult again =
      RunEnto3d({"acquire", dir.string(), "--simulate"});
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.err.find("--resume"), std::string::npos) << again.err;
  const testing::CliResult resume =
      RunEnto3d({"acquire", dir.string(), "--simulate", "--resume"});
  EXPECT_EQ(resume.exit_code, 0) << resume.err;
  EXPECT_NE(resume.out.find("0 taken now, 36 already done"), std::string::npos)
      << resume.out;

  // A power cut (SIGKILL) wherever it lands after the 10th shot; the
  // resumed folder equals the uninterrupted one, file checksums included.
  const fs::path killed = testing::FreshTempDir("acquire_simulated_killed");
  SaveRigConfig(SmallRig(), killed / "rig.yaml");
  // Slower moves leave the poll below ample time to kill it mid-run.
  std::vector<std::string> args = {ENTO3D_BINARY,        "acquire",
                                   killed.string(),      "--simulate",
                                   "--simulate-move-ms", "50"};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null",
                                   O_WRONLY, 0);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ),
            0);
  posix_spawn_file_actions_destroy(&actions);
  while (RecordCount(killed) < 10 && waitpid(pid, nullptr, WNOHANG) == 0)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  EXPECT_LT(RecordCount(killed), 36u);
  const testing::CliResult resumed =
      RunEnto3d({"acquire", killed.string(), "--simulate", "--resume"});
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(RecordsWithoutTimes(killed), RecordsWithoutTimes(dir));

  const testing::CliResult stack = RunEnto3d({"stack", killed.string()});
  ASSERT_EQ(stack.exit_code, 0) << stack.err;
  ASSERT_EQ(CountFiles(killed / "images", ".png"), 12u) << stack.out;
  const cv::Mat fused = cv::imread((killed / "images" / "t1_p00.png").string());
  EXPECT_EQ(fused.cols, 320);
  EXPECT_EQ(fused.rows, 240);
  const testing::CliResult mask = RunEnto3d({"mask", killed.string()});
  ASSERT_EQ(mask.exit_code, 0) << mask.err;
  EXPECT_EQ(CountFiles(killed / "masks", ".png"), 12u) << mask.out;
}

// The camera renders from the position it is given (the motors' report),
// whatever shot it is named for.
TEST(AcquireSimulatedTest, TheCameraRendersFromTheGivenPosition) {
  const fs::path dir = testing::FreshTempDir("acquire_simulated_camera");
  std::unique_ptr<StillCamera> camera =
      cli::MakeSimulatedCamera(SmallRig(), {});
  const RigPosition planned{0.0, 90.0, 7.5};  // t1_p01_s01
  const RigPosition elsewhere{0.0, 180.0, 7.5};
  ASSERT_EQ(camera->Capture({dir, "planned", planned}), "planned.png");
  camera->Capture({dir, "elsewhere", elsewhere});
  camera->Capture({dir, "again", planned});
  const auto bytes = [&](const char* name) {
    return ReadFileToString(dir / (std::string(name) + ".png"));
  };
  EXPECT_EQ(bytes("again"), bytes("planned"));  // same pose, same file
  const cv::Mat a = cv::imread((dir / "planned.png").string());
  const cv::Mat b = cv::imread((dir / "elsewhere.png").string());
  ASSERT_EQ(a.size(), b.size());
  EXPECT_GT(cv::norm(a, b, cv::NORM_L1) / a.total(), 1.0);
}

TEST(AcquireSimulatedTest, RealHardwareProblemsAreOneLine) {
  const fs::path dir = testing::FreshTempDir("acquire_no_port");
  const testing::CliResult missing = RunEnto3d({"acquire", dir.string()});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("rig --write-default"), std::string::npos)
      << missing.err;
  // The written default documents the hardware keys but names no port.
  ASSERT_EQ(RunEnto3d({"rig", "--write-default", (dir / "rig.yaml").string()})
                .exit_code,
            0);
  const std::string yaml = ReadFileToString(dir / "rig.yaml");
  EXPECT_NE(yaml.find("hardware:"), std::string::npos);
  EXPECT_NE(yaml.find("on_connect:"), std::string::npos);
  EXPECT_NE(yaml.find("image_format:"), std::string::npos);
  const testing::CliResult no_port = RunEnto3d({"acquire", dir.string()});
  EXPECT_EQ(no_port.exit_code, 2);
  EXPECT_NE(no_port.err.find("hardware.serial.port"), std::string::npos)
      << no_port.err;
  EXPECT_EQ(std::count(no_port.err.begin(), no_port.err.end(), '\n'), 1)
      << no_port.err;
  EXPECT_EQ(RunEnto3d({"acquire", "--list-ports"}).exit_code, 0);
}

}  // namespace
}  // namespace ento3d
