// quadstep: the command line. Every subcommand validates its input and exits with code 2 and a
// one-line message on bad input; results are written through temporary names.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "apps/commands.h"
#include "quadstep/core/error.h"

int main(int argc, char** argv) {
  using namespace quadstep;
  CLI::App app{"quadstep: terrain-aware quadruped locomotion (HyQ in MuJoCo)"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "Help for every subcommand");
  apps::register_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "quadstep: %s\n", e.what());
    return 2;
  } catch (const InputError& e) {
    std::fprintf(stderr, "quadstep: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "quadstep: error: %s\n", e.what());
    return 1;
  }
  return apps::exit_code();
}
