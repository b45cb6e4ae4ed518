// Command-line parsing shared by the programs (CLI11, header-only): --help and --version exit 0;
// every parse or validation error prints "<program>: error: <what>" and the hint to --help on
// stderr and exits 2, the documented status for bad input (CLI11's own codes, 100 and up, are
// not used).
#pragma once
#include <CLI/CLI.hpp>
#include <cstdio>
#include <optional>
#include <string>

namespace porelab {

// Parses argv into `app`; returns the exit status when the program must stop now (help: 0,
// an error: 2), or nullopt to go on.
inline std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv, const std::string& program) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string what = e.what();
    if (app.get_subcommands().empty() && argc > 1 && argv[1][0] != '-') {
      std::string commands;
      for (const CLI::App* s : app.get_subcommands({})) commands += (commands.empty() ? "" : ", ") + s->get_name();
      what = "unknown command '" + std::string(argv[1]) + "' (commands: " + commands + ")";
    }
    std::fprintf(stderr, "%s: error: %s\nRun '%s --help' for the commands and their options.\n", program.c_str(), what.c_str(),
                 program.c_str());
    return 2;
  }
  return std::nullopt;
}

}  // namespace porelab
