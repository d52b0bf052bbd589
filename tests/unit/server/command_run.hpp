#pragma once

// Runs a `bead` subcommand's function in-process with its stdout and stderr captured.

#include <gtest/gtest.h>

#include <string>

namespace bead::server::testing {

struct CommandRun {
  int status = 0;
  std::string out;
  std::string err;
};

template <class F>
CommandRun run_captured(F command) {
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  CommandRun r;
  r.status = command();
  r.out = ::testing::internal::GetCapturedStdout();
  r.err = ::testing::internal::GetCapturedStderr();
  return r;
}

}  // namespace bead::server::testing
