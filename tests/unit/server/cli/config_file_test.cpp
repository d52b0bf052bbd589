#include "server/cli/config_file.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "tests/unit/db/test_support.hpp"

namespace bead::server {
namespace {

struct Options {
  std::string db = "data/bead.db";
  int port = 8080;
  double cover_at = 0.5;
  std::vector<std::string> origins;
  std::string device;
};

// `bead` with a `serve` like the real one: options of each kind, the config on bead.
CLI::App* add_serve(CLI::App& bead, Options& o) {
  add_config_option(bead);
  CLI::App* serve = bead.add_subcommand("serve", "Run the server");
  serve->add_option("--db", o.db, "SQLite database file")->capture_default_str();
  serve->add_option("--port", o.port, "TCP port (0: any free port)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  serve
      ->add_option("--control-cover-at", o.cover_at,
                   "A realtime worker ticks a peer's sessions when the peer has not finished a "
                   "period by this fraction of it, a help text long enough to be wrapped (1: "
                   "never)")
      ->capture_default_str();
  serve->add_option("--allowed-origin", o.origins, "Another origin (repeatable)");
  serve->add_option("--device", o.device, "Device JSON file");
  serve->fallthrough();
  return serve;
}

void parse(CLI::App& app, std::vector<std::string> args) {
  std::vector<const char*> argv{"bead"};
  for (const auto& a : args) argv.push_back(a.c_str());
  app.parse(static_cast<int>(argv.size()), argv.data());
}

TEST(ConfigFile, DocumentsEveryOptionSetsWhatWasGivenAndCommentsTheDefaults) {
  CLI::App bead;
  Options o;
  CLI::App* serve = add_serve(bead, o);
  parse(bead, {"serve", "--db", "/var/lib/bead/bead.db", "--allowed-origin", "https://a.example",
               "--allowed-origin", "https://b.example"});
  const std::string text = config_text(*serve);
  EXPECT_NE(text.find("\n[serve]\n"), std::string::npos) << text;
  EXPECT_NE(text.find("# SQLite database file\ndb = \"/var/lib/bead/bead.db\"\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("# TCP port (0: any free port)\n# port = 8080\n"), std::string::npos) << text;
  EXPECT_NE(text.find("allowed-origin = [\"https://a.example\", \"https://b.example\"]\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("\n# device =\n"), std::string::npos) << text;
  EXPECT_EQ(text.find("help ="), std::string::npos) << "--help is no setting: " << text;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    EXPECT_LE(end - start, 99u) << "a line longer than 99: " << text.substr(start, end - start);
    start = end + 1;
  }
}

TEST(ConfigFile, AWrittenFileReadsBackAndTheCommandLineOverridesIt) {
  db::testing::TempDir dir;
  const std::string file = dir.file("bead.conf");
  {
    CLI::App bead;
    Options o;
    CLI::App* serve = add_serve(bead, o);
    parse(bead, {"serve", "--db", "/srv/bead \"one\".db", "--port", "9090", "--control-cover-at",
                 "0.25", "--allowed-origin", "https://a.example"});
    std::ofstream(file) << config_text(*serve);
  }
  CLI::App bead;
  Options o;
  add_serve(bead, o);
  parse(bead, {"serve", "--config", file, "--port", "1"});
  EXPECT_EQ(o.db, "/srv/bead \"one\".db");
  EXPECT_EQ(o.port, 1) << "the command line wins";
  EXPECT_DOUBLE_EQ(o.cover_at, 0.25);
  EXPECT_EQ(o.origins, std::vector<std::string>{"https://a.example"});
  EXPECT_EQ(o.device, "");
}

TEST(ConfigFile, AnUnknownKeyOrABadValueIsRefused) {
  db::testing::TempDir dir;
  const std::string unknown = dir.file("unknown.conf");
  std::ofstream(unknown) << "[serve]\nprot = 1\n";
  {
    CLI::App bead;
    Options o;
    add_serve(bead, o);
    EXPECT_THROW(parse(bead, {"serve", "--config", unknown}), CLI::ConfigError);
  }
  const std::string range = dir.file("range.conf");
  std::ofstream(range) << "[serve]\nport = 99999\n";
  CLI::App bead;
  Options o;
  add_serve(bead, o);
  EXPECT_THROW(parse(bead, {"serve", "--config", range}), CLI::ValidationError);
  CLI::App missing;
  Options m;
  add_serve(missing, m);
  EXPECT_THROW(parse(missing, {"serve", "--config", dir.file("none.conf")}), CLI::ValidationError);
}

}  // namespace
}  // namespace bead::server
