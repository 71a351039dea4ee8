// The GRBL driver against the emulator on a pty: the protocol, and each
// injected fault. Moves take milliseconds; nothing depends on timing.
#include "rigctl/grbl_controller.h"

#include <fcntl.h>
#include <stdlib.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "rigctl/device_error.h"
#include "rigctl/grbl_emulator.h"

namespace ento3d {
namespace {

GrblOptions FastOptions() {
  GrblOptions o;
  o.boot_wait_ms = 0;
  o.reply_timeout_ms = 1000;  // generous: replies take microseconds
  o.poll_interval_ms = 1;
  o.move_timeout_s = 10;
  return o;
}

struct Rig {
  explicit Rig(GrblEmulatorOptions emulated = {},
               GrblOptions options = FastOptions())
      : emulator(emulated),
        controller(OpenTermiosTransport(emulator.port(), 115200), options) {}
  GrblEmulator emulator;
  GrblController controller;
};

// The message of the DeviceError `f` throws; fails the test if none.
template <typename F>
DeviceError Thrown(F f) {
  try {
    f();
  } catch (const DeviceError& e) {
    return e;
  }
  ADD_FAILURE() << "no DeviceError thrown";
  return DeviceError("", false);
}

// Connect sends two lines ($X to unlock, $$ for the steps per unit); the
// first move is line 3.
constexpr int kFirstMove = 3;

bool Contains(const DeviceError& e, const std::string& part) {
  return std::string(e.what()).find(part) != std::string::npos;
}

TEST(GrblControllerTest, ConnectsUnlocksAndMovesAbsolutely) {
  Rig rig;
  rig.controller.Connect();  // the emulator starts in alarm: $X unlocks
  EXPECT_NE(rig.controller.Describe().find("1.1h"), std::string::npos);
  rig.controller.MoveTo({45.0, 90.0, 2.5});
  const auto at = rig.emulator.MachinePosition();
  EXPECT_DOUBLE_EQ(at[0], 45.0);
  EXPECT_DOUBLE_EQ(at[1], 90.0);
  EXPECT_DOUBLE_EQ(at[2], 2.5);
  rig.controller.MoveTo({-45.0, 18.0, 2.5});  // absolute, not relative
  const RigPosition p = rig.controller.Position();
  EXPECT_NEAR(p.tilt_deg, -45.0, 1e-9);
  EXPECT_NEAR(p.pan_deg, 18.0, 1e-9);
  EXPECT_NEAR(p.rail_mm, 2.5, 1e-9);
  EXPECT_EQ(rig.controller.last_status().state, "Idle");
}

TEST(GrblControllerTest, ReturnsOnlyWhenTheMotorsStandAtTheTarget) {
  GrblEmulatorOptions slow;
  slow.move_seconds = 0.05;  // many status polls while it runs
  Rig rig(slow);
  rig.controller.Connect();
  rig.controller.MoveTo({10.0, 20.0, 1.0});
  const auto at = rig.emulator.MachinePosition();
  EXPECT_DOUBLE_EQ(at[0], 10.0);
  EXPECT_DOUBLE_EQ(at[1], 20.0);
  EXPECT_DOUBLE_EQ(at[2], 1.0);
}

TEST(GrblControllerTest, AcceptsTheNearestWholeStepAsTheTarget) {
  GrblEmulatorOptions coarse;  // 200 steps x 16 microsteps per turn, direct
  coarse.steps_per_unit = {3200.0 / 360, 3200.0 / 360, 2.5};
  Rig rig(coarse);
  rig.controller.Connect();  // reads $100-$102 from `$$`
  rig.controller.MoveTo({10.0, 33.3, 0.7});
  const RigPosition p = rig.controller.Position();
  EXPECT_NEAR(p.tilt_deg, 89 / (3200.0 / 360), 1e-3);  // 10.0125, not 10
  EXPECT_NEAR(p.pan_deg, 296 / (3200.0 / 360), 1e-3);
  EXPECT_NEAR(p.rail_mm, 0.8, 1e-9);
  // A lost line is still told from a move that ended half a step off.
  GrblEmulatorOptions lossy = coarse;
  lossy.faults.lose_line = kFirstMove;
  Rig lost(lossy);
  lost.controller.Connect();
  const DeviceError e = Thrown([&] {
    lost.controller.MoveTo({5.0, 6.0, 7.0});
  });
  EXPECT_TRUE(e.transient()) << e.what();
}

TEST(GrblControllerTest, AMoveThatNeverEndsIsHeldAndReset) {
  GrblEmulatorOptions stuck;
  stuck.move_seconds = 30;
  GrblOptions o = FastOptions();
  o.move_timeout_s = 0.1;
  Rig rig(stuck, o);
  rig.controller.Connect();
  const int resets_after_connect = rig.emulator.soft_resets();
  const DeviceError e = Thrown([&] { rig.controller.MoveTo({90, 0, 0}); });
  EXPECT_FALSE(e.transient());
  EXPECT_TRUE(Contains(e, "move not finished")) << e.what();
  EXPECT_EQ(rig.emulator.feed_holds(), 1);  // the motors were stopped
  EXPECT_EQ(rig.emulator.soft_resets(), resets_after_connect + 1);
}

TEST(GrblControllerTest, MapsAxesAndScales) {
  GrblOptions o = FastOptions();
  o.tilt = {'Z', 2.0};  // 2 GRBL units per degree
  o.pan = {'X', -1.0};  // reversed
  o.rail = {'Y', 10.0};
  Rig rig({}, o);
  rig.controller.Connect();
  rig.controller.MoveTo({10.0, 30.0, 0.5});
  const auto at = rig.emulator.MachinePosition();
  EXPECT_DOUBLE_EQ(at[0], -30.0);
  EXPECT_DOUBLE_EQ(at[1], 5.0);
  EXPECT_DOUBLE_EQ(at[2], 20.0);
  const RigPosition p = rig.controller.Position();
  EXPECT_NEAR(p.tilt_deg, 10.0, 1e-9);
  EXPECT_NEAR(p.pan_deg, 30.0, 1e-9);
  EXPECT_NEAR(p.rail_mm, 0.5, 1e-9);
}

TEST(GrblControllerTest, HomesWhenConfigured) {
  GrblOptions o = FastOptions();
  o.on_connect = "home";
  Rig rig({}, o);
  rig.controller.Connect();
  EXPECT_EQ(rig.controller.last_status().state, "Idle");
  rig.controller.MoveTo({1.0, 2.0, 3.0});
  EXPECT_DOUBLE_EQ(rig.emulator.MachinePosition()[2], 3.0);
}

TEST(GrblControllerTest, RefusesALockedBoardWhenToldNotToUnlock) {
  GrblOptions o = FastOptions();
  o.on_connect = "none";
  Rig rig({}, o);
  const DeviceError e = Thrown([&] { rig.controller.Connect(); });
  EXPECT_FALSE(e.transient());
  EXPECT_TRUE(Contains(e, "alarm")) << e.what();
  EXPECT_TRUE(Contains(e, "on_connect")) << e.what();
}

TEST(GrblControllerTest, ADroppedOkIsRecoveredByPolling) {
  GrblEmulatorOptions faulty;
  faulty.faults.drop_ok_at_line = kFirstMove;
  Rig rig(faulty);
  rig.controller.Connect();
  rig.controller.MoveTo({5.0, 6.0, 7.0});
  EXPECT_DOUBLE_EQ(rig.emulator.MachinePosition()[1], 6.0);
}

TEST(GrblControllerTest, ALostLineIsTransientAndARetrySucceeds) {
  GrblEmulatorOptions faulty;
  faulty.faults.lose_line = kFirstMove;
  Rig rig(faulty);
  rig.controller.Connect();
  const DeviceError e = Thrown([&] { rig.controller.MoveTo({5.0, 6.0, 7.0}); });
  EXPECT_TRUE(e.transient()) << e.what();
  EXPECT_DOUBLE_EQ(rig.emulator.MachinePosition()[0], 0.0);
  rig.controller.MoveTo({5.0, 6.0, 7.0});
  EXPECT_DOUBLE_EQ(rig.emulator.MachinePosition()[0], 5.0);
}

TEST(GrblControllerTest, ADroppedStatusReportIsPolledAgain) {
  GrblEmulatorOptions faulty;
  faulty.faults.drop_status_at_query = 3;  // the first poll of the move
  Rig rig(faulty);
  rig.controller.Connect();
  rig.controller.MoveTo({1.0, 1.0, 1.0});
  EXPECT_DOUBLE_EQ(rig.emulator.MachinePosition()[2], 1.0);
}

TEST(GrblControllerTest, AnErrorReplyIsAHardErrorWithItsMeaning) {
  GrblEmulatorOptions faulty;
  faulty.faults.error_at_line = kFirstMove;
  faulty.faults.error_code = 20;
  Rig rig(faulty);
  rig.controller.Connect();
  const DeviceError e = Thrown([&] { rig.controller.MoveTo({1.0, 2.0, 3.0}); });
  EXPECT_FALSE(e.transient());
  EXPECT_TRUE(Contains(e, "error:20")) << e.what();
  EXPECT_TRUE(Contains(e, "unsupported or invalid g-code")) << e.what();
  EXPECT_TRUE(Contains(e, "G90 G0 X1.000 Y2.000 Z3.000")) << e.what();
}

TEST(GrblControllerTest, AnAlarmDuringAMoveIsAHardError) {
  GrblEmulatorOptions faulty;
  faulty.move_seconds = 0.02;
  faulty.faults.alarm_at_line = kFirstMove;
  faulty.faults.alarm_code = 1;
  Rig rig(faulty);
  rig.controller.Connect();
  const DeviceError e = Thrown([&] { rig.controller.MoveTo({9.0, 9.0, 9.0}); });
  EXPECT_FALSE(e.transient());
  EXPECT_TRUE(Contains(e, "alarm") || Contains(e, "ALARM")) << e.what();
  EXPECT_LT(rig.emulator.MachinePosition()[0], 9.0);
}

TEST(GrblControllerTest, ADisconnectIsAHardError) {
  GrblEmulatorOptions faulty;
  faulty.faults.disconnect_at_line = kFirstMove;
  Rig rig(faulty);
  rig.controller.Connect();
  const DeviceError e = Thrown([&] { rig.controller.MoveTo({1.0, 0.0, 0.0}); });
  EXPECT_FALSE(e.transient());
  EXPECT_TRUE(Contains(e, "connection lost")) << e.what();
  EXPECT_TRUE(rig.emulator.disconnected());
}

TEST(GrblControllerTest, CancelHoldsAndResetsTheBoard) {
  GrblEmulatorOptions slow;
  slow.move_seconds = 30;  // would run far longer than the test
  Rig rig(slow);
  rig.controller.Connect();
  const int resets_after_connect = rig.emulator.soft_resets();
  std::atomic<bool> cancel{true};
  rig.controller.SetCancelFlag(&cancel);
  const DeviceError e = Thrown([&] { rig.controller.MoveTo({90, 0, 0}); });
  EXPECT_TRUE(Contains(e, "interrupted")) << e.what();
  EXPECT_EQ(rig.emulator.feed_holds(), 1);
  EXPECT_EQ(rig.emulator.soft_resets(), resets_after_connect + 1);
  EXPECT_LT(rig.emulator.MachinePosition()[0], 90.0);
}

TEST(GrblControllerTest, NoBannerMeansNoGrbl) {
  // A pty nobody answers on.
  const int master = posix_openpt(O_RDWR | O_NOCTTY);
  ASSERT_GE(master, 0);
  ASSERT_EQ(grantpt(master), 0);
  ASSERT_EQ(unlockpt(master), 0);
  GrblController controller(OpenTermiosTransport(ptsname(master), 115200),
                            FastOptions());
  const DeviceError e = Thrown([&] { controller.Connect(); });
  EXPECT_FALSE(e.transient());
  EXPECT_TRUE(Contains(e, "no GRBL banner")) << e.what();
  close(master);
}

TEST(GrblControllerTest, RefusesOtherFirmwareVersions) {
  GrblEmulatorOptions old;
  old.version = "0.9j";
  Rig rig(old);
  const DeviceError e = Thrown([&] { rig.controller.Connect(); });
  EXPECT_TRUE(Contains(e, "0.9j")) << e.what();
  EXPECT_TRUE(Contains(e, "1.1")) << e.what();
}

TEST(GrblControllerTest, OptionsAreChecked) {
  GrblOptions o;
  std::string error;
  EXPECT_TRUE(o.Check(&error)) << error;
  o.pan.letter = 'X';  // same as tilt
  EXPECT_FALSE(o.Check(&error));
  EXPECT_NE(error.find("pan.axis"), std::string::npos) << error;
  o = GrblOptions{};
  o.on_connect = "reboot";
  EXPECT_FALSE(o.Check(&error));
  EXPECT_NE(error.find("on_connect"), std::string::npos) << error;
}

TEST(GrblControllerTest, TermiosReportsAMissingPort) {
  const DeviceError e =
      Thrown([] { OpenTermiosTransport("/dev/pts/does-not-exist", 115200); });
  EXPECT_TRUE(Contains(e, "/dev/pts/does-not-exist")) << e.what();
}

}  // namespace
}  // namespace ento3d
