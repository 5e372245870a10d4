// Bounded, damped Levenberg-Marquardt driver; see dsrsic/detail/lm_driver.hpp.
#include "dsrsic/detail/lm_driver.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "dsrsic/detail/bounded_step.hpp"
#include "dsrsic/detail/interrupt.hpp"

namespace dsrsic::detail {

LmResult lm_maximise(LmProblem& problem, const Eigen::VectorXd& x0, const Eigen::VectorXd& lo,
                     const Eigen::VectorXd& hi, const LmSettings& settings) {
  constexpr int kMaxTries = 12;
  // J is a sum of ~M K' terms: relative changes below this are rounding, not progress (accepted).
  constexpr double kRoundoff = 1e-12;
  constexpr double kMu0 = 1e-3, kMuMin = 1e-12, kMuUndamped = 1e-2;
  const int n = static_cast<int>(x0.size());
  LmResult res;
  res.x = x0;
  for (int i = 0; i < n; ++i) res.x(i) = std::min(std::max(res.x(i), lo(i)), hi(i));
  double cost = 0.0;
  if (!problem.evaluate(res.x, cost)) return res;  // NotRefined
  problem.accept();
  double mu = kMu0;
  const double tol = settings.step_tol;
  res.status = RefineStatus::MaxIterationsReached;
  Eigen::VectorXd grad, weight;
  Eigen::MatrixXd nmat;
  std::vector<int> free_idx;
  free_idx.reserve(n);
  for (int it = 0; it < settings.max_iterations; ++it) {
    poll_interrupt();
    res.iterations = it + 1;
    if (!(cost > 0.0)) {  // nothing to refine (e.g. an all-zero residual)
      res.status = RefineStatus::Converged;
      break;
    }
    problem.linearize(grad, nmat, weight);
    // Free set: inside the box or pushed inwards, not fixed, and observable.
    free_idx.clear();
    for (int i = 0; i < n; ++i) {
      const bool at_lo = res.x(i) <= lo(i) && grad(i) <= 0;
      const bool at_hi = res.x(i) >= hi(i) && grad(i) >= 0;
      const bool fixed = lo(i) == hi(i);
      const bool observable = settings.gauss_newton ? nmat(i, i) > 0.0 : nmat(i, i) != 0.0;
      if (!at_lo && !at_hi && !fixed && observable) free_idx.push_back(i);
    }
    const int nf = static_cast<int>(free_idx.size());
    if (nf == 0) {
      res.status = RefineStatus::Converged;
      break;
    }
    Eigen::MatrixXd ns(nf, nf);
    Eigen::VectorXd gs(nf), scale(nf), xf(nf), lof(nf), hif(nf), width(nf);
    for (int a = 0; a < nf; ++a) scale(a) = 1.0 / std::sqrt(std::abs(nmat(free_idx[a], free_idx[a])));
    for (int a = 0; a < nf; ++a) {
      const int i = free_idx[a];
      xf(a) = res.x(i);
      lof(a) = lo(i);
      hif(a) = hi(i);
      gs(a) = grad(i) * scale(a);
      // curvature width of coordinate i: |delta_i| / width is the step in units of the cost's curvature
      width(a) = scale(a) * std::sqrt(weight(i));
      for (int b = 0; b < nf; ++b) ns(a, b) = nmat(i, free_idx[b]) * scale(a) * scale(b);
    }
    bool accepted = false, damped = false;
    double step_scaled = 0.0;
    for (int tries = 0; tries < kMaxTries && !accepted; ++tries) {
      // Damped Newton step of the free coordinates, pinned at the box (dsrsic/detail/bounded_step.hpp).
      Eigen::VectorXd delta_s;
      if (!bounded_damped_step(ns, gs, mu, xf, lof, hif, scale, delta_s)) {
        mu *= 10.0;
        continue;
      }
      Eigen::VectorXd trial = res.x;
      double step = 0.0;
      for (int a = 0; a < nf; ++a) {
        const int i = free_idx[a];
        trial(i) = std::min(std::max(res.x(i) + delta_s(a) * scale(a), lo(i)), hi(i));
        if (settings.strict) {  // the bounded step pins by delta_s = (bound - x) / scale: land on the bound
          if (delta_s(a) == (lo(i) - res.x(i)) / scale(a)) trial(i) = lo(i);
          if (delta_s(a) == (hi(i) - res.x(i)) / scale(a)) trial(i) = hi(i);
        }
        step = std::max(step, std::abs(trial(i) - res.x(i)) / width(a));
      }
      if (settings.unevaluated_final_step && step < tol && mu <= kMuUndamped) {
        // the (nearly undamped) Newton step is already below the tolerance: take it without evaluating the
        // derivatives there (the error left is of the order of its square)
        problem.accept_unevaluated(trial);
        res.x = std::move(trial);
        step_scaled = step;
        accepted = true;
        break;
      }
      double cost_trial = 0.0;
      if (!problem.evaluate(trial, cost_trial) || cost_trial < cost * (1.0 - kRoundoff)) {
        mu *= 10.0;  // undefined, or worse beyond rounding: damp more
        continue;
      }
      problem.accept();
      res.x = std::move(trial);
      cost = cost_trial;
      step_scaled = step;
      accepted = true;
      damped = mu > kMuUndamped;
      mu = std::max(mu / 10.0, kMuMin);
    }
    if (!accepted || (step_scaled < tol && !(settings.strict && damped))) {
      res.status = RefineStatus::Converged;
      break;
    }
  }
  return res;
}

}  // namespace dsrsic::detail
