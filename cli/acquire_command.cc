// ento3d acquire FOLDER: shoot the rig.yaml plan on the real rig (GRBL over
// serial, camera over libgphoto2) or, with --simulate, on a GRBL emulator
// with a camera that renders the synth specimen; --resume continues an
// interrupted run; --list-ports shows serial ports and cameras.
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli/commands.h"
#include "cli/simulated_camera.h"
#include "core/error.h"
#include "core/rig_config_io.h"
#include "rigctl/acquisition_run.h"
#include "rigctl/gphoto2_camera.h"
#include "rigctl/grbl_controller.h"
#include "rigctl/grbl_emulator.h"
#include "rigctl/hardware_config.h"

namespace fs = std::filesystem;

namespace ento3d::cli {
namespace {

struct AcquireCommandOptions {
  std::string folder;           // specimen folder holding rig.yaml
  bool simulate = false;        // GRBL emulator + rendered camera
  bool resume = false;          // continue an interrupted run
  bool list_ports = false;      // list serial ports and cameras, then stop
  double simulate_move_ms = 5;  // each emulated move's duration
  uint32_t seed = 1;            // the simulated specimen
};

std::atomic<bool> g_interrupted{false};
void OnInterrupt(int) { g_interrupted = true; }

// Ctrl-C stops after the shot in flight (the motors are held and reset if
// it comes during a move); a second Ctrl-C kills as usual.
class InterruptScope {
 public:
  InterruptScope() {
    g_interrupted = false;
    struct sigaction action {};
    action.sa_handler = OnInterrupt;
    action.sa_flags = SA_RESETHAND;
    sigaction(SIGINT, &action, &previous_);
  }
  ~InterruptScope() { sigaction(SIGINT, &previous_, nullptr); }

 private:
  struct sigaction previous_ {};
};

void ListPorts() {
  const std::vector<SerialPortInfo> ports = ListSerialPorts();
  std::printf("serial ports (hardware.serial.port):%s\n",
              ports.empty() ? " none found" : "");
  for (const SerialPortInfo& p : ports) {
    std::printf("  %-16s %s%s%s\n", p.name.c_str(), p.description.c_str(),
                p.usb_id.empty() ? "" : "  usb ", p.usb_id.c_str());
  }
  const std::vector<DetectedCamera> cameras = DetectGphoto2Cameras();
  std::printf("cameras (hardware.camera.model / port):%s\n",
              cameras.empty() ? " none found" : "");
  for (const DetectedCamera& c : cameras)
    std::printf("  %-24s %s\n", c.model.c_str(), c.port.c_str());
}

void RunAcquireCommand(const AcquireCommandOptions& c) {
  if (c.list_ports) {
    ListPorts();
    return;
  }
  Require<OptionError>(!c.folder.empty(),
                       "acquire: give the specimen folder (it must hold a "
                       "rig.yaml: ento3d rig --write-default FOLDER/rig.yaml)");
  Require<OptionError>(c.simulate_move_ms >= 0, "--simulate-move-ms ",
                       c.simulate_move_ms, ": must be >= 0");
  const fs::path yaml = fs::path(c.folder) / "rig.yaml";
  std::error_code ec;
  Require<FileError>(fs::is_regular_file(yaml, ec), yaml.string(),
                     ": missing; write one with ento3d rig --write-default ",
                     yaml.string(),
                     " and edit its acquisition and hardware "
                     "sections");
  const RigModel rig(LoadRigConfig(yaml));
  HardwareConfig hardware = LoadHardwareConfig(yaml);

  AcquisitionOptions options;
  options.resume = c.resume;
  options.policy = hardware.run;
  options.simulated = c.simulate;
  options.cancel = &g_interrupted;

  std::unique_ptr<GrblEmulator> emulator;
  std::unique_ptr<StillCamera> camera;
  if (c.simulate) {
    GrblEmulatorOptions emulated;
    emulated.move_seconds = c.simulate_move_ms / 1000.0;
    emulator = std::make_unique<GrblEmulator>(emulated);
    hardware.serial.port = emulator->port();
    hardware.serial.transport = "termios";
    hardware.motion.boot_wait_ms = 0;
    hardware.motion.poll_interval_ms = 2;
    options.policy.settle_ms = 0;
    options.policy.retry_wait_ms = 10;
    camera = MakeSimulatedCamera(rig.config(), {c.seed});
  }
  Require<OptionError>(!hardware.serial.port.empty(), yaml.string(),
                       ": hardware.serial.port is empty; name the GRBL "
                       "board's port (ento3d acquire --list-ports lists them) "
                       "or pass --simulate");
  // The camera first: a missing camera stops the run before any move.
  if (!camera) camera = OpenGphoto2Camera(hardware.camera);
  InterruptScope interrupt_scope;
  GrblController controller(OpenSerialTransport(hardware.serial),
                            hardware.motion);
  controller.SetCancelFlag(&g_interrupted);
  controller.Connect();
  const AcquisitionSummary summary =
      RunAcquisition(c.folder, rig, controller, *camera, options);
  std::fputs(summary.Report().c_str(), stdout);
}

}  // namespace

void AddAcquireCommand(CLI::App& app) {
  auto options = std::make_shared<AcquireCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "acquire",
      "Shoot the rig.yaml plan (tilts x pans x focus slices) into raw/ and "
      "acquisition.json: GRBL motors over serial and a libgphoto2 camera "
      "(rig.yaml hardware section), or a full simulation");
  cmd->add_option("folder", options->folder,
                  "Specimen folder holding rig.yaml");
  cmd->add_flag("--simulate", options->simulate,
                "Use a GRBL emulator on a pseudo-terminal and a camera that "
                "renders the synth specimen from the motors' position");
  cmd->add_flag("--resume", options->resume,
                "Continue an interrupted run with its first missing shot");
  cmd->add_flag("--list-ports", options->list_ports,
                "List serial ports and cameras, then stop");
  cmd->add_option("--simulate-move-ms", options->simulate_move_ms,
                  "With --simulate: time each emulated move takes")
      ->capture_default_str();
  cmd->add_option("--seed", options->seed,
                  "With --simulate: seed of the specimen and the noise (as "
                  "ento3d synth --seed)")
      ->capture_default_str();
  cmd->callback([options] { RunAcquireCommand(*options); });
}

}  // namespace ento3d::cli
