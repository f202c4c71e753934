// munsat-tablegen: liquid-bridge solutions of the Laplace-Young equation and capillary tables.
#include <cstdio>
#include <exception>

#include "common/exit_status.hpp"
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
    // --help and --version are "errors" of status 0; every other parse error is bad input.
    return app.exit(e) == 0 ? munsat::kExitOk : munsat::kExitBadInput;
  } catch (const munsat::InputError& e) {
    std::fprintf(stderr, "munsat-tablegen: %s\n", e.what());
    return munsat::kExitBadInput;
  } catch (const munsat::FileFormatError& e) {
    std::fprintf(stderr, "munsat-tablegen: %s\n", e.what());
    return munsat::kExitBadInput;
  } catch (const munsat::IoError& e) {
    std::fprintf(stderr, "munsat-tablegen: write failed: %s\n", e.what());
    return munsat::kExitIoFailed;
  } catch (const munsat::RunFailure& e) {
    std::fprintf(stderr, "munsat-tablegen: %s\n", e.what());
    return munsat::kExitRunFailed;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "munsat-tablegen: out of memory\n");
    return munsat::kExitRunFailed;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "munsat-tablegen: internal error: %s\n", e.what());
    return munsat::kExitInternal;
  }
  return munsat::kExitOk;
}
