// export-yade: writes a munsat table in YADE's capillary text format (cli.hpp). Placeholder
// registration only until the exporter lands; the subcommand is not advertised before that.
#include "tablegen/cli.hpp"

namespace munsat::tablegen::cli {
void add_yade_commands(CLI::App&) {}
}  // namespace munsat::tablegen::cli
