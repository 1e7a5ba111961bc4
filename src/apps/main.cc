// quadstep: the command line. Every subcommand validates its input and exits with code 2 and a
// one-line message on bad input; results are written through temporary names.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <functional>
#include <iostream>
#include <string>

#include "apps/commands.h"
#include "quadstep/core/error.h"

int main(int argc, char** argv) {
  using namespace quadstep;
  CLI::App app{"quadstep: terrain-aware quadruped locomotion (HyQ in MuJoCo)"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "Help for every subcommand");
  apps::register_commands(app);
  // A first word that is neither an option nor a command: named, with the commands there are
  // (CLI11 would only say that a subcommand is required).
  if (argc > 1 && argv[1][0] != '-') {
    bool known = false;
    std::string names;
    const CLI::App& const_app = app;  // (the const overload: the non-const one is ambiguous)
    for (const CLI::App* sub : const_app.get_subcommands(std::function<bool(const CLI::App*)>{})) {
      known = known || sub->check_name(argv[1]);
      if (!sub->get_group().empty()) names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      std::fprintf(stderr, "quadstep: '%s' is not a command (commands: %s)\n", argv[1],
                   names.c_str());
      return 2;
    }
  }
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
