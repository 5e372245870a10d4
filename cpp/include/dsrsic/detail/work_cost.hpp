// Up-front refusal of absurd work sizes (issue 12): a cost model of one estimate() call and its limit.
//
// Unit: one complex multiply-add of an atom sample with the working data; one "data pass" is U = M K'
// of them (M sensors, K' = K / D working samples). Per SIC iteration (docs/algorithm.md section 4):
//   search   Direct4D: N_theta N_omega N_v N_a U (the exhaustive correlation, Sec. 3.3);
//            decomposed: U (N_b N_a' + N_theta N_omega') + N_b N_a' N_v (Step 1 on the N_b beams and the
//            N_a' kept a_r points, the map, Step 2 on the N_omega' kept omega_e points);
//   refine   kLmPassesPerIteration U per Levenberg-Marquardt iteration, at most max_refine_iterations;
//   cancel   U.
// Fixed count n: n (search + refine + cancel), plus backfit_cycles n refinements (n > 1), plus the joint
// refinement: On, one cluster of n targets, max_joint_iterations (4 n)^2 U (the Gauss-Newton normal matrix
// of the 4 n nonlinear parameters); Auto, clusters of about two, max_joint_iterations n 8^2 U.
// Automatic count (cap = min(max_targets, the identifiable count)): cap SIC iterations, and before the
// p-th detection (p >= 2) the refit of p targets (backfit and joint as above with n = p).
// The model is a worst case (every refinement runs to its iteration limit); the limit kMaxWorkOps is
// about 2e12 multiply-adds, i.e. tens of minutes on one core at ~1e9 per second: anything larger is
// refused with the estimated cost, before any work is done.
#pragma once

#include <optional>

#include "dsrsic/geometry.hpp"
#include "dsrsic/grid.hpp"
#include "dsrsic/options.hpp"

namespace dsrsic::detail {

struct Plan;

/// Largest estimated cost of one call [complex multiply-adds] (see above).
inline constexpr double kMaxWorkOps = 2e12;

/// Data passes (U each) of one Levenberg-Marquardt iteration: the cost, its gradient and normal matrix
/// (derivatives in the four parameters), and the trial evaluations of the damping loop.
inline constexpr double kLmPassesPerIteration = 8.0;

/// Worst-case cost [multiply-adds] of estimate() with n_targets (nullopt: the automatic count).
double estimate_cost(const Plan& plan, std::optional<int> n_targets);

/// Throws std::invalid_argument naming n_targets unless 0 <= n <= M K' / 3: a model with more real
/// unknowns (6 per target: theta0, omega_e, v_r, a_r and the complex amplitude) than the 2 M K' real data
/// of the working data is unidentifiable.
void check_identifiable(const Plan& plan, int n_targets);

/// Throws std::invalid_argument with the estimated cost and the option(s) that set it when
/// estimate_cost(plan, n_targets) exceeds kMaxWorkOps.
void check_estimate_work(const Plan& plan, std::optional<int> n_targets);

/// Before the plan is built: throws std::invalid_argument when the Direct4D search of one target on
/// `grid` (N_theta N_omega N_v N_a M K', K' from the decimation of `options`, or K / D_auto) exceeds
/// kMaxWorkOps, e.g. a 10^12-point grid. `decimation` is the resolved block-sum factor D >= 1.
void check_search_work(const Ula& ula, const Sampling& sampling, const SearchGrid& grid, const Options& options,
                       int decimation);

}  // namespace dsrsic::detail
