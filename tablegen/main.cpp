// munsat-tablegen: liquid-bridge solutions of the Laplace-Young equation and capillary tables.
#include <cstdio>
#include <exception>

#include "common/input_error.hpp"
#include "tablegen/cli.hpp"

int main(int argc, char** argv) {
  CLI::App app{"munsat-tablegen: Laplace-Young liquid bridges between two spheres, and HDF5 tables of them"};
  app.set_version_flag("--version", MUNSAT_VERSION);
  app.require_subcommand(1);
  munsat::tablegen::cli::add_bridge_commands(app);
  munsat::tablegen::cli::add_table_commands(app);
  munsat::tablegen::cli::add_yade_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const munsat::InputError& e) {
    std::fprintf(stderr, "munsat-tablegen: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "munsat-tablegen: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
