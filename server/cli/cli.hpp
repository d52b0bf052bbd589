#pragma once

namespace bead::server {

// `bead` and its subcommands (server/cli/*_command.hpp); returns the process exit code.
int run_cli(int argc, char** argv);

}  // namespace bead::server
