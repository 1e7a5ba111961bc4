#pragma once
#include <CLI/CLI.hpp>

namespace quadstep::apps {

// Adds every subcommand to `app`; each runs from its parse callback.
void register_commands(CLI::App& app);
// The exit code the subcommand that ran asked for (0 on success).
int exit_code();

}  // namespace quadstep::apps
