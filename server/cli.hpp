#pragma once

namespace bead::server {

// `bead` and its subcommands (serve, simulate); returns the process exit code.
int run_cli(int argc, char** argv);

}  // namespace bead::server
