#pragma once

#include <string>
#include <utility>
#include <variant>

#include "engine/core/error_code.hpp"

namespace bead::engine {

// An error at a boundary: a stable code, a message a user can act on, and the offending field
// (a JSON-pointer-like path such as "plan.exercises[0].duration_s"), empty when none applies.
struct Error {
  ErrorCode code = ErrorCode::internal_error;
  std::string message;
  std::string field;
};

// A value or an Error. Used instead of exceptions wherever input crosses a boundary.
template <class T>
class Result {
 public:
  Result(T value) : state_(std::move(value)) {}      // NOLINT(google-explicit-constructor)
  Result(Error error) : state_(std::move(error)) {}  // NOLINT(google-explicit-constructor)

  bool ok() const { return std::holds_alternative<T>(state_); }
  explicit operator bool() const { return ok(); }
  T& value() { return std::get<T>(state_); }
  const T& value() const { return std::get<T>(state_); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() { return value(); }
  const T& operator*() const { return value(); }
  const Error& error() const { return std::get<Error>(state_); }

 private:
  std::variant<T, Error> state_;
};

// Result of an operation that returns nothing on success.
struct Ok {};
using Status = Result<Ok>;

inline Error invalid(std::string field, std::string message) {
  return Error{engine::ErrorCode::invalid_field, std::move(message), std::move(field)};
}

}  // namespace bead::engine
