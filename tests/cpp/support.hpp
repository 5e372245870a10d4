// Shared fixtures of the GoogleTest suite: the exception-message check and the small scenario.
#pragma once

#include <cstring>
#include <stdexcept>

#include <gtest/gtest.h>

#include "dsrsic/geometry.hpp"
#include "dsrsic/grid.hpp"
#include "dsrsic/result.hpp"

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

// Every field of two results equal, bit for bit (EXPECT_EQ on doubles).
inline void expect_identical(const dsrsic::Result& a, const dsrsic::Result& b) {
  using namespace dsrsic;
  ASSERT_EQ(a.targets.size(), b.targets.size());
  EXPECT_EQ(a.decimation, b.decimation);
  EXPECT_EQ(a.input_energy, b.input_energy);
  EXPECT_EQ(a.residual_energy, b.residual_energy);
  EXPECT_EQ(a.status, b.status);
  // the stage record
  EXPECT_EQ(a.profile, b.profile);
  EXPECT_EQ(a.search_decimation, b.search_decimation);
  EXPECT_EQ(a.searched_grid, b.searched_grid);
  EXPECT_EQ(a.map_updates, b.map_updates);
  EXPECT_EQ(a.backfit_cycles, b.backfit_cycles);
  EXPECT_EQ(a.joint_clusters, b.joint_clusters);
  for (std::size_t p = 0; p < a.targets.size(); ++p) {
    const TargetEstimate &x = a.targets[p], &y = b.targets[p];
    EXPECT_EQ(x.theta0_deg, y.theta0_deg) << "target " << p;
    EXPECT_EQ(x.omega_e, y.omega_e) << "target " << p;
    EXPECT_EQ(x.v_r, y.v_r) << "target " << p;
    EXPECT_EQ(x.a_r, y.a_r) << "target " << p;
    EXPECT_EQ(x.amplitude, y.amplitude) << "target " << p;
    EXPECT_EQ(x.residual_energy, y.residual_energy) << "target " << p;
    EXPECT_EQ(x.peak, y.peak) << "target " << p;
    // the map median of a fixed count is a task beside Step 2 (docs/algorithm.md section 7)
    EXPECT_EQ(x.detection_statistic, y.detection_statistic) << "target " << p;
    EXPECT_EQ(x.crb.theta0_deg, y.crb.theta0_deg) << "target " << p;
    EXPECT_EQ(x.crb.v_r, y.crb.v_r) << "target " << p;
    EXPECT_EQ(x.beam_theta_deg, y.beam_theta_deg) << "target " << p;
    EXPECT_EQ(x.grid_index, y.grid_index) << "target " << p;
    EXPECT_EQ(x.refine_status, y.refine_status) << "target " << p;
    EXPECT_EQ(x.refine_iterations, y.refine_iterations) << "target " << p;
  }
}

}  // namespace dsrsic_test
