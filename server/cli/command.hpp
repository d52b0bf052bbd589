// A subcommand of `bead`: each registers itself and its options on the app (add_*_command) and
// is run once the command line has been parsed to it.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <utility>

namespace bead::server {

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;  // the process exit code
};

// A subcommand `name` whose options are bound to the fields of an Options it owns; `run` gets
// them once parsed. `add_options(CLI::App&, Options&)` registers them.
template <class Options, class AddOptions, class Run>
Command make_command(CLI::App& parent, const char* name, const char* description,
                     AddOptions add_options, Run run) {
  auto options = std::make_shared<Options>();
  CLI::App* app = parent.add_subcommand(name, description);
  add_options(*app, *options);
  return Command{app, [options, run = std::move(run)] { return run(*options); }};
}

}  // namespace bead::server
