#pragma once
// Subcommand groups of munsat-tablegen; each registers its subcommands on the app.
#include <CLI/CLI.hpp>

namespace munsat::tablegen::cli {

void add_bridge_commands(CLI::App& app);  // solve, rupture         (cli_bridge.cpp)
void add_table_commands(CLI::App& app);   // generate, query, export-yade (cli_table.cpp)

}  // namespace munsat::tablegen::cli
