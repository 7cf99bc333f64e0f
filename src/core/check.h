// Two kinds of failure (see style.md): a caller's error throws ironkit::Error with a message
// that names the field, its value and the bound; "nothing found" is a normal result value.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace ironkit {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Error about an input file: message is "FILE: problem".
class FileError : public Error {
 public:
  FileError(const std::string& file, const std::string& problem)
      : Error(file + ": " + problem) {}
};

namespace internal {
template <typename... Args>
std::string Concat(const Args&... args) {
  std::ostringstream os;
  (os << ... << args);
  return os.str();
}
}  // namespace internal

}  // namespace ironkit

// IRONKIT_CHECK(cond, "field=", value, " must be > 0"): throws ironkit::Error when !cond.
#define IRONKIT_CHECK(cond, ...)                                   \
  do {                                                             \
    if (!(cond)) throw ::ironkit::Error(::ironkit::internal::Concat(__VA_ARGS__)); \
  } while (0)

// For Options::Check(): IRONKIT_CHECK_OPTION(radius > 0, "NormalOptions.radius", radius, "> 0")
#define IRONKIT_CHECK_OPTION(cond, field, value, bound)                                  \
  IRONKIT_CHECK(cond, field, " = ", value, " is invalid: must be ", bound)
