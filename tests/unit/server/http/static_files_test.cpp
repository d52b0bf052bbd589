#include "server/http/static_files.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "server/http/security_headers.hpp"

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
    for (const char* dir : {"js", "css", "vendor/lib", "node_modules/pkg", "tools", "docs"})
      fs::create_directories(root_ / dir);
    write(root_ / "index.html", "<h1>bead</h1>");
    write(root_ / "vendor" / "lib" / "index.html", "<p>lib</p>");
    write(root_ / "vendor" / "lib" / "lib.js", "export const lib = 1;");
    write(root_ / "js" / "app.mjs", "export {};");
    write(root_ / "css" / "bead.css", "body{margin:0}");
    // In web/, but not the dashboard's.
    write(root_ / "node_modules" / "pkg" / "index.js", "module.exports = 1;");
    write(root_ / "node_modules" / "pkg" / "package.json", "{}");
    write(root_ / "package.json", R"({"name": "bead-web"})");
    write(root_ / "package-lock.json", "{}");
    write(root_ / "README.md", "# web");
    write(root_ / "tools" / "vendor.mjs", "// copies");
    write(root_ / "docs" / "index.html", "<p>docs</p>");
    write(root_ / "js" / ".secret.js", "hidden");
    fs::create_directories(root_ / "js" / ".git");
    write(root_ / "js" / ".git" / "config", "[core]");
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
  EXPECT_EQ(get("/vendor/lib/").body(), "<p>lib</p>");
  EXPECT_EQ(get("/vendor/lib").body(), "<p>lib</p>");
  EXPECT_EQ(get("/vendor//lib/lib.js").body(), "export const lib = 1;");
  EXPECT_EQ(get("/index.html?v=2").body(), "<h1>bead</h1>");
}

TEST_F(StaticFilesTest, ServesModulesWithTheirType) {
  const auto res = get("/js/app.mjs");
  EXPECT_EQ(res.result(), http::status::ok);
  EXPECT_EQ(res.body(), "export {};");
  EXPECT_EQ(res[http::field::content_type], "text/javascript; charset=utf-8");
  EXPECT_EQ(res.find(http::field::cache_control), res.end());
  EXPECT_EQ(res.find("Content-Security-Policy"), res.end());
  EXPECT_EQ(get("/css/bead.css")[http::field::content_type], "text/css; charset=utf-8");
}

TEST_F(StaticFilesTest, HtmlCarriesThePolicyOfItsInlineScripts) {
  const std::string page =
      "<!doctype html><script type=\"importmap\">{\"imports\": {}}</script>"
      "<script type=\"module\" src=\"/js/app.mjs\"></script>";
  write(root_ / "index.html", page);
  const auto res = get("/");
  EXPECT_EQ(res["Content-Security-Policy"], page_policy(page));
  EXPECT_NE(res["Content-Security-Policy"].find(script_hash_source("{\"imports\": {}}")),
            std::string::npos);
  EXPECT_NE(res["Content-Security-Policy"].find("frame-ancestors 'none'"), std::string::npos);
  EXPECT_EQ(get("/vendor/lib/")["Content-Security-Policy"], page_policy("<p>lib</p>"));
}

TEST_F(StaticFilesTest, ThePatientScreenIsServedAtPatientWithThePolicyOfItsOwnScripts) {
  const std::string page =
      "<!doctype html><script type=\"importmap\">{\"imports\": {\"three\": \"/t.js\"}}</script>"
      "<script type=\"module\" src=\"/js/app.mjs\"></script>";
  write(root_ / "patient.html", page);
  for (const char* target : {"/patient", "/patient?code=ABC234", "/patient/", "/patient.html"}) {
    const auto res = get(target);
    EXPECT_EQ(res.result(), http::status::ok) << target;
    EXPECT_EQ(res.body(), page) << target;
    EXPECT_EQ(res[http::field::content_type], "text/html; charset=utf-8") << target;
    EXPECT_EQ(res[http::field::cache_control], "no-cache") << target;
    EXPECT_EQ(res["Content-Security-Policy"], page_policy(page)) << target;
    EXPECT_NE(res["Content-Security-Policy"].find(
                  script_hash_source("{\"imports\": {\"three\": \"/t.js\"}}")),
              std::string::npos)
        << target;
  }
  EXPECT_EQ(get("/")["Content-Security-Policy"], page_policy("<h1>bead</h1>"));
  // Only the patient's page goes by its name without ".html".
  EXPECT_EQ(get("/index").result(), http::status::not_found);
  EXPECT_EQ(get("/patients").result(), http::status::not_found);
  EXPECT_EQ(get("/js/patient").result(), http::status::not_found);
}

TEST_F(StaticFilesTest, WithoutPatientHtmlPatientIsNotFound) {
  EXPECT_EQ(get("/patient").result(), http::status::not_found);
}

TEST_F(StaticFilesTest, OnlyTheDashboardsOwnFilesAreServed) {
  for (const char* target :
       {"/node_modules/pkg/index.js", "/node_modules/pkg/package.json", "/node_modules/pkg/",
        "/node_modules", "/package.json", "/package-lock.json", "/README.md", "/tools/vendor.mjs",
        "/tools/", "/docs/", "/docs/index.html", "/js/.secret.js", "/js/.git/config",
        "/%6eode_modules/pkg/index.js", "/js", "/vendor/"}) {
    const auto res = get(target);
    EXPECT_EQ(res.result(), http::status::not_found) << target;
    EXPECT_EQ(res.body(), "Not Found\n") << target;
  }
  EXPECT_EQ(StaticFiles{root_}.size(), 5u) << "index.html and the 4 files under css, js and vendor";
}

TEST_F(StaticFilesTest, NoSymlinkLeadsOutOfTheServedFiles) {
  fs::create_symlink("/etc/passwd", root_ / "js" / "passwd.js");
  fs::create_symlink("../../secret.txt", root_ / "js" / "secret.js");
  fs::create_symlink("../package.json", root_ / "js" / "package.js");  // in the root, not served
  fs::create_directories(base_ / "outside");
  write(base_ / "outside" / "x.js", "outside");
  fs::create_directory_symlink(base_ / "outside", root_ / "vendor" / "out");
  fs::create_directory_symlink("/etc", root_ / "vendor" / "etc");
  fs::create_directory_symlink("../js", root_ / "css" / "js");  // inside, still not entered
  fs::create_symlink("app.mjs", root_ / "js" / "alias.mjs");    // a served file: fine
  fs::create_symlink("nowhere.js", root_ / "js" / "dangling.js");

  for (const char* target :
       {"/js/passwd.js", "/js/secret.js", "/js/package.js", "/vendor/out/x.js",
        "/vendor/etc/passwd", "/vendor/etc/hostname", "/css/js/app.mjs", "/js/dangling.js"}) {
    const auto res = get(target);
    EXPECT_EQ(res.result(), http::status::not_found) << target;
    EXPECT_EQ(res.body().find("root:"), std::string::npos) << target;
    EXPECT_EQ(res.body().find("outside"), std::string::npos) << target;
  }
  EXPECT_EQ(get("/js/alias.mjs").body(), "export {};");
}

TEST_F(StaticFilesTest, ASymlinkedEntryOfTheRootIsNotFollowedOut) {
  fs::remove_all(root_ / "js");
  fs::remove(root_ / "index.html");
  fs::create_directories(base_ / "elsewhere");
  write(base_ / "elsewhere" / "app.mjs", "elsewhere");
  fs::create_directory_symlink(base_ / "elsewhere", root_ / "js");
  fs::create_symlink("/etc/passwd", root_ / "index.html");
  EXPECT_EQ(get("/js/app.mjs").result(), http::status::not_found);
  EXPECT_EQ(get("/").result(), http::status::not_found);
  EXPECT_EQ(get("/index.html").result(), http::status::not_found);
}

TEST_F(StaticFilesTest, AWebRootReachedThroughASymlinkIsServed) {
  fs::create_directory_symlink(root_, base_ / "link");
  const StaticFiles files{base_ / "link"};
  EXPECT_EQ(files.serve(Request{http::verb::get, "/js/app.mjs", 11}).body(), "export {};");
}

TEST_F(StaticFilesTest, FilesAreReadOnceWhenMade) {
  const StaticFiles files{root_};
  write(root_ / "js" / "app.mjs", "changed");
  fs::remove(root_ / "css" / "bead.css");
  write(root_ / "js" / "new.js", "new");
  EXPECT_EQ(files.serve(Request{http::verb::get, "/js/app.mjs", 11}).body(), "export {};");
  EXPECT_EQ(files.serve(Request{http::verb::get, "/css/bead.css", 11}).body(), "body{margin:0}");
  EXPECT_EQ(files.serve(Request{http::verb::get, "/js/new.js", 11}).result(),
            http::status::not_found);
  // A new StaticFiles (a restart) sees the change.
  EXPECT_EQ(get("/js/app.mjs").body(), "changed");
  EXPECT_EQ(get("/css/bead.css").result(), http::status::not_found);
  EXPECT_EQ(get("/js/new.js").body(), "new");
}

TEST_F(StaticFilesTest, HeadGetsTheSameAnswerAsGet) {
  const auto head = get("/js/app.mjs", http::verb::head);
  EXPECT_EQ(head.result(), http::status::ok);
  EXPECT_EQ(head[http::field::content_type], "text/javascript; charset=utf-8");
  EXPECT_EQ(head.body(), "export {};") << "the session strips the body, after Content-Length";
  EXPECT_EQ(get("/package.json", http::verb::head).result(), http::status::not_found);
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
  EXPECT_EQ(StaticFiles{base_ / "no-such-dir"}.serve(Request{http::verb::get, "/", 11}).result(),
            http::status::not_found);
}

}  // namespace
}  // namespace bead::server
