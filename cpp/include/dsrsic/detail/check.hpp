// DSRSIC_CHECK: validate an argument and throw std::invalid_argument (Python: ValueError) with an actionable
// message that names the argument, the expected shape/range and the value received, followed by the
// location of the check as "[<file base name>:<line>]" (house style: the macro adds file/line).
//
// Only the base name of __FILE__ is kept, cut at compile time: __FILE__ is the path the compiler was given,
// an absolute path of the build machine (e.g. /tmp/build-xyz/cpp/src/options.cpp) that would leak into
// every message of an installed wheel and mean nothing to its user; the base name and line still find the
// check in the source tree.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace dsrsic::detail {

/// The file name after the last '/' or '\' of `path` (a pointer into `path`; constexpr for literals).
constexpr const char* base_name(const char* path) {
  const char* base = path;
  for (const char* p = path; *p != '\0'; ++p)
    if (*p == '/' || *p == '\\') base = p + 1;
  return base;
}

/// Throws std::invalid_argument whose what() is the streamed concatenation of `parts` followed by
/// " [<file>:<line>]"; `file` is used as given (DSRSIC_CHECK passes a base name).
template <class... Parts>
[[noreturn]] void throw_invalid(const char* file, int line, const Parts&... parts) {
  std::ostringstream os;
  (os << ... << parts);
  os << " [" << file << ":" << line << "]";
  throw std::invalid_argument(os.str());
}

}  // namespace dsrsic::detail

// Throws std::invalid_argument (Python: ValueError) built from the message parts when `cond` is false.
#define DSRSIC_CHECK(cond, ...)                                                                      \
  do {                                                                                               \
    if (!(cond)) {                                                                                   \
      constexpr const char* dsrsic_check_file_ = ::dsrsic::detail::base_name(__FILE__);              \
      ::dsrsic::detail::throw_invalid(dsrsic_check_file_, __LINE__, __VA_ARGS__);                    \
    }                                                                                                \
  } while (0)
