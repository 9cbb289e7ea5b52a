#pragma once
// The subcommands of the pbdwood program. Each add_*_command registers its subcommand and options
// on `app`; when that subcommand is selected, parsing sets `action` to what main() runs after the
// whole command line has parsed. An action returns the exit code (wood/exit_codes.hpp).
#include <CLI/CLI.hpp>
#include <functional>

namespace pbdwood::app {

using Action = std::function<int()>;

/// `pbdwood run SCENE.json --out DIR [--quiet] [--vtk-frames N]`
void add_run_command(CLI::App& app, Action& action);

/// `pbdwood prep SCENE.json --out DIR [--quiet]`
void add_prep_command(CLI::App& app, Action& action);

}  // namespace pbdwood::app
