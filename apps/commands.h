#pragma once
// Subcommands of the `shoal` tool, one file each. Each adds itself to the app and does its work
// in its callback; errors propagate as shoal::Error and are printed by main.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>

namespace shoal::cli {

void add_bench_command(CLI::App& app);
void add_envs_command(CLI::App& app);
void add_render_command(CLI::App& app);
void add_trace_command(CLI::App& app);
void add_nexting_command(CLI::App& app);
void add_mnist_command(CLI::App& app);
void add_sweep_command(CLI::App& app);
void add_worldmodel_command(CLI::App& app);
void add_a3c_command(CLI::App& app);
void add_levels_command(CLI::App& app);

// Parses a JSON command-line value; InvalidArgument naming the option and the text on error.
nlohmann::json parse_json_option(const std::string& option, const std::string& text);

}  // namespace shoal::cli
