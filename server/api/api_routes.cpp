#include "server/api/api_routes.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <map>
#include <mutex>

#include "server/api/access_policy.hpp"
#include "server/api/export_routes.hpp"
#include "server/api/fit_routes.hpp"
#include "server/api/healthy_reference.hpp"
#include "server/api/patient_socket.hpp"
#include "server/api/route_helpers.hpp"
#include "server/api/session_continuation.hpp"
#include "server/api/stored_records.hpp"
#include "server/api/websocket_support.hpp"
#include "server/auth/token_authenticator.hpp"
#include "server/http/internal_error.hpp"
#include "server/http/request_id.hpp"
#include "server/json/json_reader.hpp"
#include "server/json/openapi_document.hpp"
#include "server/json/plan_json.hpp"
#include "server/json/plan_schema.hpp"
#include "server/json/trajectory_json.hpp"
#include "server/json/ws_command_message.hpp"
#include "server/live/live_view_registry.hpp"

namespace bead::server {
namespace {

using engine::Error;
using engine::Result;
using nlohmann::json;

// Pause, stop and e-stop of a live session are answered on the io thread, from memory (the
// E-STOP's way never waits for the database, the disk or the work pool); the rest, and every
// command of a session not on a worker (start), on the work pool.
bool makes_safer(engine::SessionCommand command) {
  return command == engine::SessionCommand::pause || command == engine::SessionCommand::stop ||
         command == engine::SessionCommand::estop;
}

void add_command(Router& router, SessionService& service, engine::SessionCommand command) {
  const std::string path = "/api/sessions/{id}/" + std::string(to_string(command));
  router.add(http::verb::post, path,
             with_id([&service, command](const RequestContext& c, std::int64_t id) -> Reply {
               if (auto answered = service.command_live(id, command, c.received_at)) {
                 if (!*answered) return error_reply(answered->error());
                 return text_response(http::status::ok, **answered, "application/json");
               }
               return Reply::defer([&service, command, id](const RequestContext& later) -> Reply {
                 return reply(service.command(id, command, later.received_at));
               });
             }),
             makes_safer(command) ? RouteThread::io : RouteThread::pool);
}

json command_result(const std::string& name, const std::optional<engine::Error>& error) {
  json result = {{"type", "command_result"}, {"command", name}, {"ok", !error}};
  if (!error) return result;
  // The same error as over HTTP: a 500's detail stays in the log under a request id.
  const Reply shown = without_internal_detail(error_reply(*error), next_request_id(), "WS",
                                              "/ws/sessions/{id} " + name);
  result["error"] = json::parse(shown.body(), nullptr, false).value("error", json::object());
  return result;
}

template <class T>
json command_result(const std::string& name, const engine::Result<T>& done) {
  return command_result(name, done ? std::nullopt : std::optional<engine::Error>(done.error()));
}

Response health_reply(const ServiceHealth& health) {
  if (health.ok) return json_response(http::status::ok, {{"status", "ok"}});
  return json_response(http::status::service_unavailable,
                       {{"status", "degraded"}, {"reason", health.reason}});
}

// A preview is drawn by a browser: a few hundred thousand samples at most.
constexpr std::size_t kMaxPreviewSamples = 200'000;

Result<json> trajectory_preview(const json& body) {
  JsonReader r(body, "");
  r.only({"spec", "rate_hz"});
  const double rate_hz = r.finite_number("rate_hz", 100.0);
  if (!r.ok()) return *r.error();
  if (!r.has("spec")) return Error{engine::ErrorCode::missing_field, "spec is required", "spec"};
  auto trajectory = trajectory_from_json(body.at("spec"), "spec");
  if (!trajectory) return trajectory.error();
  auto times =
      engine::SampleTimes::make(trajectory->duration_s(), rate_hz, "rate_hz", kMaxPreviewSamples);
  if (!times) return times.error();
  return trajectory_preview_json(*trajectory, *times);
}

void add_websocket(Router& router, SessionService& service, const ApiRoutesConfig& config) {
  auto views = std::make_shared<LiveViewRegistry>();
  if (config.auth != nullptr) {
    config.auth->set_revocation_listener(
        [views](const std::string& user, const std::string& token_id) {
          views->close_for(user, token_id);
        });
  }
  WsHandlers ws;
  ws.accept = [&service, config, views](const RequestContext& c) -> std::optional<Response> {
    constexpr std::string_view kAction = "WS /ws/sessions/{id}";
    if (auto refused = refuse_session_socket(c, LiveSocket::session, service, config, kAction))
      return refused;
    const auto refuse = [&](Response res) {
      audit_socket(c, config, kAction, static_cast<int>(res.result_int()));
      return res;
    };
    if (!views->reserve(c.principal->user, config.max_websockets_per_user)) {
      Response busy =
          error_response(http::status::too_many_requests, engine::ErrorCode::too_many_requests,
                         "at most " + std::to_string(config.max_websockets_per_user) +
                             " live views per user at once; close one first");
      busy.set(http::field::retry_after, "5");
      return refuse(std::move(busy));
    }
    audit_socket(c, config, kAction, 101);  // the upgrade goes ahead
    return std::nullopt;
  };
  ws.on_open = [&service, views, max = config.max_websockets_per_user, pool = config.pool](
                   std::shared_ptr<WsConnection> connection, const RouteParams& params) {
    // Takes the place reserved in accept.
    if (!views->add(connection, max)) {
      connection->close();
      return;
    }
    std::int64_t id = 0;
    const auto text = params.path_param("id");
    std::from_chars(text.data(), text.data() + text.size(), id);
    // Subscribe first: a state change between the hello and the subscription would be lost.
    service.hub().subscribe(id, connection);
    std::weak_ptr<WsConnection> weak = connection;
    const bool queued = run_blocking(pool, [&service, weak, id] {
      auto session = service.get_session(id);  // reads the database
      if (auto open = weak.lock())
        open->send_text(dump_json({{"type", "hello"}, {"session", session ? *session : json()}}));
    });
    if (!queued) connection->close();
  };
  ws.on_message = [&service, pool = config.pool](std::shared_ptr<WsConnection> connection,
                                                 const std::string& text) {
    const auto arrived = std::chrono::steady_clock::now();  // an e-stop's latency starts here
    std::int64_t id = 0;
    const auto param = connection->params().path_param("id");
    std::from_chars(param.data(), param.data() + param.size(), id);
    auto command = parse_ws_command(text);
    if (!command) {
      connection->send_text(dump_json(command_result("", command.error())));
      return;
    }
    const std::string name(to_string(*command));
    // A live session takes it here, from memory; anything else needs the database.
    if (auto answered = service.command_live(id, *command, arrived, SessionService::Answer::none)) {
      connection->send_text(dump_json(command_result(name, *answered)));
      return;
    }
    std::weak_ptr<WsConnection> weak = connection;
    const bool queued = run_blocking(pool, [&service, weak, id, command = *command, name, arrived] {
      auto done = service.command(id, command, arrived);
      if (auto open = weak.lock()) open->send_text(dump_json(command_result(name, done)));
    });
    if (!queued)
      connection->send_text(dump_json(
          command_result(name, engine::Error{engine::ErrorCode::busy,
                                             "the server is busy; send the command again", ""})));
  };
  ws.on_close = [&service, views](std::shared_ptr<WsConnection> connection) {
    service.hub().unsubscribe_all(*connection);
    views->remove(*connection);
  };
  router.add_websocket("/ws/sessions/{id}", std::move(ws));
}

// Patient screens (docs/api.md "Patient screens"): made, listed and revoked by the therapist
// under /api/sessions/{id}/displays (the session rule of the access policy, audited there), the
// code exchanged at POST /api/displays/exchange (public, throttled and audited by AuthService),
// and what the patient page shows at GET /api/sessions/{id}/display.
std::string display_socket_path(std::int64_t session_id) {
  return "/ws/sessions/" + std::to_string(session_id) + "/patient";
}

// The first word of a patient's display name: all the patient page says of the patient.
std::string display_first_name(const json& patient) {
  const std::string name = patient.value("display_name", std::string());
  const auto blank = [](char ch) { return ch == ' ' || ch == '\t' || ch == '\n' || ch == '\r'; };
  auto first = std::find_if_not(name.begin(), name.end(), blank);
  return std::string(first, std::find_if(first, name.end(), blank));
}

json display_listing_json(const DisplayListing& d) {
  return {{"id", d.id},
          {"created_at", d.created_at},
          {"expires_at", d.expires_at},
          {"active", d.active},
          {"revoked", d.revoked},
          {"code_used", d.code_used},
          {"connected", d.connected}};
}

std::string display_cookie_header(const std::string& token, std::int64_t max_age_s, bool secure) {
  return std::string(kDisplayCookie) + "=" + token +
         "; Path=/; Max-Age=" + std::to_string(max_age_s) + "; HttpOnly; SameSite=Strict" +
         (secure ? "; Secure" : "");
}

void add_display_routes(Router& router, Services& services, AuthService& auth,
                        const AuthRoutesConfig& cookies) {
  DisplayRegistry& displays = auth.displays();
  router.add(http::verb::post, "/api/sessions/{id}/displays",
             with_id([&services, &displays](const RequestContext&, std::int64_t id) -> Reply {
               auto session = services.sessions->get_session(id);
               if (!session) return error_reply(session.error());
               if (session_has_ended(*session)) {
                 displays.end_session(id);
                 return error_reply(Error{engine::ErrorCode::conflict,
                                          "session " + std::to_string(id) + " has ended (" +
                                              session->value("state", std::string()) +
                                              "): a patient screen is for a session that has not",
                                          ""});
               }
               auto issued = displays.issue(id);
               if (!issued) return error_reply(issued.error());
               return json_response(http::status::created,
                                    {{"id", issued->id},
                                     {"session_id", id},
                                     {"token", issued->token},
                                     {"code", issued->code},
                                     {"code_expires_at", issued->code_expires_at},
                                     {"url", "/patient?code=" + issued->code},
                                     {"websocket", display_socket_path(id)},
                                     {"created_at", issued->created_at},
                                     {"expires_at", issued->expires_at}});
             }));
  router.add(http::verb::get, "/api/sessions/{id}/displays",
             with_id([&displays](const RequestContext&, std::int64_t id) -> Reply {
               json list = json::array();
               for (const auto& d : displays.list(id)) list.push_back(display_listing_json(d));
               return json_response(http::status::ok, {{"displays", list}});
             }));
  router.add(http::verb::delete_, "/api/sessions/{id}/displays/{display_id}",
             with_id([&displays](const RequestContext& c, std::int64_t id) -> Reply {
               auto revoked = displays.revoke(id, c.params.path_param("display_id"));
               if (!revoked) return error_reply(revoked.error());
               return json_response(http::status::ok, {{"id", revoked->id}, {"revoked", true}});
             }));
  router.add(
      http::verb::get, "/api/sessions/{id}/display",
      with_id([&services, &displays](const RequestContext& c, std::int64_t id) -> Reply {
        auto session = services.sessions->get_session(id);
        if (!session) return error_reply(session.error());
        if (!c.principal->display_id.empty() && session_has_ended(*session)) {
          displays.end_session(id);
          Response ended = error_reply(Error{engine::ErrorCode::unauthorized,
                                             "session " + std::to_string(id) +
                                                 " has ended: this patient screen's token no "
                                                 "longer works",
                                             ""});
          ended.set(http::field::www_authenticate, "Bearer");
          return ended;
        }
        auto patient = services.patients.get_patient(session->value("patient_id", std::int64_t{0}));
        if (!patient) return error_reply(patient.error());
        Response res = json_response(
            http::status::ok, {{"session_id", id},
                               {"state", session->value("state", std::string())},
                               {"first_name", display_first_name(*patient)},
                               {"affected_side", patient->value("affected_side", std::string())},
                               {"plan", session->value("plan", json::object())},
                               {"trials_total", session->value("trials_total", 0)},
                               {"websocket", display_socket_path(id)}});
        res.set(http::field::cache_control, "no-store");
        return res;
      }));
  router.add_public(
      http::verb::post, "/api/displays/exchange",
      [&services, &auth, secure = cookies.secure_cookie](const RequestContext& c) -> Reply {
        auto body = body_json(c);
        if (!body) return error_reply(body.error());
        JsonReader r(*body, "");
        r.only({"code"});
        const std::string code = r.string("code", std::nullopt, 64);
        if (!r.ok()) return error_reply(*r.error());
        if (!DisplayRegistry::is_code_text(code))
          return error_reply(Error{engine::ErrorCode::invalid_field,
                                   "code must be " + std::to_string(kDisplayCodeLength) +
                                       " characters of " + std::string(kDisplayCodeAlphabet),
                                   "code"});
        json patient;
        const auto session_open = [&services, &patient](std::int64_t session_id) {
          auto session = services.sessions->get_session(session_id);
          if (!session || session_has_ended(*session)) return false;
          auto found = services.patients.get_patient(session->value("patient_id", std::int64_t{0}));
          if (!found) return false;
          patient = std::move(*found);
          return true;
        };
        int retry_after_s = 0;
        auto exchanged =
            auth.exchange_display_code(code, c.remote_address, session_open, retry_after_s);
        if (!exchanged) {
          Response refused = error_reply(exchanged.error());
          if (exchanged.error().code == engine::ErrorCode::too_many_requests)
            refused.set(http::field::retry_after, std::to_string(retry_after_s));
          return refused;
        }
        Response res = json_response(http::status::ok,
                                     {{"session_id", exchanged->session_id},
                                      {"display_id", exchanged->id},
                                      {"websocket", display_socket_path(exchanged->session_id)},
                                      {"expires_at", exchanged->expires_at},
                                      {"first_name", display_first_name(patient)}});
        res.set(http::field::set_cookie,
                display_cookie_header(exchanged->token, exchanged->max_age_s, secure));
        res.set(http::field::cache_control, "no-store");
        return res;
      });
}

}  // namespace

void add_api_routes(Router& router, Services& services, const ApiRoutesConfig& config) {
  router.add(
      http::verb::get, "/healthz",
      [&services](const RequestContext&) { return health_reply(services.sessions->health()); },
      RouteThread::io);
  router.add(http::verb::get, "/api/demo-plan", [](const RequestContext&) {
    return json_response(http::status::ok, {{"plan", demo_plan_json()},
                                            {"patient_model", demo_patient_model_json()}});
  });

  // In the field tables' order, which the dashboard's plan form follows.
  router.add(http::verb::get, "/api/schema/plan", [](const RequestContext&) {
    static const std::string text = plan_json_schema().dump();
    return text_response(http::status::ok, text, "application/schema+json");
  });

  // docs/openapi.json with the plan schema put in, built now so that a broken one stops the
  // start rather than a request.
  router.add(http::verb::get, "/api/openapi.json",
             [&text = openapi_document_text()](const RequestContext&) {
               return text_response(http::status::ok, text, "application/json");
             });

  router.add(http::verb::post, "/api/trajectories/preview", [](const RequestContext& c) {
    auto body = body_json(c);
    if (!body) return error_reply(body.error());
    return reply(trajectory_preview(*body));
  });

  router.add(http::verb::post, "/api/plans/preview", [&services](const RequestContext& c) {
    auto body = body_json(c);
    if (!body) return error_reply(body.error());
    return reply(services.patients.preview_plan(*body, *c.principal));
  });

  router.add(http::verb::post, "/api/patients", [&services](const RequestContext& c) {
    auto body = body_json(c);
    if (!body) return error_reply(body.error());
    return reply(services.patients.create_patient(*body, *c.principal), http::status::created);
  });
  router.add(http::verb::get, "/api/patients", [&services](const RequestContext& c) {
    return reply(services.patients.list_patients(*c.principal, c.params));
  });
  router.add(http::verb::get, "/api/patients/{id}",
             with_id([&services](const RequestContext&, std::int64_t id) {
               return reply(services.patients.get_patient(id));
             }));
  router.add(http::verb::patch, "/api/patients/{id}",
             with_id([&services](const RequestContext& c, std::int64_t id) {
               auto body = body_json(c);
               if (!body) return error_reply(body.error());
               return reply(services.patients.update_patient(id, *body));
             }));
  router.add(http::verb::post, "/api/patients/{id}/disable",
             with_id([&services](const RequestContext&, std::int64_t id) {
               return reply(services.patients.set_patient_disabled(id, true));
             }));
  router.add(http::verb::post, "/api/patients/{id}/enable",
             with_id([&services](const RequestContext&, std::int64_t id) {
               return reply(services.patients.set_patient_disabled(id, false));
             }));
  router.add(http::verb::post, "/api/patients/{id}/plans",
             with_id([&services](const RequestContext& c, std::int64_t id) {
               auto body = body_json(c);
               if (!body) return error_reply(body.error());
               return reply(services.patients.save_plan(id, *body), http::status::created);
             }));
  router.add(http::verb::get, "/api/patients/{id}/plans",
             with_id([&services](const RequestContext&, std::int64_t id) {
               return reply(services.patients.list_plans(id));
             }));
  router.add(http::verb::get, "/api/patients/{id}/scores",
             with_id([&services](const RequestContext&, std::int64_t id) {
               return reply(services.patients.list_scores(id));
             }));
  router.add(http::verb::post, "/api/patients/{id}/scores",
             with_id([&services](const RequestContext& c, std::int64_t id) {
               auto body = body_json(c);
               if (!body) return error_reply(body.error());
               return reply(services.patients.add_score(id, *body, *c.principal),
                            http::status::created);
             }));
  router.add(http::verb::delete_, "/api/patients/{id}/scores/{score_id}",
             with_id([&services](const RequestContext& c, std::int64_t id) -> Reply {
               auto score_id = id_param(c, "score_id");
               if (!score_id) return error_reply(score_id.error());
               if (auto deleted = services.patients.delete_score(id, *score_id); !deleted)
                 return error_reply(deleted.error());
               return json_response(http::status::ok, {{"id", *score_id}, {"deleted", true}});
             }));
  router.add(http::verb::get, "/api/patients/{id}/sessions",
             with_id([&services](const RequestContext&, std::int64_t id) {
               return reply(services.sessions->list_patient_sessions(id));
             }));
  router.add(http::verb::get, "/api/patients/{id}/progress",
             with_id([&services](const RequestContext&, std::int64_t id) {
               auto progress = patient_progress(services.store, id);
               if (progress) (*progress)["reference"] = healthy_reference(services.plans.robot());
               return reply(progress);
             }));

  router.add(http::verb::post, "/api/sessions", [&services](const RequestContext& c) {
    auto body = body_json(c);
    if (!body) return error_reply(body.error());
    return reply(services.sessions->create_session(*body, *c.principal), http::status::created);
  });
  router.add(http::verb::get, "/api/sessions/{id}",
             with_id([&services](const RequestContext&, std::int64_t id) {
               return reply(services.sessions->get_session(id));
             }));
  router.add(http::verb::patch, "/api/sessions/{id}",
             with_id([&services](const RequestContext& c, std::int64_t id) {
               auto body = body_json(c);
               if (!body) return error_reply(body.error());
               return reply(services.sessions->set_notes(id, *body));
             }));
  router.add(http::verb::post, "/api/sessions/{id}/assistance",
             with_id([&services](const RequestContext& c, std::int64_t id) {
               auto body = body_json(c);
               if (!body) return error_reply(body.error());
               return reply(services.sessions->set_live_assistance(id, *body, *c.principal));
             }));
  router.add(http::verb::post, "/api/sessions/{id}/continue",
             with_id([&services](const RequestContext& c, std::int64_t id) {
               return reply(continue_session(services, id, *c.principal), http::status::created);
             }));
  for (auto command : {engine::SessionCommand::start, engine::SessionCommand::pause,
                       engine::SessionCommand::resume, engine::SessionCommand::stop,
                       engine::SessionCommand::estop})
    add_command(router, *services.sessions, command);
  router.add(http::verb::get, "/api/sessions/{id}/trials",
             with_id([&services](const RequestContext&, std::int64_t id) {
               services.sessions->settle(id);
               return reply(stored_trials(services.store, id));
             }));
  router.add(
      http::verb::get, "/api/sessions/{id}/trials/{index}/path",
      with_id([&services](const RequestContext& c, std::int64_t id) {
        auto index = index_param(c, "index");
        if (!index) return error_reply(index.error());
        services.sessions->settle(id);
        return reply(stored_trial_path(services.db_path, services.plans, id, *index, c.params));
      }));
  router.add(http::verb::get, "/api/sessions/{id}/events",
             with_id([&services](const RequestContext&, std::int64_t id) {
               services.sessions->settle(id);
               return reply(stored_events(services.store, id));
             }));
  add_export_routes(router, services, config.report_limits);
  add_fit_routes(router, services);
  add_websocket(router, *services.sessions, config);
  add_patient_websocket(router, *services.sessions, config);
  if (config.auth != nullptr) add_auth_routes(router, *config.auth, config.auth_routes);
  if (config.auth != nullptr)
    add_display_routes(router, services, *config.auth, config.auth_routes);
  guard_api_routes(router, services, config.auth);
}

}  // namespace bead::server
