// libFuzzer target: bytes from a client socket, through Beast's request parser with the server's
// limits, to the routes of the REST API and the static files (docs/fuzzing.md).
//
// The input is read as up to kMaxRequests pipelined requests. Each one that parses goes where
// HttpServer sends it (server/http/http_server.hpp): /api to Router::dispatch as an admin, /ws is
// looked up and left (the WebSocket itself is not fuzzed here), anything else to a route such
// as /healthz or to the files of web/. The response is then serialised, and a streamed body
// (an export) read to its end. A 5xx other than 503 is a finding: a handler threw on client
// input.
//
// The services run on a SQLite file in a temporary directory, a copy of a template with a
// user, a patient and a session in it; what inputs create accumulates for kInputsPerDatabase
// inputs, then they are opened again on a fresh copy. Commands that would run a session
// on the control workers (start, resume) are not dispatched: a running session would make
// every later input's outcome depend on time.
#include <boost/beast/http.hpp>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>

#include "db/accounts.hpp"
#include "server/api/api_routes.hpp"
#include "server/api/services.hpp"
#include "server/http/authenticator.hpp"
#include "server/http/http_server.hpp"
#include "server/http/http_types.hpp"
#include "server/http/router.hpp"
#include "server/http/static_files.hpp"
#include "server/json/plan_json.hpp"

namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace server = bead::server;
using nlohmann::json;

// The server's limits (ServerConfig).
const std::size_t kBodyLimit = server::ServerConfig{}.body_limit;
const std::uint32_t kHeaderLimit = server::ServerConfig{}.header_limit;
constexpr int kMaxRequests = 4;
// The database starts again from the template after this many inputs, so that what inputs
// create (sessions listed and re-read by later requests) does not slow the run down without
// bound, and a finding depends on a bounded history.
constexpr int kInputsPerDatabase = 1000;
// Pieces of a streamed body read per response (an export of a session without telemetry has a
// handful).
constexpr int kMaxStreamPieces = 64;

[[noreturn]] void finding(const std::string& what) {
  std::fprintf(stderr, "http_request_fuzz: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

std::string describe(const server::Request& request) {
  return std::string(request.method_string()) + " " + std::string(request.target());
}

struct Fixture {
  std::filesystem::path dir;
  server::Principal principal;
  std::unique_ptr<server::Services> service;
  std::unique_ptr<server::Router> router;  // its handlers hold on to the services
  std::unique_ptr<server::StaticFiles> files;
  int inputs = 0;  // run on the current database
};

// Removes the temporary directory when the fuzzer exits normally (after -max_total_time or
// -runs); after a crash it stays, with the database the crash saw.
std::filesystem::path* g_dir_to_remove = nullptr;

server::Reply dispatch(Fixture& f, const server::Request& request) {
  return f.router->dispatch(request, f.principal, "127.0.0.1");
}

server::Request json_request(http::verb verb, std::string target, const json& body) {
  server::Request request{verb, target, 11};
  request.set(http::field::content_type, "application/json");
  request.body() = server::dump_json(body);
  request.prepare_payload();
  return request;
}

void open_service(Fixture& f, const std::filesystem::path& db) {
  server::ServiceConfig config;
  config.db_path = db.string();
  auto service = server::Services::open(config);
  if (!service) finding("cannot open the service: " + service.error().message);
  f.service = std::move(*service);
  f.router = std::make_unique<server::Router>();
  server::ApiRoutesConfig routes;
  routes.report_limits.pdf = 0;  // no PDF renders: they start chromium
  server::add_api_routes(*f.router, *f.service, routes);
}

void close_service(Fixture& f) {
  f.router.reset();
  f.service.reset();
}

// The database every run starts from: the user of the principal (as a login would give, for
// the ids in audit and ownership rows), patient 1 and its session 1.
void make_template(Fixture& f) {
  const std::filesystem::path db = f.dir / "template.db";
  open_service(f, db);
  {
    auto accounts = bead::db::AccountStore::open(db.string());
    if (!accounts) finding("cannot open the accounts: " + accounts.error().message);
    auto user = accounts->create_user("fuzz", "admin", "fuzz-password-0123456789");
    if (!user) finding("cannot create the fuzz user: " + user.error().message);
    f.principal = server::Principal{"fuzz", "admin", user->id, ""};
  }
  const auto patient =
      dispatch(f, json_request(http::verb::post, "/api/patients", {{"display_name", "P-fuzz"}}));
  const auto session =
      dispatch(f, json_request(http::verb::post, "/api/sessions",
                               {{"patient_id", 1},
                                {"plan", server::demo_plan_json()},
                                {"patient_model", server::demo_patient_model_json()},
                                {"pacing", "fast"}}));
  if (patient.result() != http::status::created || session.result() != http::status::created)
    finding("cannot create the first patient and session: " + patient.body() + " " +
            session.body());
  close_service(f);
}

// A copy of the template for the next kInputsPerDatabase inputs.
void fresh_database(Fixture& f) {
  close_service(f);
  std::error_code ignored;
  for (const char* suffix : {"", "-wal", "-shm"}) {
    std::filesystem::remove(f.dir / ("fuzz.db" + std::string(suffix)), ignored);
    const std::filesystem::path from = f.dir / ("template.db" + std::string(suffix));
    if (std::filesystem::exists(from))
      std::filesystem::copy_file(from, f.dir / ("fuzz.db" + std::string(suffix)));
  }
  open_service(f, f.dir / "fuzz.db");
  f.inputs = 0;
}

Fixture& fixture() {
  static Fixture* f = [] {
    auto* made = new Fixture;  // never destroyed: its threads run until the process exits
    std::string pattern =
        (std::filesystem::temp_directory_path() / "bead-http-fuzz-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) finding("cannot create a temporary directory");
    made->dir = pattern;
    g_dir_to_remove = &made->dir;
    std::atexit([] {
      std::error_code ignored;
      if (g_dir_to_remove) std::filesystem::remove_all(*g_dir_to_remove, ignored);
    });
    made->files = std::make_unique<server::StaticFiles>(BEAD_WEB_ROOT);
    make_template(*made);
    fresh_database(*made);
    return made;
  }();
  return *f;
}

enum class Area { api, ws, other, malformed };

Area area_of(std::string_view target) {
  const auto segments = server::split_path(server::split_target(target).first);
  if (!segments) return Area::malformed;
  if (segments->empty()) return Area::other;
  if ((*segments)[0] == "api") return Area::api;
  if ((*segments)[0] == "ws") return Area::ws;
  return Area::other;
}

// POST /api/sessions/{id}/start and .../resume (after percent-decoding, as the router sees it).
bool runs_a_session(const server::Request& request) {
  if (request.method() != http::verb::post) return false;
  const auto segments = server::split_path(server::split_target(request.target()).first);
  return segments && segments->size() == 4 && (*segments)[0] == "api" &&
         (*segments)[1] == "sessions" && ((*segments)[3] == "start" || (*segments)[3] == "resume");
}

// What HttpServer's dispatcher answers (without the authenticator: every /api request is the
// fuzz admin's).
server::Reply handle(Fixture& f, const server::Request& request) {
  switch (area_of(request.target())) {
    case Area::malformed:
      return server::error_response(http::status::bad_request, bead::engine::ErrorCode::bad_request,
                                    "malformed path");
    case Area::api:
      return dispatch(f, request);
    case Area::ws:
      (void)f.router->match_websocket(request.target());
      return server::error_response(http::status::upgrade_required,
                                    bead::engine::ErrorCode::upgrade_required, "");
    case Area::other:
      break;
  }
  if (f.router->match(request.method(), request.target()).status !=
      server::Router::MatchStatus::not_found)
    return f.router->dispatch(request, std::nullopt, "127.0.0.1");
  return f.files->serve(request);
}

void respond(const server::Request& request, server::Reply reply) {
  if (reply.result_int() >= 500 && reply.result() != http::status::service_unavailable)
    finding(describe(request) + " was answered " + std::to_string(reply.result_int()) + ": " +
            reply.body());
  if (reply.stream) {
    std::string piece;
    for (int i = 0; i < kMaxStreamPieces; ++i) {
      piece.clear();
      auto more = reply.stream->next(piece);
      if (!more || !*more) break;
    }
    return;
  }
  server::Response res = std::move(reply);
  res.version(request.version());
  res.keep_alive(request.keep_alive());
  res.prepare_payload();
  std::ostringstream out;
  out << res;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Fixture& f = fixture();
  if (++f.inputs > kInputsPerDatabase) fresh_database(f);
  beast::string_view rest(reinterpret_cast<const char*>(data), size);
  for (int n = 0; n < kMaxRequests && !rest.empty(); ++n) {
    http::request_parser<http::string_body> parser;
    parser.body_limit(kBodyLimit);
    parser.header_limit(kHeaderLimit);
    parser.eager(true);
    beast::error_code ec;
    std::size_t used = 0;
    while (!parser.is_done()) {
      const std::size_t taken =
          parser.put(boost::asio::buffer(rest.data() + used, rest.size() - used), ec);
      used += taken;
      if (ec || taken == 0) break;
    }
    if (!parser.is_done()) return 0;  // malformed, too large or incomplete: a 4xx or a wait
    rest.remove_prefix(used);
    server::Request request = parser.release();
    if (runs_a_session(request)) continue;
    respond(request, handle(f, request));
  }
  return 0;
}
