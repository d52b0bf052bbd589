#include "server/api_routes.hpp"

#include <charconv>

#include "server/json_reader.hpp"
#include "server/plan_json.hpp"
#include "server/trajectory_json.hpp"

namespace bead::server {
namespace {

using engine::Error;
using engine::Result;
using nlohmann::json;

Response error_reply(const Error& e) {
  return error_response(status_for(e), e.code, e.message, e.field);
}

Response reply(const Result<json>& result, http::status ok = http::status::ok) {
  if (!result) return error_reply(result.error());
  return json_response(ok, *result);
}

Result<std::int64_t> id_param(const RequestContext& c, std::string_view name = "id") {
  const std::string_view text = c.params.path_param(name);
  std::int64_t id = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), id);
  if (ec != std::errc() || end != text.data() + text.size() || id <= 0)
    return Error{"not_found", "no resource with id '" + std::string(text) + "'", ""};
  return id;
}

Result<json> body_json(const RequestContext& c) {
  json body = json::parse(c.request.body(), nullptr, false);
  if (body.is_discarded()) return Error{"malformed_json", "the request body is not valid JSON", ""};
  if (!body.is_object())
    return Error{"malformed_json", "the request body must be a JSON object", ""};
  return body;
}

template <class F>
Handler with_id(F f) {
  return [f](const RequestContext& c) -> Response {
    auto id = id_param(c);
    if (!id) return error_reply(id.error());
    return f(c, *id);
  };
}

void add_command(Router& router, SessionService& service, engine::SessionCommand command) {
  const std::string path = "/api/sessions/{id}/" + std::string(to_string(command));
  router.add(http::verb::post, path,
             with_id([&service, command](const RequestContext&, std::int64_t id) {
               return reply(service.command(id, command));
             }));
}

// A preview is drawn by a browser: a few hundred thousand samples at most.
constexpr std::size_t kMaxPreviewSamples = 200'000;

Result<json> trajectory_preview(const json& body) {
  JsonReader r(body, "");
  r.only({"spec", "rate_hz"});
  const double rate_hz = r.finite_number("rate_hz", 100.0);
  if (!r.ok()) return *r.error();
  if (!r.has("spec")) return Error{"missing_field", "spec is required", "spec"};
  auto trajectory = trajectory_from_json(body.at("spec"), "spec");
  if (!trajectory) return trajectory.error();
  auto times =
      engine::SampleTimes::make(trajectory->duration_s(), rate_hz, "rate_hz", kMaxPreviewSamples);
  if (!times) return times.error();
  return trajectory_preview_json(*trajectory, *times);
}

void add_websocket(Router& router, SessionService& service) {
  WsHandlers ws;
  ws.accept = [&service](const RequestContext& c) -> std::optional<Response> {
    auto id = id_param(c);
    if (!id) return error_reply(id.error());
    auto session = service.get_session(*id);
    if (!session) return error_reply(session.error());
    return std::nullopt;
  };
  ws.on_open = [&service](std::shared_ptr<WsConnection> connection, const RouteParams& params) {
    std::int64_t id = 0;
    const auto text = params.path_param("id");
    std::from_chars(text.data(), text.data() + text.size(), id);
    // Subscribe first: a state change between the hello and the subscription would be lost.
    service.hub().subscribe(id, connection);
    auto session = service.get_session(id);
    connection->send_text(dump_json({{"type", "hello"}, {"session", session ? *session : json()}}));
  };
  ws.on_message = [&service](std::shared_ptr<WsConnection> connection, const std::string& text) {
    std::int64_t id = 0;
    const auto param = connection->params().path_param("id");
    std::from_chars(param.data(), param.data() + param.size(), id);
    json message = json::parse(text, nullptr, false);
    std::string name = message.is_object() ? message.value("command", std::string()) : "";
    json result = {{"type", "command_result"}, {"command", name}};
    const auto command = engine::session_command_from_string(name);
    if (!command) {
      result["ok"] = false;
      result["error"] = error_object(
          "invalid_field", "command must be one of start, pause, resume, stop, estop", "command");
    } else if (auto done = service.command(id, *command); !done) {
      result["ok"] = false;
      result["error"] = error_object(done.error().code, done.error().message, done.error().field);
    } else {
      result["ok"] = true;
    }
    connection->send_text(dump_json(result));
  };
  ws.on_close = [&service](std::shared_ptr<WsConnection> connection) {
    service.hub().unsubscribe_all(*connection);
  };
  router.add_websocket("/ws/sessions/{id}", std::move(ws));
}

}  // namespace

http::status status_for(const Error& e) {
  if (e.code == "not_found") return http::status::not_found;
  if (e.code == "invalid_transition") return http::status::conflict;
  if (e.code == "malformed_json") return http::status::bad_request;
  if (e.code == "shutting_down") return http::status::service_unavailable;
  if (e.code == "invalid_field" || e.code == "missing_field" || e.code == "unknown_field")
    return http::status::unprocessable_entity;
  return http::status::internal_server_error;
}

void add_api_routes(Router& router, SessionService& service) {
  router.add(http::verb::get, "/healthz", [](const RequestContext&) {
    return json_response(http::status::ok, {{"status", "ok"}});
  });
  router.add(http::verb::get, "/api/demo-plan", [](const RequestContext&) {
    return json_response(http::status::ok, {{"plan", demo_plan_json()},
                                            {"patient_model", demo_patient_model_json()}});
  });

  router.add(http::verb::post, "/api/trajectories/preview", [](const RequestContext& c) {
    auto body = body_json(c);
    if (!body) return error_reply(body.error());
    return reply(trajectory_preview(*body));
  });

  router.add(http::verb::post, "/api/patients", [&service](const RequestContext& c) {
    auto body = body_json(c);
    if (!body) return error_reply(body.error());
    return reply(service.create_patient(*body), http::status::created);
  });
  router.add(http::verb::get, "/api/patients",
             [&service](const RequestContext&) { return reply(service.list_patients()); });
  router.add(http::verb::get, "/api/patients/{id}",
             with_id([&service](const RequestContext&, std::int64_t id) {
               return reply(service.get_patient(id));
             }));
  router.add(http::verb::get, "/api/patients/{id}/sessions",
             with_id([&service](const RequestContext&, std::int64_t id) {
               return reply(service.list_patient_sessions(id));
             }));
  router.add(http::verb::get, "/api/patients/{id}/progress",
             with_id([&service](const RequestContext&, std::int64_t id) {
               return reply(service.patient_progress(id));
             }));

  router.add(http::verb::post, "/api/sessions", [&service](const RequestContext& c) {
    auto body = body_json(c);
    if (!body) return error_reply(body.error());
    return reply(service.create_session(*body), http::status::created);
  });
  router.add(http::verb::get, "/api/sessions/{id}",
             with_id([&service](const RequestContext&, std::int64_t id) {
               return reply(service.get_session(id));
             }));
  for (auto command : {engine::SessionCommand::start, engine::SessionCommand::pause,
                       engine::SessionCommand::resume, engine::SessionCommand::stop,
                       engine::SessionCommand::estop})
    add_command(router, service, command);
  router.add(http::verb::get, "/api/sessions/{id}/trials",
             with_id([&service](const RequestContext&, std::int64_t id) {
               return reply(service.trials(id));
             }));
  router.add(http::verb::get, "/api/sessions/{id}/events",
             with_id([&service](const RequestContext&, std::int64_t id) {
               return reply(service.events(id));
             }));
  router.add(http::verb::get, "/api/sessions/{id}/telemetry",
             with_id([&service](const RequestContext& c, std::int64_t id) {
               const auto format = c.params.query_param("format").value_or("csv");
               if (format != "csv")
                 return error_response(http::status::unprocessable_entity, "invalid_field",
                                       "format must be \"csv\"", "format");
               std::string csv;
               if (auto done = service.telemetry_csv(id, csv); !done)
                 return error_reply(done.error());
               Response r =
                   text_response(http::status::ok, std::move(csv), "text/csv; charset=utf-8");
               r.set(http::field::content_disposition,
                     "attachment; filename=\"session-" + std::to_string(id) + "-telemetry.csv\"");
               return r;
             }));
  add_websocket(router, service);
}

}  // namespace bead::server
