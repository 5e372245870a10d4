// Shared fixtures of the GoogleTest suite: the exception-message check and the small scenario.
#pragma once

#include <cstring>
#include <stdexcept>

#include <gtest/gtest.h>

#include "dsrsic/geometry.hpp"
#include "dsrsic/grid.hpp"

// Expects `stmt` to throw std::invalid_argument whose what() contains `needle`.
#define EXPECT_INVALID(stmt, needle)                                                               \
  do {                                                                                             \
    try {                                                                                          \
      static_cast<void>(stmt); /* an expression, never a declaration */                            \
      ADD_FAILURE() << "no exception from: " #stmt;                                                \
    } catch (const std::invalid_argument& e) {                                                     \
      EXPECT_NE(std::strstr(e.what(), needle), nullptr)                                            \
          << "what() = \"" << e.what() << "\" does not name \"" << needle << "\"";                 \
    } catch (const std::exception& e) {                                                            \
      ADD_FAILURE() << "wrong exception type from " #stmt ": " << e.what();                        \
    }                                                                                              \
  } while (0)

namespace dsrsic_test {

// The small scenario: M = 8, d = 0.1 m, lambda = 0.2 m, fs = 1 MHz, K = 1000 (T = 1 ms), and a small
// 9 x 3 x 9 x 3 grid around it.
inline const dsrsic::Ula kSmallUla(8, 0.1, 0.2);
inline const dsrsic::Sampling kSmallSampling(1.0e6, 1000);
inline dsrsic::SearchGrid small_grid() {
  using dsrsic::Grid;
  return dsrsic::SearchGrid(Grid(-20.0, 20.0, 9), Grid(-0.5, 0.5, 3), Grid(-2000.0, 2000.0, 9),
                            Grid(-100.0, 100.0, 3));
}

}  // namespace dsrsic_test
