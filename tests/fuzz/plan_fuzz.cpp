// libFuzzer target: the JSON readers behind POST /api/sessions and POST /api/trajectories/preview
// (docs/fuzzing.md). The first byte picks the reader, the rest is parsed as the routes parse a
// body (parse_json_document):
//   'p' a session plan     plan_from_json, MovementSchedule::from_plan, the round trip of the
//                          normal form (plan_to_json)
//   'm' a patient model    patient_model_from_json and its round trip
//   't' a trajectory spec  trajectory_from_json, then sampled as a preview
// (any other byte picks by its value modulo 3). A validation error is a fine outcome; a crash,
// a sanitizer report, an error without code or message or with a message longer than
// kMaxErrorBytes (one that copies the input), or a normal form that does not read back as
// itself is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "engine/core/result.hpp"
#include "engine/device/robot_config.hpp"
#include "engine/therapy/movement_schedule.hpp"
#include "engine/trajectory/sample_times.hpp"
#include "server/http/http_types.hpp"
#include "server/json/json_document.hpp"
#include "server/json/patient_model_json.hpp"
#include "server/json/plan_json.hpp"
#include "server/json/trajectory_json.hpp"

namespace {

using nlohmann::json;
namespace engine = bead::engine;
namespace server = bead::server;

// Samples of a trajectory per input: enough to touch every segment, cheap enough to run often.
constexpr std::size_t kMaxSamples = 1000;

// Messages name fields and echo values cut short: none comes near this.
constexpr std::size_t kMaxErrorBytes = 1000;

[[noreturn]] void finding(const std::string& what) {
  std::fprintf(stderr, "plan_fuzz: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

// Errors are values a user acts on: they always have a code and a message.
void check_error(const engine::Error& e, const char* reader) {
  if (to_string(e.code).empty() || e.message.empty())
    finding(std::string(reader) + " returned an error without code or message (field \"" + e.field +
            "\")");
  if (e.message.size() > kMaxErrorBytes || e.field.size() > kMaxErrorBytes)
    finding(std::string(reader) + " returned an error of " + std::to_string(e.message.size()) +
            " bytes (field of " + std::to_string(e.field.size()) +
            "): " + e.message.substr(0, 200));
  // The error body is serialised as the routes do it.
  (void)server::dump_json(server::error_object(e.code, e.message, e.field));
}

void fuzz_plan(const json& j) {
  const engine::RobotConfig robot;
  auto plan = server::plan_from_json(j, "plan", robot);
  if (!plan) return check_error(plan.error(), "plan_from_json");
  const auto schedule = engine::MovementSchedule::from_plan(*plan, robot);
  (void)schedule;
  // docs/api.md: the normal form reads back as the same plan.
  const json normal = server::plan_to_json(*plan);
  auto again = server::plan_from_json(normal, "plan", robot);
  if (!again)
    finding("the normal form of an accepted plan is refused: " + again.error().message +
            "\nnormal form: " + server::dump_json(normal));
  if (server::plan_to_json(*again) != normal)
    finding("the normal form does not read back as itself: " + server::dump_json(normal));
}

void fuzz_patient_model(const json& j) {
  auto model = server::patient_model_from_json(j, "patient_model");
  if (!model) return check_error(model.error(), "patient_model_from_json");
  const json normal = server::patient_model_to_json(*model);
  auto again = server::patient_model_from_json(normal, "patient_model");
  if (!again)
    finding("the normal form of an accepted patient model is refused: " + again.error().message +
            "\nnormal form: " + server::dump_json(normal));
  if (server::patient_model_to_json(*again) != normal)
    finding("the patient model's normal form does not read back as itself: " +
            server::dump_json(normal));
}

void fuzz_trajectory(const json& j) {
  auto trajectory = server::trajectory_from_json(j, "spec");
  if (!trajectory) return check_error(trajectory.error(), "trajectory_from_json");
  const double duration = trajectory->duration_s();
  // As the preview route samples, at a rate that keeps to kMaxSamples.
  const double rate_hz = static_cast<double>(kMaxSamples - 1) / duration;
  auto times = engine::SampleTimes::make(duration, rate_hz, "rate_hz", kMaxSamples);
  if (!times) return check_error(times.error(), "SampleTimes::make");
  (void)server::dump_json(server::trajectory_preview_json(*trajectory, *times));
  // Before the start and after the end it rests.
  (void)trajectory->at(-1.0);
  (void)trajectory->at(duration + 1.0);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  // As the routes and the command line read it: within the depth limit, each key once.
  const auto document = server::parse_json_document(
      std::string_view(reinterpret_cast<const char*>(data) + 1, size - 1));
  if (!document) {
    check_error(document.error(), "parse_json_document");
    return 0;
  }
  const json& j = *document;
  switch (data[0]) {
    case 'p':
      fuzz_plan(j);
      break;
    case 'm':
      fuzz_patient_model(j);
      break;
    case 't':
      fuzz_trajectory(j);
      break;
    default:
      switch (data[0] % 3) {
        case 0:
          fuzz_plan(j);
          break;
        case 1:
          fuzz_patient_model(j);
          break;
        default:
          fuzz_trajectory(j);
          break;
      }
  }
  return 0;
}
