#pragma once
// Subcommand groups of munsat-tablegen; each registers its subcommands on the app.
#include <CLI/CLI.hpp>

namespace munsat::tablegen::cli {

void add_bridge_commands(CLI::App& app);  // solve, rupture         (cli_bridge.cpp)
void add_table_commands(CLI::App& app);   // generate, query        (cli_table.cpp)
void add_yade_commands(CLI::App& app);    // export-yade            (cli_yade.cpp)

}  // namespace munsat::tablegen::cli
