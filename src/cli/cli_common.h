// What every subcommand does with its command line: parse with CLI11, turn --help and usage
// errors into exit codes, and apply the shared --quiet / --progress / --threads flags.
#pragma once

#include <CLI/CLI.hpp>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/log.h"
#include "core/text.h"
#include "core/threads.h"

namespace ironkit::cli {

// Exit codes shared by the subcommands: 0 done, 1 error (bad input, one line naming the file),
// 2 usage, 3 an accuracy gate failed (eval --require), 4 nothing to iron (no board plane or
// no garment in the scan).
constexpr int kExitGateFailed = 3;
constexpr int kExitNothingToIron = 4;

// A CLI11 check: the whole value is one finite number in [lo, hi] (CLI::Range lets NaN through).
inline CLI::Validator FiniteRange(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        char* stop = nullptr;
        errno = 0;
        const double v = std::strtod(text.c_str(), &stop);
        if (text.empty() || *stop != '\0' || errno == ERANGE || !std::isfinite(v) || v < lo || v > hi)
          return "'" + text + "' is not a finite number in [" + CLI::detail::to_string(lo) + ", " +
                 CLI::detail::to_string(hi) + "]";
        return std::string();
      },
      "FINITE in [" + CLI::detail::to_string(lo) + ", " + CLI::detail::to_string(hi) + "]");
}

// What a command returns when CLI11's parse throws: 0 after --help (printed by CLI11), else
// 2 after one line "ironkit CMD: problem (see --help)" on stderr (the app's name is the
// command; bytes that are not UTF-8 escaped).
inline int ExitForParseError(CLI::App& app, const CLI::ParseError& e) {
  if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e) == 0 ? 0 : 2;
  std::fprintf(stderr, "%s: %s (see --help)\n", app.get_name().c_str(), EscapeInvalidUtf8(e.what(), true).c_str());
  return 2;
}

// Returns -1 when the command should run, else the exit code to return (0 after --help,
// 2 after a usage error). The flags are read after parsing (they are bound to app options).
inline int ParseCommandLine(CLI::App& app, int argc, char** argv, const bool& quiet, const bool& progress,
                            const int* threads = nullptr) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ExitForParseError(app, e);
  }
  if (quiet) log::SetLevel(log::Level::kQuiet);
  if (progress) log::SetProgress(true);
  if (threads && *threads > 0) SetDefaultThreads(*threads);
  return -1;
}

}  // namespace ironkit::cli
