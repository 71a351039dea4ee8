// The command lines of the benchmark programs (CLI11): the set-up every
// program shares, the parse with its exit codes, and the flags several
// programs have.
//
//   Args args;
//   CLI::App app{"what it measures", "name_bench"};
//   bench::SetUpApp(app);  // before the flags
//   AddFlags(app, &args);
//   if (const std::optional<int> done = bench::Parse(app, argc, argv))
//     return *done;
#pragma once

#include <cstdio>
#include <optional>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>

namespace ento3d::bench {

// Exit code of a usage error: an unknown flag, a missing or bad value.
constexpr int kExitUsage = 2;

// A flag given twice takes its last value, and a usage error is one line,
// "NAME: what was wrong (see --help)". Call before adding the flags.
inline void SetUpApp(CLI::App& app) {
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.failure_message([](const CLI::App* failed, const CLI::Error& e) {
    return failed->get_name() + ": " + e.what() + " (see --help)\n";
  });
}

// Parses argv into app's flags. Returns the exit code when the program is
// done: 0 after --help (the help on stdout), kExitUsage after a usage
// error (reported on stderr); nothing when it should go on.
inline std::optional<int> Parse(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kExitUsage;
  }
  return std::nullopt;
}

// Accepts numbers of at least `minimum`; a value that is no number is left
// to the conversion, whose error names it.
inline CLI::Validator AtLeast(double minimum) {
  std::ostringstream bound;
  bound << minimum;
  return CLI::Validator(
      [minimum, text = bound.str()](std::string& value) -> std::string {
        double number = 0;
        if (!CLI::detail::lexical_cast(value, number) || number >= minimum)
          return {};
        return "value " + value + " is less than " + text;
      },
      "");
}

// A flag without a value that turns *setting off (a "--no-..." flag of a
// setting that is on by default).
inline CLI::Option* AddOffFlag(CLI::App& app, const std::string& name,
                               bool* setting, const std::string& help) {
  return app.add_flag_callback(
      name, [setting] { *setting = false; }, help);
}

// --runs R: how often each measurement is repeated (its time is the
// median), at least 1.
inline CLI::Option* AddRunsFlag(CLI::App& app, int* runs,
                                const std::string& help =
                                    "Runs of each measurement (at least 1); "
                                    "times are their median") {
  return app.add_option("--runs", *runs, help)
      ->check(AtLeast(1))
      ->capture_default_str();
}

// A view grid "TxP": T tilts by P pans (e.g. 3x20), both at least 1.
// Returns false, leaving *tilts and *pans, unless `text` is one.
inline bool ParseViewGrid(const std::string& text, int* tilts, int* pans) {
  int t = 0, p = 0;
  char x = 0, rest = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &t, &x, &p, &rest) != 3 ||
      x != 'x' || t < 1 || p < 1)
    return false;
  *tilts = t;
  *pans = p;
  return true;
}

// --views TxP into *tilts and *pans (their values the default shown).
inline CLI::Option* AddViewsFlag(CLI::App& app, int* tilts, int* pans,
                                 const std::string& help) {
  const std::string current =
      std::to_string(*tilts) + "x" + std::to_string(*pans);
  return app
      .add_option_function<std::string>(
          "--views",
          [tilts, pans](const std::string& text) {
            ParseViewGrid(text, tilts, pans);
          },
          help)
      ->type_name("TxP")
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            int t = 0, p = 0;
            return ParseViewGrid(text, &t, &p)
                       ? std::string()
                       : text + ": use TxP, tilts x pans, e.g. 3x20";
          },
          ""))
      ->default_str(current);
}

}  // namespace ento3d::bench
