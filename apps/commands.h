#pragma once
// Subcommands of the `shoal` tool, one file each. Each adds itself to the app and does its work
// in its callback; errors propagate as shoal::Error and are printed by main.
#include <CLI/CLI.hpp>

namespace shoal::cli {

void add_bench_command(CLI::App& app);
void add_envs_command(CLI::App& app);

}  // namespace shoal::cli
