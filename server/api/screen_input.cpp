#include "server/api/screen_input.hpp"

#include <algorithm>
#include <cmath>

#include "server/json/json_document.hpp"
#include "server/json/json_reader.hpp"
#include "server/json/value_excerpt.hpp"

namespace bead::server {

engine::Result<ScreenFrame> parse_screen_frame(std::string_view text) {
  if (text.size() > kMaxInputFrameBytes) {
    return engine::Error{engine::ErrorCode::body_too_large,
                         "a screen frame is at most " + std::to_string(kMaxInputFrameBytes) +
                             " bytes (got " + std::to_string(text.size()) + ")",
                         ""};
  }
  auto doc = parse_json_document(text, "frame");
  if (!doc) return doc.error();
  JsonReader r(*doc, "");
  const std::string type = r.one_of("type", std::nullopt, {"input", "ping"});
  if (!r.ok()) return *r.error();
  ScreenFrame frame;
  frame.ping = type == "ping";
  if (frame.ping) {
    r.only({"type", "seq"});
  } else {
    r.only({"type", "seq", "force_n"});
  }
  frame.seq = r.integer("seq", std::nullopt, 0, (1LL << 53));
  if (!r.ok()) return *r.error();
  if (frame.ping) return frame;
  const nlohmann::json& force = r.array("force_n", 3, 3);
  if (!r.ok()) return *r.error();
  for (std::size_t i = 0; i < 3; ++i) {
    if (!force[i].is_number() || !std::isfinite(force[i].get<double>())) {
      return engine::Error{engine::ErrorCode::invalid_field,
                           "force_n[" + std::to_string(i) +
                               "] must be a finite number of newtons (got " +
                               value_excerpt(force[i]) + ")",
                           "force_n[" + std::to_string(i) + "]"};
    }
    frame.force_n[static_cast<Eigen::Index>(i)] = force[i].get<double>();
  }
  return frame;
}

bool InputRateLimit::allow(std::chrono::steady_clock::time_point now) {
  if (last_ != std::chrono::steady_clock::time_point{}) {
    const double elapsed = std::chrono::duration<double>(now - last_).count();
    tokens_ = std::min(burst_, tokens_ + std::max(0.0, elapsed) * rate_per_s_);
  }
  last_ = now;
  if (tokens_ >= 1.0) {
    tokens_ -= 1.0;
    return true;
  }
  ++refused_;
  return false;
}

}  // namespace bead::server
