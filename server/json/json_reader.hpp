#pragma once

#include <Eigen/Core>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/core/result.hpp"

namespace bead::server {

// Strict reading of one JSON object: every field is checked for presence, type and range, and
// the first problem becomes an Error naming the field by its path ("plan.exercises[0].duration_s").
// Usage: read the fields, then check error().
class JsonReader {
 public:
  JsonReader(const nlohmann::json& object, std::string path);

  // Fails on any field of the object not in `known`.
  void only(std::initializer_list<std::string_view> known);
  void only(const std::vector<std::string_view>& known);

  bool has(std::string_view name) const;
  double number(std::string_view name, std::optional<double> fallback, double min, double max);
  // Any finite number; ranges are the reader's caller's to check.
  double finite_number(std::string_view name, std::optional<double> fallback);
  long long integer(std::string_view name, std::optional<long long> fallback, long long min,
                    long long max);
  bool boolean(std::string_view name, std::optional<bool> fallback);
  std::string string(std::string_view name, std::optional<std::string> fallback,
                     std::size_t max_length, bool trim_and_require_nonempty = false);
  std::string one_of(std::string_view name, std::optional<std::string> fallback,
                     std::initializer_list<std::string_view> choices);
  std::string one_of(std::string_view name, std::optional<std::string> fallback,
                     const std::vector<std::string_view>& choices);
  // A calendar date "YYYY-MM-DD" from 1900-01-01 to tomorrow (UTC: today somewhere), as given.
  std::string date(std::string_view name, std::optional<std::string> fallback);
  Eigen::Vector3d point(std::string_view name, std::optional<Eigen::Vector3d> fallback);
  // The array at `name` (absent: fallback empty array when allowed), checking its size.
  const nlohmann::json& array(std::string_view name, std::size_t min_size, std::size_t max_size);

  std::string field(std::string_view name) const;
  void fail(std::string field, engine::ErrorCode code, std::string message);
  // Takes an error found by a reader of a nested object (the first error is kept).
  void adopt(const engine::Error& error);
  const nlohmann::json& object() const { return object_; }
  const std::optional<engine::Error>& error() const { return error_; }
  bool ok() const { return !error_; }

 private:
  const nlohmann::json* find(std::string_view name, bool required);

  const nlohmann::json& object_;
  std::string path_;
  std::optional<engine::Error> error_;
};

// The path of element i of the list at `list`: "plan.exercises[2]".
inline std::string index_field(const std::string& list, std::size_t i) {
  return list + "[" + std::to_string(i) + "]";
}

// Reads an [x, y, z] array of finite numbers.
std::optional<Eigen::Vector3d> point_from_json(const nlohmann::json& value);
nlohmann::json point_to_json(const Eigen::Vector3d& p);

}  // namespace bead::server
