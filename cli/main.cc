// ento3d: photographs of small specimens -> metric 3D models.
#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>

#include "cli/commands.h"
#include "core/error.h"
#include "core/version.h"

namespace {

// Exit codes: 0 success, 2 bad input or usage (a clear one-line message),
// 1 an unexpected internal failure.
constexpr int kExitBadInput = 2;
constexpr int kExitInternal = 1;

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "ento3d " ENTO3D_VERSION
      ": turns multi-view photographs of small specimens into metric 3D "
      "models.\nEvery step reads and writes a specimen folder (see "
      "README.md)."};
  app.set_version_flag("--version", "ento3d " ENTO3D_VERSION);
  app.require_subcommand(1);
  ento3d::cli::AddRigCommand(app);
  ento3d::cli::AddInfoCommand(app);
  ento3d::cli::AddSynthCommand(app);
  ento3d::cli::AddEvalCommand(app);
  ento3d::cli::AddColmapCommands(app);
  ento3d::cli::AddDensifyCommand(app);
  ento3d::cli::AddMeshCommands(app);
  ento3d::cli::AddStackingCommands(app);
  ento3d::cli::AddRefineCommand(app);
  ento3d::cli::AddBatchCommands(app);
  ento3d::cli::AddAcquireCommand(app);
  ento3d::cli::AddRunCommands(app);
  ento3d::cli::AddReportCommands(app);
  ento3d::cli::AddSfmCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  } catch (const ento3d::cli::ExitStatus& e) {
    return e.code;
  } catch (const ento3d::Error& e) {
    std::fprintf(stderr, "ento3d: error: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ento3d: internal error: %s\n", e.what());
    return kExitInternal;
  }
  return 0;
}
