// The acquisition run on the emulated rig with a stand-in camera: a full run,
// retries, hard errors, Ctrl-C, and kills (SIGKILL, as a power cut) at
// several points, each resumed to the same folder an uninterrupted run
// makes.
#include "rigctl/acquisition_run.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <functional>
#include <map>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/test_util.h"
#include "rigctl/device_error.h"
#include "rigctl/durable_file.h"
#include "rigctl/grbl_controller.h"
#include "rigctl/grbl_emulator.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace ento3d {
namespace {

RigConfig SmallRig() {  // 2 tilts x 3 pans x 2 slices = 12 shots
  RigConfig rig;
  rig.acquisition.tilts_deg = {-45.0, 45.0};
  rig.acquisition.pan_count = 3;
  rig.acquisition.pan_step_deg = 120.0;
  rig.acquisition.focus_slices = 2;
  rig.geometry.rail_step_mm = 1.5;
  return rig;
}

// Writes the pose it was given, so a file proves where the motors were.
class PoseCamera : public StillCamera {
 public:
  std::string Capture(const CaptureRequest& r) override {
    ++captures;
    if (fail && fail(captures)) {
      throw DeviceError("camera: busy", /*transient=*/fail_transient);
    }
    char text[128];
    std::snprintf(text, sizeof(text), "%s %.3f %.3f %.3f\n", r.stem.c_str(),
                  r.position.tilt_deg, r.position.pan_deg, r.position.rail_mm);
    const std::string name = r.stem + ".txt";
    WriteFileDurably(r.folder / name, text, std::strlen(text));
    return name;
  }
  std::string Describe() const override { return "pose camera"; }

  int captures = 0;
  std::function<bool(int capture)> fail;  // true: this capture fails
  bool fail_transient = true;
};

AcquisitionOptions FastOptions(bool resume) {
  AcquisitionOptions o;
  o.resume = resume;
  o.policy.settle_ms = 0;
  o.policy.retry_wait_ms = 0;
  o.policy.max_retries = 2;
  return o;
}

// Motors of 200 steps x 16 microsteps per turn on a direct drive (8.9 steps
// per degree) and a coarse rail: pan 120 and rail 1.5 are not whole steps.
GrblEmulatorOptions CoarseSteps() {
  GrblEmulatorOptions o;
  o.steps_per_unit = {3200.0 / 360, 3200.0 / 360, 2.5};
  return o;
}

// An emulated rig, connected.
struct EmulatedRig {
  explicit EmulatedRig(const GrblEmulatorOptions& emulated = {})
      : emulator(emulated),
        controller(OpenTermiosTransport(emulator.port(), 115200), Options()) {
    controller.Connect();
  }
  static GrblOptions Options() {
    GrblOptions o;
    o.boot_wait_ms = 0;
    o.reply_timeout_ms = 1000;  // generous: replies take microseconds
    o.poll_interval_ms = 1;
    return o;
  }
  GrblEmulator emulator;
  GrblController controller;
};

AcquisitionSummary Acquire(const fs::path& folder, PoseCamera& camera,
                           const AcquisitionOptions& options,
                           const GrblEmulatorOptions& emulated = {}) {
  EmulatedRig rig(emulated);
  return RunAcquisition(folder, RigModel(SmallRig()), rig.controller, camera,
                        options);
}

// acquisition.json's records without their times, and every raw file's
// checksum: what two runs must agree on.
json Comparable(const fs::path& folder) {
  json doc = json::parse(ReadFileToString(folder / "acquisition.json"));
  json records = doc["records"];
  for (json& r : records) r.erase("time");
  json files = json::object();
  for (const auto& entry : fs::directory_iterator(folder / "raw"))
    files[entry.path().filename().string()] = FileChecksum(entry.path());
  return {{"records", records}, {"files", files}};
}

json MakeReference(const std::string& name,
                   const GrblEmulatorOptions& emulated) {
  const fs::path dir = testing::FreshTempDir(name);
  PoseCamera camera;
  Acquire(dir, camera, FastOptions(false), emulated);
  return Comparable(dir);
}

// An uninterrupted run's folder, on fine (GRBL's default) or coarse steps.
const json& Reference(bool coarse = false) {
  static const json fine = MakeReference("acq_run_reference", {});
  static const json coarse_steps =
      MakeReference("acq_run_reference_coarse", CoarseSteps());
  return coarse ? coarse_steps : fine;
}

TEST(AcquisitionRunTest, ShootsThePlanInRigOrderWithChecksums) {
  const fs::path dir = testing::FreshTempDir("acq_run_full");
  PoseCamera camera;
  const AcquisitionSummary s = Acquire(dir, camera, FastOptions(false));
  EXPECT_TRUE(s.complete());
  EXPECT_EQ(s.planned, 12);
  EXPECT_EQ(s.taken, 12);
  EXPECT_EQ(camera.captures, 12);
  const json doc = json::parse(ReadFileToString(dir / "acquisition.json"));
  ASSERT_EQ(doc["records"].size(), 12u);
  // Every view at slice 0 first, then the rail steps.
  const json& first = doc["records"][0];
  EXPECT_EQ(first["view"], "t0_p00");
  EXPECT_EQ(first["slice"], 0);
  EXPECT_EQ(first["file"], "raw/t0_p00_s00.txt");
  const json& seventh = doc["records"][6];
  EXPECT_EQ(seventh["view"], "t0_p00");
  EXPECT_EQ(seventh["slice"], 1);
  EXPECT_DOUBLE_EQ(seventh["rail_mm"].get<double>(), 1.5);
  for (const json& r : doc["records"]) {
    const fs::path file = dir / r["file"].get<std::string>();
    EXPECT_EQ(r["checksum"], FileChecksum(file));
    // The camera saw the pose the motors reported, which is the target.
    EXPECT_DOUBLE_EQ(r["measured"]["pan_deg"].get<double>(),
                     r["pan_deg"].get<double>());
    EXPECT_DOUBLE_EQ(r["measured"]["rail_mm"].get<double>(),
                     r["rail_mm"].get<double>());
    EXPECT_TRUE(r.contains("time"));
  }
  EXPECT_EQ(Comparable(dir), Reference());
}

TEST(AcquisitionRunTest, TheCameraSeesWhereTheMotorsStopped) {
  const fs::path dir = testing::FreshTempDir("acq_run_coarse");
  PoseCamera camera;
  EXPECT_TRUE(
      Acquire(dir, camera, FastOptions(false), CoarseSteps()).complete());
  const json doc = json::parse(ReadFileToString(dir / "acquisition.json"));
  const json& r = doc["records"][7];  // t0_p01_s01
  ASSERT_EQ(r["file"], "raw/t0_p01_s01.txt");
  EXPECT_DOUBLE_EQ(r["pan_deg"].get<double>(), 120.0);  // planned
  EXPECT_DOUBLE_EQ(r["rail_mm"].get<double>(), 1.5);
  // 1067 and 4 whole steps: the camera got these, not the plan's.
  EXPECT_NEAR(r["measured"]["pan_deg"].get<double>(), 1067 / (3200.0 / 360),
              1e-3);
  EXPECT_DOUBLE_EQ(r["measured"]["rail_mm"].get<double>(), 1.6);
  const std::string seen = ReadFileToString(dir / "raw" / "t0_p01_s01.txt");
  EXPECT_NE(seen.find(" 1.600"), std::string::npos) << seen;
  EXPECT_EQ(seen.find("120.000"), std::string::npos) << seen;
}

TEST(AcquisitionRunTest, RefusesAStartedFolderWithoutResume) {
  const fs::path dir = testing::FreshTempDir("acq_run_refuse");
  PoseCamera camera;
  Acquire(dir, camera, FastOptions(false));
  try {
    Acquire(dir, camera, FastOptions(false));
    FAIL() << "shot into a started folder";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--resume"), std::string::npos);
  }
  // A real run is not resumed as a simulated one (or the other way).
  AcquisitionOptions simulated = FastOptions(true);
  simulated.simulated = true;
  EXPECT_THROW(Acquire(dir, camera, simulated), Error);
  // --resume on a complete run takes nothing.
  const AcquisitionSummary s = Acquire(dir, camera, FastOptions(true));
  EXPECT_EQ(s.taken, 0);
  EXPECT_EQ(s.already_done, 12);
}

TEST(AcquisitionRunTest, RetriesTransientErrorsUpToTheLimit) {
  const fs::path dir = testing::FreshTempDir("acq_run_retry");
  PoseCamera camera;
  camera.fail = [](int capture) { return capture == 3 || capture == 4; };
  const AcquisitionSummary s = Acquire(dir, camera, FastOptions(false));
  EXPECT_TRUE(s.complete());
  EXPECT_EQ(s.retries, 2);
  EXPECT_EQ(Comparable(dir), Reference());

  const fs::path dir2 = testing::FreshTempDir("acq_run_retry_limit");
  PoseCamera broken;
  broken.fail = [](int capture) { return capture >= 5; };
  try {
    Acquire(dir2, broken, FastOptions(false));
    FAIL() << "no error";
  } catch (const DeviceError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("shot 5/12"), std::string::npos) << m;
    EXPECT_NE(m.find("after 2 retries"), std::string::npos) << m;
    EXPECT_NE(m.find("4 shots are safe"), std::string::npos) << m;
    EXPECT_NE(m.find("--resume"), std::string::npos) << m;
  }
}

TEST(AcquisitionRunTest, AHardErrorStopsAndResumeCompletes) {
  const fs::path dir = testing::FreshTempDir("acq_run_hard");
  PoseCamera camera;
  camera.fail_transient = false;
  camera.fail = [](int capture) { return capture == 8; };
  try {
    Acquire(dir, camera, FastOptions(false));
    FAIL() << "no error";
  } catch (const DeviceError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("stopped at shot 8/12 (t0_p01_s01"), std::string::npos)
        << m;
    EXPECT_NE(m.find("ento3d acquire " + dir.string() + " --resume"),
              std::string::npos)
        << m;
    EXPECT_EQ(camera.captures, 8);  // not retried
  }
  PoseCamera good;
  const AcquisitionSummary s = Acquire(dir, good, FastOptions(true));
  EXPECT_EQ(s.already_done, 7);
  EXPECT_EQ(s.taken, 5);
  EXPECT_EQ(good.captures, 5);
  EXPECT_EQ(Comparable(dir), Reference());
}

TEST(AcquisitionRunTest, ADisconnectStopsWithTheResumeHint) {
  const fs::path dir = testing::FreshTempDir("acq_run_disconnect");
  GrblEmulatorOptions faulty;
  faulty.faults.disconnect_at_line = 6;  // $X, $$, moves 1..3, then gone
  GrblEmulator emulator(faulty);
  GrblController controller(OpenTermiosTransport(emulator.port(), 115200),
                            EmulatedRig::Options());
  controller.Connect();
  PoseCamera camera;
  try {
    RunAcquisition(dir, RigModel(SmallRig()), controller, camera,
                   FastOptions(false));
    FAIL() << "no error";
  } catch (const DeviceError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("shot 4/12"), std::string::npos) << m;
    EXPECT_NE(m.find("connection lost"), std::string::npos) << m;
    EXPECT_NE(m.find("--resume"), std::string::npos) << m;
  }
  PoseCamera again;
  Acquire(dir, again, FastOptions(true));
  EXPECT_EQ(again.captures, 9);
  EXPECT_EQ(Comparable(dir), Reference());
}

TEST(AcquisitionRunTest, CtrlCStopsBetweenShots) {
  const fs::path dir = testing::FreshTempDir("acq_run_cancel");
  std::atomic<bool> cancel{false};
  AcquisitionOptions options = FastOptions(false);
  options.cancel = &cancel;
  options.checkpoint = [&](const char* point, int shot) {
    if (std::string(point) == "recorded" && shot == 2) cancel = true;
  };
  PoseCamera camera;
  try {
    Acquire(dir, camera, options);
    FAIL() << "not interrupted";
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("interrupted before shot 4/12"),
              std::string::npos)
        << e.what();
  }
  PoseCamera again;
  Acquire(dir, again, FastOptions(true));
  EXPECT_EQ(again.captures, 9);
  EXPECT_EQ(Comparable(dir), Reference());
}

// Runs the acquisition in a child process that SIGKILLs itself at `point`
// of shot `shot`, then resumes here.
void KillAndResume(const std::string& name, const char* point, int shot,
                   bool tear_log_tail, bool coarse = false) {
  const GrblEmulatorOptions emulated =
      coarse ? CoarseSteps() : GrblEmulatorOptions{};
  Reference(coarse);  // made before the fork, not in the child
  const fs::path dir = testing::FreshTempDir("acq_run_kill_" + name);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    AcquisitionOptions options = FastOptions(false);
    options.checkpoint = [&](const char* at, int index) {
      if (index == shot && std::string(at) == point) raise(SIGKILL);
    };
    try {
      PoseCamera camera;
      Acquire(dir, camera, options, emulated);
    } catch (...) {
    }
    _exit(3);  // not killed: the test fails below
  }
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
      << "child was not killed at " << point << " of shot " << shot;
  if (tear_log_tail) {  // as if the power went during the record's write
    std::string text = ReadFileToString(dir / "acquisition.json");
    text.resize(text.size() - 20);
    WriteFileAtomically(dir / "acquisition.json", text);
  }
  PoseCamera camera;
  const AcquisitionSummary s =
      Acquire(dir, camera, FastOptions(true), emulated);
  EXPECT_TRUE(s.complete());
  EXPECT_EQ(s.already_done + s.adopted + camera.captures, 12)
      << "a shot was lost or taken twice";
  EXPECT_EQ(s.log_repaired, tear_log_tail);
  if (std::string(point) == "captured") {
    EXPECT_EQ(s.adopted, 1);
  }
  EXPECT_EQ(Comparable(dir), Reference(coarse)) << "killed at " << point;
}

TEST(AcquisitionRunTest, ResumesAfterAKillBeforeTheFirstShot) {
  KillAndResume("moved0", "moved", 0, false);
}
TEST(AcquisitionRunTest, ResumesAfterAKillBetweenFileAndRecord) {
  KillAndResume("captured5", "captured", 5, false);
}
TEST(AcquisitionRunTest, ResumesAfterAKillAfterARecord) {
  KillAndResume("recorded6", "recorded", 6, false);
}
TEST(AcquisitionRunTest, ResumesAfterAKillOnTheLastShot) {
  KillAndResume("captured11", "captured", 11, false);
}
TEST(AcquisitionRunTest, ResumesAfterAKillThatTornTheLog) {
  KillAndResume("torn", "recorded", 8, true);
}
// The kept file's record holds the whole steps the motors stop at, as the
// uninterrupted run's does (shot 7 is pan 120, rail 1.5).
TEST(AcquisitionRunTest, ResumesAfterAKillBetweenFileAndRecordOnCoarseSteps) {
  KillAndResume("captured7_coarse", "captured", 7, false, /*coarse=*/true);
}

}  // namespace
}  // namespace ento3d
