#pragma once
// Errors as values at the edges of the library (readers, user commands).
#include <string>
#include <utility>
#include <variant>

namespace dualblock {

enum class ErrorKind {
  input,     // the user's file or command is wrong (CLI exit code 3)
  usage,     // a command is used wrongly (CLI exit code 2)
  internal,  // a broken invariant or an unexpected library failure (CLI exit code 4)
};

struct Error {
  ErrorKind kind = ErrorKind::input;
  std::string message;  // names the file, line or entity and what is wrong
};

inline Error input_error(std::string message) { return {ErrorKind::input, std::move(message)}; }
inline Error internal_error(std::string message) { return {ErrorKind::internal, std::move(message)}; }

// A value or an Error; a minimal std::expected (C++23) for C++20.
template <class T>
class Expected {
 public:
  Expected(T value) : data_(std::move(value)) {}
  Expected(Error error) : data_(std::move(error)) {}

  bool ok() const { return data_.index() == 0; }
  explicit operator bool() const { return ok(); }

  T& value() & { return std::get<0>(data_); }
  const T& value() const& { return std::get<0>(data_); }
  T&& value() && { return std::get<0>(std::move(data_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

  const Error& error() const { return std::get<1>(data_); }

 private:
  std::variant<T, Error> data_;
};

struct Ok {};
using Status = Expected<Ok>;

}  // namespace dualblock
