// The subcommands of the tetscan executable. Each add*Command registers its options on `app` and
// stores in `run` the action to call when that subcommand was chosen; the action returns the exit code.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>

namespace tetscan {

using CommandAction = std::function<int()>;

void addRenderCommand(CLI::App &app, CommandAction &run);
void addOracleCommand(CLI::App &app, CommandAction &run);
void addValidateCommand(CLI::App &app, CommandAction &run);
void addInfoCommand(CLI::App &app, CommandAction &run);
void addDiffCommand(CLI::App &app, CommandAction &run);

} // namespace tetscan
