#include "server/cli/user_command.hpp"

#include <termios.h>
#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <istream>
#include <optional>
#include <system_error>

#include "server/json/record_json.hpp"

namespace bead::server {
namespace {

const char* action_name(UserAction action) {
  switch (action) {
    case UserAction::add:
      return "add";
    case UserAction::passwd:
      return "passwd";
    case UserAction::list:
      return "list";
    case UserAction::disable:
      return "disable";
  }
  return "?";
}

// The option an error's field came from.
std::string option_of(const engine::Error& error) {
  if (error.field == "username") return "--username";
  if (error.field == "role") return "--role";
  if (error.field == "password") return "--password-stdin";
  return "--db";
}

int fail(UserAction action, const std::string& option, const std::string& message) {
  std::cerr << "bead user " << action_name(action) << ": " << option << ": " << message << "\n";
  return 2;
}

int fail(UserAction action, const engine::Error& error) {
  return fail(action, option_of(error), error.message);
}

// Turns the terminal's echo off while it lives, when stdin is a terminal.
class NoEcho {
 public:
  NoEcho() {
    if (::isatty(STDIN_FILENO) == 0 || ::tcgetattr(STDIN_FILENO, &saved_) != 0) return;
    termios quiet = saved_;
    quiet.c_lflag &= ~static_cast<tcflag_t>(ECHO);
    active_ = ::tcsetattr(STDIN_FILENO, TCSAFLUSH, &quiet) == 0;
    if (active_) std::cerr << "password: " << std::flush;
  }
  ~NoEcho() {
    if (!active_) return;
    ::tcsetattr(STDIN_FILENO, TCSAFLUSH, &saved_);
    std::cerr << "\n";
  }
  NoEcho(const NoEcho&) = delete;
  NoEcho& operator=(const NoEcho&) = delete;

 private:
  termios saved_{};
  bool active_ = false;
};

// The password from `in`, checked for length; an error message for --password-stdin otherwise.
engine::Result<std::string> password_from(std::istream& in) {
  std::optional<NoEcho> no_echo;
  if (&in == &std::cin) no_echo.emplace();
  auto password = read_password_line(in);
  no_echo.reset();
  if (!password) return password;
  if (password->empty()) {
    return engine::invalid("password",
                           "the password line on standard input is empty; pipe the password in, "
                           "e.g. printf '%s\\n' \"$PASSWORD\" | bead user ...");
  }
  if (password->size() < db::kMinPasswordBytes || password->size() > db::kMaxPasswordBytes) {
    return engine::invalid(
        "password", "the password must be " + std::to_string(db::kMinPasswordBytes) + " to " +
                        std::to_string(db::kMaxPasswordBytes) + " bytes long (got " +
                        std::to_string(password->size()) + ")");
  }
  return password;
}

engine::Result<db::AccountStore> open_existing(const std::string& path) {
  std::error_code ec;
  if (path.empty() || !std::filesystem::is_regular_file(path, ec)) {
    return engine::Error{engine::ErrorCode::db_cannot_open,
                         "'" + path +
                             "' does not exist (or is not a file); pass the --db of bead serve, "
                             "which creates the database at its first start",
                         ""};
  }
  db::OpenOptions options;
  options.create_if_missing = false;
  return db::AccountStore::open(path, options);
}

void print(const db::UserRecord& user) {
  std::cout << user_json(user).dump() << std::endl;
}

}  // namespace

engine::Result<std::string> read_password_line(std::istream& in) {
  std::string line;
  if (!std::getline(in, line)) {
    return engine::invalid("password",
                           "standard input has no password line; pipe the password in, e.g. "
                           "printf '%s\\n' \"$PASSWORD\" | bead user ...");
  }
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return line;
}

int run_user(UserAction action, const UserOptions& options, std::istream& in) {
  const bool needs_user = action != UserAction::list;
  if (needs_user && options.username.empty()) {
    return fail(action, "--username", "required: the name of the user");
  }
  if (action == UserAction::add && options.role.empty()) {
    return fail(action, "--role", "required: admin or therapist");
  }
  std::string password;
  if (action == UserAction::add || action == UserAction::passwd) {
    if (!options.password_stdin) {
      return fail(action, "--password-stdin",
                  "required: the password is read from standard input (one line), never from "
                  "the command line");
    }
    auto read = password_from(in);
    if (!read) return fail(action, read.error());
    password = std::move(read.value());
  }

  auto store = open_existing(options.db_path);
  if (!store) return fail(action, "--db", store.error().message);

  switch (action) {
    case UserAction::add: {
      auto user = store->create_user(options.username, options.role, password);
      if (!user) return fail(action, user.error());
      print(*user);
      return 0;
    }
    case UserAction::passwd: {
      auto changed = store->set_password(options.username, password);
      if (!changed) return fail(action, changed.error());
      break;
    }
    case UserAction::disable: {
      auto disabled = store->disable_user(options.username);
      if (!disabled) return fail(action, disabled.error());
      break;
    }
    case UserAction::list: {
      auto users = store->list_users();
      if (!users) return fail(action, users.error());
      for (const auto& user : *users) print(user);
      return 0;
    }
  }
  auto user = store->get_user(options.username);
  if (!user) return fail(action, user.error());
  print(*user);
  return 0;
}

int run_user(UserAction action, const UserOptions& options) {
  return run_user(action, options, std::cin);
}

Command add_user_command(CLI::App& bead) {
  auto options = std::make_shared<UserOptions>();
  auto action = std::make_shared<UserAction>(UserAction::list);
  CLI::App* user =
      bead.add_subcommand("user", "Manage the accounts of a database (add, passwd, list, disable)");
  user->require_subcommand(1);
  auto sub = [&](const char* name, const char* description, UserAction a) {
    CLI::App* app = user->add_subcommand(name, description);
    app->add_option("--db", options->db_path, "SQLite database file (must exist)")
        ->capture_default_str();
    app->parse_complete_callback([action, a] { *action = a; });
    return app;
  };
  CLI::App* add = sub("add", "Create a user; the password from stdin", UserAction::add);
  CLI::App* passwd =
      sub("passwd", "Set a user's password from stdin (logs the user out everywhere)",
          UserAction::passwd);
  sub("list", "Print every user, one JSON line each", UserAction::list);
  CLI::App* disable =
      sub("disable", "Disable a user (no more logins; logs the user out everywhere)",
          UserAction::disable);
  for (CLI::App* app : {add, passwd, disable})
    app->add_option("--username", options->username, "User name: 1-64 of a-z 0-9 . _ -")
        ->required();
  add->add_option("--role", options->role, "admin or therapist")
      ->required()
      ->check(CLI::IsMember({"admin", "therapist"}));
  for (CLI::App* app : {add, passwd})
    app->add_flag("--password-stdin", options->password_stdin,
                  "Read the password (12-1024 bytes) from the first line of stdin");
  return Command{user, [options, action] { return run_user(*action, *options); }};
}

}  // namespace bead::server
