#include "server/cli/config_file.hpp"

#include <charconv>
#include <sstream>

namespace bead::server {
namespace {

bool is_number(const std::string& text) {
  double value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return ec == std::errc() && end == text.data() + text.size();
}

std::string value_text(const std::string& value) {
  if (is_number(value) || value == "true" || value == "false") return value;
  std::string quoted = "\"";
  for (char c : value) {
    if (c == '"' || c == '\\') quoted += '\\';
    quoted += c;
  }
  return quoted + '"';
}

std::string values_text(const CLI::Option& option) {
  const auto& given = option.results();
  if (option.get_items_expected_max() <= 1 && given.size() == 1) return value_text(given[0]);
  std::string list = "[";
  for (std::size_t i = 0; i < given.size(); ++i) list += (i ? ", " : "") + value_text(given[i]);
  return list + "]";
}

// `text` as comment lines of at most 99 characters.
std::string comment(const std::string& text) {
  std::string out;
  std::string line = "#";
  std::istringstream words(text);
  for (std::string word; words >> word;) {
    if (line.size() > 1 && line.size() + 1 + word.size() > 99) {
      out += line + "\n";
      line = "#";
    }
    line += " " + word;
  }
  return out + line + "\n";
}

}  // namespace

void add_config_option(CLI::App& bead) {
  bead.allow_config_extras(CLI::config_extras_mode::error);
  bead.set_config("--config", "",
                  "Read a subcommand's options from FILE (bead.conf: a [serve] section of key = "
                  "value lines, `bead serve --print-config` writes one); the command line "
                  "overrides it")
      ->check(CLI::ExistingFile);
}

std::string config_text(const CLI::App& command) {
  std::ostringstream out;
  out << "# Options of `bead " << command.get_name() << "` (`bead " << command.get_name()
      << " --help`), as on its command line without the\n"
         "# leading \"--\". Read with `bead "
      << command.get_name()
      << " --config FILE`; options given on the command line override\n"
         "# these. A commented line shows the default.\n\n["
      << command.get_name() << "]\n";
  for (const CLI::Option* option : command.get_options()) {
    if (!option->get_configurable() || option->get_lnames().empty()) continue;
    const std::string& key = option->get_lnames().front();
    out << "\n" << comment(option->get_description());
    if (option->count() > 0) {
      out << key << " = " << values_text(*option) << "\n";
    } else {
      const std::string fallback = option->get_default_str();
      out << "# " << key << " =" << (fallback.empty() ? "" : " " + value_text(fallback)) << "\n";
    }
  }
  return out.str();
}

}  // namespace bead::server
