// pbdwood: simulate a wood scene with position-based dynamics. Usage and exit codes:
// docs/programs.md; `pbdwood --help`, `pbdwood SUBCOMMAND --help`.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <string>

#include "commands.hpp"
#include "wood/exit_codes.hpp"

int main(int argc, char** argv) {
  CLI::App app{"pbdwood: simulate wood with position-based dynamics", "pbdwood"};
  app.require_subcommand(1);
  // One line naming the problem and where the usage is, instead of CLI11's two.
  app.failure_message([](const CLI::App* a, const CLI::Error& e) {
    std::string command = a->get_name();
    for (const CLI::App* sub : a->get_subcommands()) command += " " + sub->get_name();
    // A first word that is no subcommand is left over, and CLI11 reports the missing one.
    std::string what = e.what();
    if (a->get_subcommands().empty() && !a->remaining().empty()) {
      const std::string word = a->remaining().front();
      what = (word.starts_with('-') ? "unknown option '" : "unknown subcommand '") + word + "'";
    }
    return "pbdwood: error: " + what + " (see " + command + " --help)\n";
  });
  pbdwood::app::Action action;
  pbdwood::app::add_run_command(app, action);
  pbdwood::app::add_prep_command(app, action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help is a ParseError with CLI11's exit code 0: usage on stdout.
    return app.exit(e) == 0 ? wood::exit_code::ok : wood::exit_code::bad_input;
  }
  try {
    return action();
  } catch (const std::exception& e) {
    std::cerr << "pbdwood: error: " << e.what() << '\n';
    return wood::exit_code::error;
  }
}
