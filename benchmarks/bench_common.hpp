// Shared pieces of the C++ benchmarks: command-line integers (the whole argument must be a decimal integer in
// [lo, hi]; std::atoi would read "abc" as 0 and "12x" as 12) and the batched timer.
#pragma once

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>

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

/// Mean time [s] of one call of f over a batch of calls (doubling) that lasts >= min_seconds.
inline double time_batch(const std::function<void()>& f, double min_seconds) {
  using Clock = std::chrono::steady_clock;
  int n = 1;
  for (;;) {
    const auto t0 = Clock::now();
    for (int i = 0; i < n; ++i) f();
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    if (s >= min_seconds) return s / n;
    n *= 2;
  }
}

}  // namespace bench
