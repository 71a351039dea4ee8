// ento3d: photographs of small specimens -> metric 3D models.
#include <cctype>
#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>

#include "cli/commands.h"
#include "core/error.h"
#include "core/version.h"

namespace {

// Exit codes: 0 success, 2 bad input or usage (a clear one-line message),
// 1 an unexpected internal failure.
constexpr int kExitBadInput = 2;
constexpr int kExitInternal = 1;

// The first word that is not a flag, when it names no subcommand (a typo,
// or a command of another tool): otherwise CLI11 answers "A subcommand is
// required", and "WORD --help" prints the main help with exit code 0.
const char* UnknownSubcommand(const CLI::App& app, int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (argv[i][0] == '-') continue;
    for (const CLI::App* sub : app.get_subcommands({}))
      if (sub->get_name() == argv[i]) return nullptr;
    return argv[i];
  }
  return nullptr;
}

// CLI11 takes the next word as a flag's value even when it is another flag
// ("--perturb --seed 3" -> "Could not convert: --perturb = --seed"): say
// that the flag lacks its value.
std::string UsageMessage(const CLI::App* app, const CLI::Error& e) {
  const std::string what = e.what();
  const std::string prefix = "Could not convert: ";
  const size_t equals = what.find(" = -");
  if (what.rfind(prefix, 0) == 0 && equals != std::string::npos &&
      equals + 4 < what.size() &&
      !std::isdigit(static_cast<unsigned char>(what[equals + 4])) &&
      what[equals + 4] != '.') {
    const std::string flag = what.substr(prefix.size(), equals - prefix.size());
    return "ento3d: " + flag + " needs a value (the next word is the flag " +
           what.substr(equals + 3) + "); see --help\n";
  }
  return CLI::FailureMessage::simple(app, e);
}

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
  app.failure_message(UsageMessage);
  if (const char* unknown = UnknownSubcommand(app, argc, argv)) {
    std::fprintf(stderr,
                 "ento3d: unknown subcommand '%s' (see ento3d --help for "
                 "the list)\n",
                 unknown);
    return kExitBadInput;
  }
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
