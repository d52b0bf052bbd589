#include "server/api/patient_socket.hpp"

#include <charconv>
#include <map>
#include <memory>
#include <mutex>
#include <vector>

#include "server/api/access_policy.hpp"
#include "server/api/screen_input.hpp"
#include "server/api/websocket_support.hpp"
#include "server/http/error_reply.hpp"
#include "server/http/http_types.hpp"

namespace bead::server {
namespace {

using nlohmann::json;

std::int64_t session_id_of(const WsConnection& connection) {
  std::int64_t id = 0;
  const auto text = connection.params().path_param("id");
  std::from_chars(text.data(), text.data() + text.size(), id);
  return id;
}

bool is_display_of(const std::optional<Principal>& who, std::int64_t session_id) {
  return who && who->role == "display" && who->display_session_id == session_id;
}

json error_frame(engine::ErrorCode code, const std::string& message,
                 const std::string& field = "") {
  json frame = {{"type", "error"}, {"code", std::string(to_string(code))}, {"message", message}};
  if (!field.empty()) frame["field"] = field;
  return frame;
}

// The screens of every session: which socket is a session's input (one at a time: a second
// screen takes over), and each input socket's session and rate. The lock is these sockets'
// own; neither the tick nor a command ever takes it.
class PatientScreens {
 public:
  struct Link {
    std::weak_ptr<WsConnection> connection;
    std::int64_t session_id = 0;
    std::shared_ptr<engine::Session> session;  // once it is live
    InputRateLimit rate;
    std::chrono::steady_clock::time_point told_rate{};
  };

  // This display's socket becomes its session's input; the one it replaces is told and closed.
  void take_input(const std::shared_ptr<WsConnection>& connection, std::int64_t session_id) {
    std::shared_ptr<WsConnection> replaced;
    {
      std::lock_guard lock(mutex_);
      auto& owner = input_of_[session_id];
      if (auto old = owner.lock(); old && old != connection) {
        replaced = old;
        // Its input ends now, not when its socket has closed.
        if (auto link = links_.find(old.get()); link != links_.end()) {
          if (link->second.session) link->second.session->human_input().disconnect();
          links_.erase(link);
        }
      }
      owner = connection;
      links_[connection.get()] = Link{connection, session_id, nullptr, InputRateLimit{}, {}};
    }
    if (replaced) {
      replaced->send_text(dump_json(error_frame(
          engine::ErrorCode::conflict,
          "another patient screen took over this session's input; this one only watches")));
      replaced->close();
    }
  }

  // The frame applied to the session; the answer (a pong, an error frame) otherwise.
  std::optional<json> input(const std::shared_ptr<WsConnection>& connection,
                            SessionService& service, const std::string& text) {
    const auto now = std::chrono::steady_clock::now();
    std::lock_guard lock(mutex_);
    auto it = links_.find(connection.get());
    if (it == links_.end()) {
      // A watcher's socket: it may ping, nothing more.
      auto frame = parse_screen_frame(text);
      if (frame && frame->ping) return json{{"type", "pong"}, {"seq", frame->seq}};
      return error_frame(engine::ErrorCode::forbidden,
                         "only the patient screen of this session sends input");
    }
    Link& link = it->second;
    if (!link.rate.allow(now)) {
      // Said at most once a second; every frame beyond the rate is counted.
      if (now - link.told_rate < std::chrono::seconds(1)) return json();
      link.told_rate = now;
      return error_frame(engine::ErrorCode::too_many_requests,
                         "at most 250 input frames a second; " +
                             std::to_string(link.rate.refused()) + " refused so far");
    }
    auto frame = parse_screen_frame(text);
    if (!frame) return error_frame(frame.error().code, frame.error().message, frame.error().field);
    if (frame->ping) return json{{"type", "pong"}, {"seq", frame->seq}};
    if (!link.session) {
      link.session = service.live_session(link.session_id);
      if (!link.session)
        return error_frame(engine::ErrorCode::invalid_transition,
                           "the session has not started: input is taken while it runs");
      link.session->human_input().connect();
    }
    engine::Session& session = *link.session;
    if (!session.patient_is_human())
      return error_frame(engine::ErrorCode::invalid_field,
                         "this session's patient is simulated: input is taken only when its "
                         "patient_model has \"kind\": \"human\"",
                         "patient_model.kind");
    session.human_input().write(frame->force_n, frame->seq, session.ticks());
    return std::nullopt;
  }

  // The open sockets of a display (its input socket, if it still is one).
  std::vector<std::shared_ptr<WsConnection>> of_display(const std::string& display_id) {
    std::vector<std::shared_ptr<WsConnection>> out;
    std::lock_guard lock(mutex_);
    for (const auto& [key, link] : links_) {
      auto open = link.connection.lock();
      if (open && open->principal() && open->principal()->display_id == display_id)
        out.push_back(std::move(open));
    }
    return out;
  }

  void closed(const WsConnection& connection) {
    std::lock_guard lock(mutex_);
    auto it = links_.find(&connection);
    if (it == links_.end()) return;
    if (it->second.session) it->second.session->human_input().disconnect();
    if (auto owner = input_of_.find(it->second.session_id);
        owner != input_of_.end() && owner->second.lock().get() == &connection)
      input_of_.erase(owner);
    links_.erase(it);
  }

 private:
  std::mutex mutex_;
  std::map<const WsConnection*, Link> links_;
  std::map<std::int64_t, std::weak_ptr<WsConnection>> input_of_;
};

// What the screen is told first: the session's state and plan, nothing of the patient's record.
json screen_hello(const json& session) {
  json shown = json::object();
  for (const char* key : {"id", "state", "t_s", "active_s", "trials_completed", "trials_total",
                          "plan", "duration_s", "movements"})
    if (session.contains(key)) shown[key] = session[key];
  return {{"type", "hello"}, {"session", shown}};
}

}  // namespace

void add_patient_websocket(Router& router, SessionService& service, const ApiRoutesConfig& config) {
  auto screens = std::make_shared<PatientScreens>();
  WsHandlers ws;
  ws.accept = [&service, config](const RequestContext& c) -> std::optional<Response> {
    constexpr std::string_view kAction = "WS /ws/sessions/{id}/patient";
    // A screen sees its own session only; a therapist who may see the session may watch too.
    if (auto refused = refuse_session_socket(c, LiveSocket::patient, service, config, kAction))
      return refused;
    audit_socket(c, config, kAction, 101);
    return std::nullopt;
  };
  DisplayRegistry* displays = config.auth != nullptr ? &config.auth->displays() : nullptr;
  if (displays != nullptr) {
    // A revoked display, or one whose session has ended, shows nothing more.
    displays->set_end_listener([screens](const std::string& display_id, std::int64_t) {
      for (const auto& connection : screens->of_display(display_id)) {
        connection->send_text(dump_json(error_frame(
            engine::ErrorCode::unauthorized,
            "this patient screen has ended: the therapist ended it, or the session ended")));
        connection->close();
      }
    });
  }
  if (displays != nullptr)
    service.set_end_listener(
        [displays](std::int64_t session_id) { displays->end_session(session_id); });
  ws.on_open = [&service, screens, displays, pool = config.pool](
                   std::shared_ptr<WsConnection> connection, const RouteParams&) {
    const std::int64_t id = session_id_of(*connection);
    service.hub().subscribe(id, connection);
    if (is_display_of(connection->principal(), id)) {
      screens->take_input(connection, id);
      if (displays != nullptr) displays->connection_opened(connection->principal()->display_id);
    }
    std::weak_ptr<WsConnection> weak = connection;
    const bool queued = run_blocking(pool, [&service, weak, id] {
      auto session = service.get_session(id);  // reads the database
      if (auto open = weak.lock())
        open->send_text(dump_json(screen_hello(session ? *session : json::object())));
    });
    if (!queued) connection->close();
  };
  ws.on_message = [&service, screens](std::shared_ptr<WsConnection> connection,
                                      const std::string& text) {
    auto answer = screens->input(connection, service, text);
    if (answer && !answer->is_null()) connection->send_text(dump_json(*answer));
  };
  ws.on_close = [&service, screens, displays](std::shared_ptr<WsConnection> connection) {
    service.hub().unsubscribe_all(*connection);
    screens->closed(*connection);
    if (displays != nullptr && is_display_of(connection->principal(), session_id_of(*connection)))
      displays->connection_closed(connection->principal()->display_id);
  };
  router.add_websocket("/ws/sessions/{id}/patient", std::move(ws));
}

}  // namespace bead::server
