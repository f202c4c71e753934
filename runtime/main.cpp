// munsat-run: runs a DEM scene (TOML, SI units); with no scene, the embedded default scene.
#include "runtime/cli.hpp"

int main(int argc, char** argv) { return munsat::runtime::run_cli(argc, argv); }
