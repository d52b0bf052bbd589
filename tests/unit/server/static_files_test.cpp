#include "server/static_files.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace bead::server {
namespace {

namespace fs = std::filesystem;

class StaticFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    base_ = fs::temp_directory_path() /
            ("bead_static_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    root_ = base_ / "web";
    fs::create_directories(root_ / "js");
    fs::create_directories(root_ / "docs");
    write(root_ / "index.html", "<h1>bead</h1>");
    write(root_ / "docs" / "index.html", "<p>docs</p>");
    write(root_ / "js" / "app.mjs", "export {};");
    write(base_ / "secret.txt", "top secret");
  }
  void TearDown() override { fs::remove_all(base_); }

  static void write(const fs::path& p, const std::string& text) {
    std::ofstream{p, std::ios::binary} << text;
  }
  Response get(const std::string& target, http::verb verb = http::verb::get) const {
    return StaticFiles{root_}.serve(Request{verb, target, 11});
  }

  fs::path base_;
  fs::path root_;
};

TEST_F(StaticFilesTest, ServesIndexForRootAndDirectories) {
  auto res = get("/");
  EXPECT_EQ(res.result(), http::status::ok);
  EXPECT_EQ(res.body(), "<h1>bead</h1>");
  EXPECT_EQ(res[http::field::content_type], "text/html; charset=utf-8");
  EXPECT_EQ(res[http::field::cache_control], "no-cache");
  EXPECT_EQ(get("/docs/").body(), "<p>docs</p>");
  EXPECT_EQ(get("/docs").body(), "<p>docs</p>");
  EXPECT_EQ(get("/index.html?v=2").body(), "<h1>bead</h1>");
}

TEST_F(StaticFilesTest, ServesModulesWithTheirType) {
  const auto res = get("/js/app.mjs");
  EXPECT_EQ(res.result(), http::status::ok);
  EXPECT_EQ(res.body(), "export {};");
  EXPECT_EQ(res[http::field::content_type], "text/javascript; charset=utf-8");
  EXPECT_EQ(res.find(http::field::cache_control), res.end());
}

TEST_F(StaticFilesTest, ContentTypes) {
  EXPECT_EQ(content_type_for("a.html"), "text/html; charset=utf-8");
  EXPECT_EQ(content_type_for("a.js"), "text/javascript; charset=utf-8");
  EXPECT_EQ(content_type_for("a.mjs"), "text/javascript; charset=utf-8");
  EXPECT_EQ(content_type_for("a.css"), "text/css; charset=utf-8");
  EXPECT_EQ(content_type_for("a.svg"), "image/svg+xml");
  EXPECT_EQ(content_type_for("a.PNG"), "image/png");
  EXPECT_EQ(content_type_for("a.json"), "application/json");
  EXPECT_EQ(content_type_for("a.js.map"), "application/json");
  EXPECT_EQ(content_type_for("a.woff2"), "font/woff2");
  EXPECT_EQ(content_type_for("a.bin"), "application/octet-stream");
}

TEST_F(StaticFilesTest, RefusesTraversal) {
  for (const char* target :
       {"/../secret.txt", "/js/../../secret.txt", "/%2e%2e/secret.txt", "/%2E%2E%2Fsecret.txt",
        "/js/%2e%2e/%2e%2e/secret.txt", "/..%5csecret.txt", "/a%00b", "/%zz", "/./index.html"}) {
    const auto res = get(target);
    EXPECT_EQ(res.result(), http::status::bad_request) << target;
    EXPECT_EQ(res.body().find("secret"), std::string::npos) << target;
  }
}

TEST_F(StaticFilesTest, MissingFileIs404AndOtherMethods405) {
  EXPECT_EQ(get("/nope.js").result(), http::status::not_found);
  const auto post = get("/index.html", http::verb::post);
  EXPECT_EQ(post.result(), http::status::method_not_allowed);
  EXPECT_EQ(post[http::field::allow], "GET, HEAD");
  EXPECT_EQ(StaticFiles{""}.serve(Request{http::verb::get, "/", 11}).result(),
            http::status::not_found);
}

}  // namespace
}  // namespace bead::server
