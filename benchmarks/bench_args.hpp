// Command-line integers of the C++ benchmarks: the whole argument must be a decimal integer in [lo, hi]
// (std::atoi would read "abc" as 0 and "12x" as 12).
#pragma once

#include <cerrno>
#include <cstdio>
#include <cstdlib>

namespace bench {

/// Parses `text` (the value of `flag`) into `out`; on failure prints "<program>: <flag> must be an integer in
/// [lo, hi], got '<text>'" and returns false.
inline bool parse_int(const char* program, const char* flag, const char* text, long lo, long hi, int& out) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || errno == ERANGE || v < lo || v > hi) {
    std::fprintf(stderr, "%s: %s must be an integer in [%ld, %ld], got '%s'\n", program, flag, lo, hi, text);
    return false;
  }
  out = static_cast<int>(v);
  return true;
}

}  // namespace bench
