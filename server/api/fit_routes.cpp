#include "server/api/fit_routes.hpp"

#include <charconv>
#include <optional>

#include "server/api/exercise_library.hpp"
#include "server/api/reach_calibrations.hpp"
#include "server/api/route_helpers.hpp"
#include "server/json/reach_workspace_json.hpp"

namespace bead::server {
namespace {

using nlohmann::json;

// ?patient_id=N, or none; an Error naming patient_id when it is not an id.
engine::Result<std::optional<std::int64_t>> patient_id_query(const RouteParams& params) {
  const auto text = params.query_param("patient_id");
  if (!text) return std::optional<std::int64_t>{};
  std::int64_t id = 0;
  const auto [end, ec] = std::from_chars(text->data(), text->data() + text->size(), id);
  if (ec != std::errc() || end != text->data() + text->size() || id < 1)
    return engine::invalid("patient_id", "patient_id must be a patient's id (a number from 1)");
  return std::optional<std::int64_t>(id);
}

}  // namespace

void add_fit_routes(Router& router, Services& services) {
  router.add(http::verb::get, "/api/calibration/plan", [&services](const RequestContext&) {
    return json_response(http::status::ok,
                         {{"plan", calibration_plan_json(services.plans.robot())}});
  });
  router.add(http::verb::post, "/api/patients/{id}/calibrations",
             with_id([&services](const RequestContext& c, std::int64_t id) {
               auto body = body_json(c);
               if (!body) return error_reply(body.error());
               // A session that has just ended reads complete.
               if (auto s = body->find("session_id"); s != body->end() && s->is_number_integer())
                 services.sessions->settle(s->get<std::int64_t>());
               return reply(add_reach_calibration(services.store, id, *body, *c.principal,
                                                  services.plans.robot()),
                            http::status::created);
             }));
  router.add(http::verb::get, "/api/patients/{id}/calibrations",
             with_id([&services](const RequestContext&, std::int64_t id) {
               return reply(list_reach_calibrations(services.store, id));
             }));

  router.add(http::verb::get, "/api/presets", [&services](const RequestContext& c) {
    return reply(list_exercise_presets(services.store, *c.principal));
  });
  router.add(http::verb::post, "/api/presets", [&services](const RequestContext& c) {
    auto body = body_json(c);
    if (!body) return error_reply(body.error());
    return reply(save_exercise_preset(services.store, *body, *c.principal, services.plans.robot()),
                 http::status::created);
  });
  router.add(http::verb::get, "/api/presets/{id}",
             with_id([&services](const RequestContext& c, std::int64_t id) {
               return reply(get_exercise_preset(services.store, id, *c.principal));
             }));
  router.add(
      http::verb::get, "/api/presets/{id}/picture.svg",
      with_id([&services](const RequestContext& c, std::int64_t id) -> Reply {
        auto patient = patient_id_query(c.params);
        if (!patient) return error_reply(patient.error());
        if (*patient) {
          if (auto ok = services.patients.check_patient_access(**patient, *c.principal); !ok)
            return error_reply(engine::Error{ok.error().code, ok.error().message, "patient_id"});
        }
        auto svg = exercise_preset_picture(services.store, id, *patient, *c.principal,
                                           services.plans.robot());
        if (!svg) return error_reply(svg.error());
        return text_response(http::status::ok, std::move(*svg), "image/svg+xml");
      }));
}

}  // namespace bead::server
