#pragma once

#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>

#include "db/accounts.hpp"
#include "server/cli/command.hpp"

namespace bead::server {

enum class UserAction { add, passwd, list, disable };

struct UserOptions {
  std::string db_path = "data/bead.db";
  std::string username;         // add, passwd, disable
  std::string role;             // add: "admin" | "therapist"
  bool password_stdin = false;  // add, passwd: required (the only way to give a password)
};

// The password `bead user add|passwd --password-stdin` reads: the first line of `in` without
// its line end ("\n" or "\r\n"). "invalid_field" (field "password") when `in` has no line.
engine::Result<std::string> read_password_line(std::istream& in);

// `bead user add --db FILE --username U --role admin|therapist --password-stdin`,
// `bead user passwd --db FILE --username U --password-stdin` (revokes the user's tokens),
// `bead user list --db FILE` (one JSON line per user, in id order),
// `bead user disable --db FILE --username U` (revokes the user's tokens).
// add, passwd and disable print the user's JSON line. The database must exist (the server
// creates it). The password is read from `in` (std::cin by default; when that is a terminal the
// echo is turned off while reading). Errors on stderr, naming the option (`--username: ...`),
// exit status 2.
int run_user(UserAction action, const UserOptions& options, std::istream& in);
int run_user(UserAction action, const UserOptions& options);

// `bead user add|passwd|list|disable`.
Command add_user_command(CLI::App& bead);

}  // namespace bead::server
