// The `shoal` command line: parses arguments, calls library code, prints results.
#include <CLI/CLI.hpp>
#include <iostream>

#include "apps/commands.h"
#include "core/error.h"

int main(int argc, char** argv) {
  CLI::App app{"shoal: batched RL environments and learners on the CPU"};
  app.require_subcommand(1);
  shoal::cli::add_bench_command(app);
  shoal::cli::add_envs_command(app);
  shoal::cli::add_render_command(app);
  shoal::cli::add_trace_command(app);
  shoal::cli::add_nexting_command(app);
  shoal::cli::add_mnist_command(app);
  shoal::cli::add_sweep_command(app);
  shoal::cli::add_worldmodel_command(app);
  shoal::cli::add_a3c_command(app);
  shoal::cli::add_levels_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const shoal::Error& e) {
    std::cerr << "shoal: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
