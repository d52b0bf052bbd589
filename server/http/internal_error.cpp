#include "server/http/internal_error.hpp"

#include <string>

#include "server/http/log.hpp"

namespace bead::server {

Reply without_internal_detail(Reply reply, std::string_view request_id, std::string_view method,
                              std::string_view target) {
  const auto status = reply.result_int();
  if (status < 500 || status == 503 || reply.stream) return reply;
  log_event(LogLevel::error, "request_failed",
            {{"request_id", std::string(request_id)},
             {"method", std::string(method)},
             {"target", std::string(target.substr(0, 200))},
             {"status", std::to_string(status)},
             {"detail", reply.body().substr(0, 2000)}});
  nlohmann::json error = error_object(
      engine::ErrorCode::internal_error,
      "the server could not complete the request; its log has the details under request id " +
          std::string(request_id));
  error["request_id"] = std::string(request_id);
  Reply hidden = json_response(http::status::internal_server_error, {{"error", error}});
  for (const auto& field : reply.base())
    if (field.name() == http::field::retry_after) hidden.set(field.name(), field.value());
  return hidden;
}

}  // namespace bead::server
