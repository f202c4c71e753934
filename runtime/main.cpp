// munsat-run: runs a DEM scene (TOML, SI units); with no scene, the embedded default scene.
#include "runtime/cli.hpp"
#include "runtime/omp_wait.hpp"

int main(int argc, char** argv) {
  munsat::runtime::choose_omp_wait(argv);  // may re-execute this program with a bounded OpenMP spin
  return munsat::runtime::run_cli(argc, argv);
}
