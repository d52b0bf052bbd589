#include "server/json/json_reader.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "server/json/value_excerpt.hpp"

namespace bead::server {
namespace {

const nlohmann::json kEmptyArray = nlohmann::json::array();

std::string format_number(double v) {
  nlohmann::json j = v;
  return j.dump();
}

}  // namespace

JsonReader::JsonReader(const nlohmann::json& object, std::string path)
    : object_(object), path_(std::move(path)) {
  if (!object_.is_object()) fail(path_, engine::ErrorCode::invalid_field, "must be a JSON object");
}

std::string JsonReader::field(std::string_view name) const {
  if (path_.empty()) return std::string(name);
  return path_ + "." + std::string(name);
}

void JsonReader::fail(std::string field_path, engine::ErrorCode code, std::string message) {
  if (error_) return;
  const std::string subject = field_path.empty() ? "the body" : field_path;
  error_ = engine::Error{std::move(code), subject + " " + message, std::move(field_path)};
}

void JsonReader::adopt(const engine::Error& error) {
  if (!error_) error_ = error;
}

void JsonReader::only(std::initializer_list<std::string_view> known) {
  only(std::vector<std::string_view>(known));
}

void JsonReader::only(const std::vector<std::string_view>& known) {
  if (!object_.is_object()) return;
  for (const auto& [key, value] : object_.items()) {
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      std::string list;
      for (std::string_view k : known) list += (list.empty() ? "" : ", ") + std::string(k);
      // A key can be as long as the body: the error names it by an excerpt.
      fail(field(excerpt(key)), engine::ErrorCode::unknown_field,
           "is not a known field (known: " + list + ")");
      return;
    }
  }
}

bool JsonReader::has(std::string_view name) const {
  return object_.is_object() && object_.contains(name) && !object_.at(std::string(name)).is_null();
}

const nlohmann::json* JsonReader::find(std::string_view name, bool required) {
  if (error_ || !object_.is_object()) return nullptr;
  auto it = object_.find(name);
  if (it == object_.end() || it->is_null()) {
    if (required) fail(field(name), engine::ErrorCode::missing_field, "is required");
    return nullptr;
  }
  return &*it;
}

double JsonReader::number(std::string_view name, std::optional<double> fallback, double min,
                          double max) {
  const nlohmann::json* v = find(name, !fallback);
  if (!v) return fallback.value_or(0.0);
  if (!v->is_number()) {
    fail(field(name), engine::ErrorCode::invalid_field, "must be a number");
    return fallback.value_or(0.0);
  }
  const double d = v->get<double>();
  if (!std::isfinite(d) || d < min || d > max) {
    fail(field(name), engine::ErrorCode::invalid_field,
         "must be between " + format_number(min) + " and " + format_number(max) + " (got " +
             value_excerpt(*v) + ")");
    return fallback.value_or(0.0);
  }
  return d;
}

double JsonReader::finite_number(std::string_view name, std::optional<double> fallback) {
  const nlohmann::json* v = find(name, !fallback);
  if (!v) return fallback.value_or(0.0);
  const double d = v->is_number() ? v->get<double>() : 0.0;
  if (!v->is_number() || !std::isfinite(d)) {
    fail(field(name), engine::ErrorCode::invalid_field,
         "must be a finite number (got " + value_excerpt(*v) + ")");
    return fallback.value_or(0.0);
  }
  return d;
}

long long JsonReader::integer(std::string_view name, std::optional<long long> fallback,
                              long long min, long long max) {
  const nlohmann::json* v = find(name, !fallback);
  if (!v) return fallback.value_or(0);
  if (!v->is_number_integer()) {
    fail(field(name), engine::ErrorCode::invalid_field, "must be an integer");
    return fallback.value_or(0);
  }
  if (v->is_number_unsigned() &&
      v->get<unsigned long long>() > static_cast<unsigned long long>(max)) {
    fail(field(name), engine::ErrorCode::invalid_field,
         "must be between " + std::to_string(min) + " and " + std::to_string(max) + " (got " +
             std::to_string(v->get<unsigned long long>()) + ")");
    return fallback.value_or(0);
  }
  const long long i = v->get<long long>();
  if (i < min || i > max) {
    fail(field(name), engine::ErrorCode::invalid_field,
         "must be between " + std::to_string(min) + " and " + std::to_string(max) + " (got " +
             std::to_string(i) + ")");
    return fallback.value_or(0);
  }
  return i;
}

bool JsonReader::boolean(std::string_view name, std::optional<bool> fallback) {
  const nlohmann::json* v = find(name, !fallback);
  if (!v) return fallback.value_or(false);
  if (!v->is_boolean()) {
    fail(field(name), engine::ErrorCode::invalid_field, "must be true or false");
    return fallback.value_or(false);
  }
  return v->get<bool>();
}

std::string JsonReader::date(std::string_view name, std::optional<std::string> fallback) {
  const std::string text = string(name, fallback, 100);
  if (!ok() || (fallback && text == *fallback && !has(name))) return text;
  const auto digits = [&text](std::size_t from, std::size_t count) {
    return std::all_of(text.begin() + static_cast<std::ptrdiff_t>(from),
                       text.begin() + static_cast<std::ptrdiff_t>(from + count),
                       [](char c) { return c >= '0' && c <= '9'; });
  };
  const bool shaped = text.size() == 10 && text[4] == '-' && text[7] == '-' && digits(0, 4) &&
                      digits(5, 2) && digits(8, 2);
  using namespace std::chrono;
  const auto part = [&](std::size_t from, std::size_t count) {
    return shaped ? std::stoi(text.substr(from, count)) : 0;
  };
  const year_month_day day{year(part(0, 4)), month(static_cast<unsigned>(part(5, 2))),
                           std::chrono::day(static_cast<unsigned>(part(8, 2)))};
  if (!shaped || !day.ok()) {
    fail(field(name), engine::ErrorCode::invalid_field,
         "must be a date as YYYY-MM-DD (e.g. 2026-03-14), got '" + excerpt(text) + "'");
    return {};
  }
  const auto tomorrow = floor<days>(system_clock::now()) + days(1);
  if (sys_days(day) > tomorrow || day.year() < year(1900)) {
    fail(field(name), engine::ErrorCode::invalid_field,
         "must be a date from 1900-01-01 to today (got " + text + ")");
    return {};
  }
  return text;
}

std::string JsonReader::string(std::string_view name, std::optional<std::string> fallback,
                               std::size_t max_length, bool trim_and_require_nonempty) {
  const nlohmann::json* v = find(name, !fallback);
  if (!v) return fallback.value_or("");
  if (!v->is_string()) {
    fail(field(name), engine::ErrorCode::invalid_field, "must be a string");
    return fallback.value_or("");
  }
  std::string s = v->get<std::string>();
  if (trim_and_require_nonempty) {
    const auto first = s.find_first_not_of(" \t\r\n");
    const auto last = s.find_last_not_of(" \t\r\n");
    s = first == std::string::npos ? "" : s.substr(first, last - first + 1);
    if (s.empty()) {
      fail(field(name), engine::ErrorCode::invalid_field, "must not be empty");
      return {};
    }
  }
  // Characters, not bytes: a name in any script gets the same room.
  const auto characters = static_cast<std::size_t>(std::count_if(
      s.begin(), s.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; }));
  if (characters > max_length) {
    fail(field(name), engine::ErrorCode::invalid_field,
         "must be at most " + std::to_string(max_length) + " characters");
    return {};
  }
  return s;
}

std::string JsonReader::one_of(std::string_view name, std::optional<std::string> fallback,
                               std::initializer_list<std::string_view> choices) {
  return one_of(name, std::move(fallback), std::vector<std::string_view>(choices));
}

std::string JsonReader::one_of(std::string_view name, std::optional<std::string> fallback,
                               const std::vector<std::string_view>& choices) {
  const nlohmann::json* v = find(name, !fallback);
  if (!v) return fallback.value_or("");
  std::string list;
  for (std::string_view c : choices) list += (list.empty() ? "\"" : ", \"") + std::string(c) + "\"";
  if (v->is_string()) {
    const std::string s = v->get<std::string>();
    if (std::find(choices.begin(), choices.end(), s) != choices.end()) return s;
  }
  fail(field(name), engine::ErrorCode::invalid_field,
       "must be one of " + list + " (got " + value_excerpt(*v) + ")");
  return fallback.value_or("");
}

Eigen::Vector3d JsonReader::point(std::string_view name, std::optional<Eigen::Vector3d> fallback) {
  const nlohmann::json* v = find(name, !fallback);
  if (!v) return fallback.value_or(Eigen::Vector3d::Zero());
  const auto p = point_from_json(*v);
  if (!p) {
    fail(field(name), engine::ErrorCode::invalid_field,
         "must be an array of three numbers [x, y, z] in metres");
    return fallback.value_or(Eigen::Vector3d::Zero());
  }
  return *p;
}

const nlohmann::json& JsonReader::array(std::string_view name, std::size_t min_size,
                                        std::size_t max_size) {
  const nlohmann::json* v = find(name, min_size > 0);
  if (!v) return kEmptyArray;
  if (!v->is_array()) {
    fail(field(name), engine::ErrorCode::invalid_field, "must be an array");
    return kEmptyArray;
  }
  if (v->size() < min_size || v->size() > max_size) {
    fail(field(name), engine::ErrorCode::invalid_field,
         "must have " + std::to_string(min_size) + " to " + std::to_string(max_size) +
             " entries (got " + std::to_string(v->size()) + ")");
    return kEmptyArray;
  }
  return *v;
}

std::optional<Eigen::Vector3d> point_from_json(const nlohmann::json& value) {
  if (!value.is_array() || value.size() != 3) return std::nullopt;
  Eigen::Vector3d p;
  for (int i = 0; i < 3; ++i) {
    const auto& c = value[static_cast<std::size_t>(i)];
    if (!c.is_number()) return std::nullopt;
    p[i] = c.get<double>();
    if (!std::isfinite(p[i])) return std::nullopt;
  }
  return p;
}

nlohmann::json point_to_json(const Eigen::Vector3d& p) {
  return {p.x(), p.y(), p.z()};
}

}  // namespace bead::server
