// DSRSIC_CHECK: validate an argument and throw std::invalid_argument with an actionable message.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace dsrsic::detail {

template <class... Parts>
[[noreturn]] void throw_invalid(const char* file, int line, const Parts&... parts) {
  std::ostringstream os;
  (os << ... << parts);
  os << " [" << file << ":" << line << "]";
  throw std::invalid_argument(os.str());
}

}  // namespace dsrsic::detail

// Throws std::invalid_argument (Python: ValueError) built from the message parts when `cond` is false.
#define DSRSIC_CHECK(cond, ...)                                                                    \
  do {                                                                                             \
    if (!(cond)) ::dsrsic::detail::throw_invalid(__FILE__, __LINE__, __VA_ARGS__);                 \
  } while (0)
