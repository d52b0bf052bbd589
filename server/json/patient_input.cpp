#include "server/json/patient_input.hpp"

#include <algorithm>
#include <chrono>
#include <optional>

#include "db/patient_choices.hpp"
#include "server/json/json_reader.hpp"
#include "server/json/value_excerpt.hpp"

namespace bead::server {
namespace {

using engine::Error;
using engine::Result;

constexpr std::size_t kMaxNameCharacters = 100;
constexpr std::size_t kMaxNotesCharacters = 2000;
constexpr std::size_t kMaxQueryCharacters = 100;

constexpr std::size_t kMaxDiagnosisCharacters = 200;

const std::vector<std::string_view> kFields = {"display_name", "birth_year", "affected_side",
                                               "notes",        "diagnosis",  "onset_date",
                                               "dominant_hand"};
// The fields null clears.
const std::vector<std::string_view> kClearable = {"birth_year", "onset_date"};

long long current_utc_year() {
  const auto days = std::chrono::floor<std::chrono::days>(std::chrono::system_clock::now());
  return static_cast<int>(std::chrono::year_month_day(days).year());
}

// Each field read the one way, for both bodies; `fallback` nullopt: required.
std::string read_display_name(JsonReader& r) {
  return r.string("display_name", std::nullopt, kMaxNameCharacters, true);
}
int read_birth_year(JsonReader& r) {
  return static_cast<int>(r.integer("birth_year", std::nullopt, 1900, current_utc_year()));
}
std::string read_affected_side(JsonReader& r, std::optional<std::string> fallback) {
  return r.one_of("affected_side", std::move(fallback), db::affected_sides());
}
std::string read_dominant_hand(JsonReader& r, std::optional<std::string> fallback) {
  return r.one_of("dominant_hand", std::move(fallback), db::dominant_hands());
}
std::string read_diagnosis(JsonReader& r, std::optional<std::string> fallback) {
  return r.string("diagnosis", std::move(fallback), kMaxDiagnosisCharacters);
}
std::string read_onset_date(JsonReader& r) {
  return r.date("onset_date", std::nullopt);
}
std::string read_notes(JsonReader& r, std::optional<std::string> fallback) {
  return r.string("notes", std::move(fallback), kMaxNotesCharacters);
}

std::size_t characters(std::string_view s) {
  return static_cast<std::size_t>(std::count_if(
      s.begin(), s.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; }));
}

}  // namespace

Result<db::NewPatient> new_patient_from_json(const nlohmann::json& body) {
  JsonReader r(body, "");
  r.only(kFields);
  db::NewPatient p;
  p.display_name = read_display_name(r);
  if (r.has("birth_year")) p.birth_year = read_birth_year(r);
  p.affected_side = read_affected_side(r, "unknown");
  p.notes = read_notes(r, "");
  p.diagnosis = read_diagnosis(r, "");
  if (r.has("onset_date")) p.onset_date = read_onset_date(r);
  p.dominant_hand = read_dominant_hand(r, "unknown");
  if (!r.ok()) return *r.error();
  return p;
}

Result<db::PatientUpdate> patient_update_from_json(const nlohmann::json& body) {
  JsonReader r(body, "");
  r.only(kFields);
  if (!r.ok()) return *r.error();
  if (body.empty()) {
    return Error{engine::ErrorCode::missing_field,
                 "the body must give at least one of display_name, birth_year, affected_side, "
                 "notes, diagnosis, onset_date, dominant_hand to change",
                 ""};
  }
  for (const auto& [key, value] : body.items()) {
    if (value.is_null() &&
        std::find(kClearable.begin(), kClearable.end(), key) == kClearable.end()) {
      r.fail(key, engine::ErrorCode::invalid_field,
             "cannot be null (only birth_year and onset_date are cleared with null)");
      return *r.error();
    }
  }
  db::PatientUpdate u;
  if (body.contains("display_name")) u.display_name = read_display_name(r);
  if (body.contains("birth_year")) {
    u.birth_year = body.at("birth_year").is_null() ? std::optional<int>()
                                                   : std::optional<int>(read_birth_year(r));
  }
  if (body.contains("affected_side")) u.affected_side = read_affected_side(r, std::nullopt);
  if (body.contains("notes")) u.notes = read_notes(r, std::nullopt);
  if (body.contains("diagnosis")) u.diagnosis = read_diagnosis(r, std::nullopt);
  if (body.contains("onset_date")) {
    u.onset_date = body.at("onset_date").is_null() ? std::optional<std::string>()
                                                   : std::optional<std::string>(read_onset_date(r));
  }
  if (body.contains("dominant_hand")) u.dominant_hand = read_dominant_hand(r, std::nullopt);
  if (!r.ok()) return *r.error();
  return u;
}

Result<db::PatientFilter> patient_filter_from_query(const RouteParams& params) {
  db::PatientFilter filter;
  filter.include_disabled = false;
  if (auto q = params.query_param("q")) {
    if (characters(*q) > kMaxQueryCharacters) {
      return engine::invalid("q", "q must be at most " + std::to_string(kMaxQueryCharacters) +
                                      " characters (got " + std::to_string(characters(*q)) + ")");
    }
    filter.text = std::string(*q);
  }
  if (auto include = params.query_param("include_disabled")) {
    if (*include != "true" && *include != "false") {
      return engine::invalid("include_disabled", "include_disabled must be true or false (got '" +
                                                     excerpt(*include) + "')");
    }
    filter.include_disabled = *include == "true";
  }
  return filter;
}

}  // namespace bead::server
