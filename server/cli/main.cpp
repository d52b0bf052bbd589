#include "server/cli/cli.hpp"

int main(int argc, char** argv) {
  return bead::server::run_cli(argc, argv);
}
