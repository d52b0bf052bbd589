// bead.conf: a subcommand's options in a file (`bead serve --config FILE`), read by CLI11 as
// `key = value` lines under a `[serve]` section, the keys being the long option names; what the
// command line gives overrides the file.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace bead::server {

// Registers `--config FILE` on `bead` (a key the subcommand does not know is an error).
void add_config_option(CLI::App& bead);

// The configuration file of `command`'s options, as parsed: each option documented by its help,
// set (key = value) when it was given, else its default commented out.
std::string config_text(const CLI::App& command);

}  // namespace bead::server
