#include "server/cli/cli.hpp"

#include <iostream>
#include <string>
#include <vector>

#include "server/cli/analyze_command.hpp"
#include "server/cli/backup_command.hpp"
#include "server/cli/check_command.hpp"
#include "server/cli/command.hpp"
#include "server/cli/config_file.hpp"
#include "server/cli/export_command.hpp"
#include "server/cli/openapi_command.hpp"
#include "server/cli/reanalyze_command.hpp"
#include "server/cli/serve_command.hpp"
#include "server/cli/simulate_command.hpp"
#include "server/cli/trajectory_command.hpp"
#include "server/cli/user_command.hpp"

namespace bead::server {

int run_cli(int argc, char** argv) {
  CLI::App app{"Bead: robot-mediated arm therapy server and simulator"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("bead ") + BEAD_VERSION);
  add_config_option(app);
  const std::vector<Command> commands = {
      add_serve_command(app),   add_simulate_command(app),  add_trajectory_command(app),
      add_analyze_command(app), add_reanalyze_command(app), add_backup_command(app),
      add_check_command(app),   add_export_command(app),    add_user_command(app),
      add_openapi_command(app),
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::ConfigError& e) {
    std::cerr << "bead: --config: " << e.what()
              << " (a key that is no option of the subcommand, or a line that is not key = value"
                 "; `bead serve --print-config` writes a valid file)\n";
    return 2;
  } catch (const CLI::ParseError& e) {
    // --help is a success; every usage error exits 2, as bad input does after parsing.
    return app.exit(e) == 0 ? 0 : 2;
  }
  for (const Command& command : commands)
    if (command.app->parsed()) return command.run();
  return 2;
}

}  // namespace bead::server
