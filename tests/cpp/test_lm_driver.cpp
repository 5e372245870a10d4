// The bounded damped Levenberg-Marquardt driver (dsrsic/detail/lm_driver.hpp) on concave quadratics
// J(x) = c - (x - x*)^T A (x - x*) / 2, whose maximiser over a box is known in closed form: convergence,
// pinning at the box, frozen coordinates, rejected (undefined) trials, the unevaluated final step, the
// iteration limit and the status. The refinements built on it are tested in test_refine.cpp and
// test_joint_refine.cpp.
#include <gtest/gtest.h>

#include <vector>

#include <Eigen/Dense>

#include "dsrsic/detail/lm_driver.hpp"

namespace {

using dsrsic::RefineStatus;
using dsrsic::detail::LmProblem;
using dsrsic::detail::LmResult;
using dsrsic::detail::LmSettings;
using dsrsic::detail::lm_maximise;
using Eigen::MatrixXd;
using Eigen::VectorXd;

class Quadratic final : public LmProblem {
 public:
  Quadratic(MatrixXd a, VectorXd x_star, double c = 10.0) : a_(std::move(a)), xs_(std::move(x_star)), c_(c) {}

  double value(const VectorXd& x) const { return c_ - 0.5 * (x - xs_).dot(a_ * (x - xs_)); }
  bool evaluate(const VectorXd& x, double& cost) override {
    ++evaluations;
    if (undefined_above && x(0) > *undefined_above) return false;
    trial_ = x;
    cost = value(x);
    return true;
  }
  void accept() override {
    current_ = trial_;
    accepted_costs.push_back(value(current_));
  }
  void linearize(VectorXd& grad, MatrixXd& normal, VectorXd& weight) override {
    grad = -a_ * (current_ - xs_);
    normal = a_;
    weight = VectorXd::Ones(a_.rows());
  }
  void accept_unevaluated(const VectorXd& x) override {
    ++unevaluated;
    current_ = x;
  }

  int evaluations = 0, unevaluated = 0;
  std::vector<double> accepted_costs;
  const double* undefined_above = nullptr;

 private:
  MatrixXd a_;
  VectorXd xs_, current_, trial_;
  double c_;
};

MatrixXd coupled3() {  // SPD with strong coupling (condition ~ 40)
  MatrixXd a(3, 3);
  a << 4.0, 1.8, 0.5, 1.8, 2.0, 0.3, 0.5, 0.3, 1.0;
  return a;
}

LmSettings settings(int max_iterations = 30, double tol = 1e-10) {
  LmSettings s;
  s.max_iterations = max_iterations;
  s.step_tol = tol;
  return s;
}

TEST(LmDriver, ConvergesToInteriorMaximum) {
  const VectorXd xs = (VectorXd(3) << 0.3, -0.2, 0.7).finished();
  Quadratic q(coupled3(), xs);
  const VectorXd lo = VectorXd::Constant(3, -1.0), hi = VectorXd::Constant(3, 1.0);
  const LmResult r = lm_maximise(q, VectorXd::Constant(3, -0.9), lo, hi, settings());
  EXPECT_EQ(r.status, RefineStatus::Converged);
  EXPECT_LE(r.iterations, 10);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(r.x(i), xs(i), 1e-9);
  // every accepted step increases J (up to the 1e-12 rounding allowance)
  for (std::size_t k = 1; k < q.accepted_costs.size(); ++k)
    EXPECT_GE(q.accepted_costs[k], q.accepted_costs[k - 1] * (1.0 - 1e-12));
}

TEST(LmDriver, PinsAtTheBoxAndSolvesTheRestGivenThePin) {
  // x*_0 = 2 lies above hi_0 = 1: the constrained maximiser has x_0 = 1 and the other two at
  //   x_F = x*_F - A_FF^{-1} A_F0 (1 - x*_0)   (KKT, gradient of x_0 pointing outwards)
  const MatrixXd a = coupled3();
  const VectorXd xs = (VectorXd(3) << 2.0, -0.2, 0.1).finished();
  Quadratic q(a, xs);
  const VectorXd lo = VectorXd::Constant(3, -1.0), hi = VectorXd::Constant(3, 1.0);
  const LmResult r = lm_maximise(q, VectorXd::Zero(3), lo, hi, settings());
  EXPECT_EQ(r.status, RefineStatus::Converged);
  EXPECT_EQ(r.x(0), 1.0);
  const VectorXd want = xs.tail(2) - a.block(1, 1, 2, 2).ldlt().solve(a.block(1, 0, 2, 1)) * (1.0 - xs(0));
  EXPECT_NEAR(r.x(1), want(0), 1e-9);
  EXPECT_NEAR(r.x(2), want(1), 1e-9);
  for (int i = 0; i < 3; ++i) {
    EXPECT_GE(r.x(i), lo(i));
    EXPECT_LE(r.x(i), hi(i));
  }
}

TEST(LmDriver, ClampsTheStartAndKeepsFixedCoordinates) {
  const VectorXd xs = (VectorXd(3) << 0.3, -0.2, 0.7).finished();
  Quadratic q(coupled3(), xs);
  VectorXd lo = VectorXd::Constant(3, -1.0), hi = VectorXd::Constant(3, 1.0);
  lo(2) = hi(2) = 0.25;  // fixed coordinate (a one-point grid)
  const LmResult r = lm_maximise(q, VectorXd::Constant(3, 5.0), lo, hi, settings());
  EXPECT_EQ(r.status, RefineStatus::Converged);
  EXPECT_EQ(r.x(2), 0.25);
  const MatrixXd a = coupled3();
  const VectorXd want = xs.head(2) - a.block(0, 0, 2, 2).ldlt().solve(a.block(0, 2, 2, 1)) * (0.25 - xs(2));
  EXPECT_NEAR(r.x(0), want(0), 1e-9);
  EXPECT_NEAR(r.x(1), want(1), 1e-9);
}

TEST(LmDriver, GaussNewtonFreezesNonPositiveCurvature) {
  // N_11 = 0 (x_1 unobservable) and N_22 < 0 (rounding of a Gauss-Newton matrix): with gauss_newton both
  // stay at their start, x_0 converges on its own.
  MatrixXd a = MatrixXd::Zero(3, 3);
  a(0, 0) = 2.0;
  a(2, 2) = -1e-18;
  Quadratic q(a, (VectorXd(3) << 0.4, 0.0, 0.0).finished());
  LmSettings s = settings();
  s.gauss_newton = true;
  const VectorXd x0 = (VectorXd(3) << -0.5, 0.3, -0.1).finished();
  const LmResult r = lm_maximise(q, x0, VectorXd::Constant(3, -1.0), VectorXd::Constant(3, 1.0), s);
  EXPECT_EQ(r.status, RefineStatus::Converged);
  EXPECT_NEAR(r.x(0), 0.4, 1e-9);
  EXPECT_EQ(r.x(1), 0.3);
  EXPECT_EQ(r.x(2), -0.1);
}

TEST(LmDriver, UndefinedTrialsAreRejected) {
  // J undefined for x_0 > 0.5 (like a singular Gram matrix): the maximiser x*_0 = 1 is never reached, no
  // undefined point is accepted, and the iteration still ends (Converged: no try improves J).
  const double limit = 0.5;
  Quadratic q(coupled3(), (VectorXd(3) << 1.0, 0.0, 0.0).finished());
  q.undefined_above = &limit;
  const LmResult r = lm_maximise(q, VectorXd::Constant(3, -0.5), VectorXd::Constant(3, -2.0),
                                 VectorXd::Constant(3, 2.0), settings(30, 1e-12));
  EXPECT_NE(r.status, RefineStatus::NotRefined);
  EXPECT_LE(r.x(0), limit);
  EXPECT_GT(r.x(0), 0.4);  // it got close to the edge of the defined region
}

TEST(LmDriver, UndefinedStartIsNotRefined) {
  const double limit = 0.0;
  Quadratic q(coupled3(), VectorXd::Zero(3));
  q.undefined_above = &limit;
  const VectorXd x0 = VectorXd::Constant(3, 0.5);
  const LmResult r = lm_maximise(q, x0, VectorXd::Constant(3, -1.0), VectorXd::Constant(3, 1.0), settings());
  EXPECT_EQ(r.status, RefineStatus::NotRefined);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_EQ(r.x, x0);
}

TEST(LmDriver, IterationLimit) {
  Quadratic q(coupled3(), (VectorXd(3) << 0.3, -0.2, 0.7).finished());
  const LmResult r = lm_maximise(q, VectorXd::Constant(3, -0.9), VectorXd::Constant(3, -1.0),
                                 VectorXd::Constant(3, 1.0), settings(1));
  EXPECT_EQ(r.status, RefineStatus::MaxIterationsReached);
  EXPECT_EQ(r.iterations, 1);
  EXPECT_EQ(q.accepted_costs.size(), 2u);  // the start and one step
}

TEST(LmDriver, UnevaluatedFinalStep) {
  // On a quadratic the first (nearly undamped) Newton step lands within ~mu of x*; the next proposed step is
  // below the tolerance and, with unevaluated_final_step, taken without an evaluation.
  const VectorXd xs = (VectorXd(3) << 0.3, -0.2, 0.7).finished();
  const VectorXd lo = VectorXd::Constant(3, -1.0), hi = VectorXd::Constant(3, 1.0), x0 = VectorXd::Constant(3, -0.9);
  LmSettings s = settings(30, 1e-2);
  Quadratic evaluated(coupled3(), xs);
  const LmResult r0 = lm_maximise(evaluated, x0, lo, hi, s);
  s.unevaluated_final_step = true;
  Quadratic shortcut(coupled3(), xs);
  const LmResult r1 = lm_maximise(shortcut, x0, lo, hi, s);
  EXPECT_EQ(r0.status, RefineStatus::Converged);
  EXPECT_EQ(r1.status, RefineStatus::Converged);
  EXPECT_EQ(evaluated.unevaluated, 0);
  EXPECT_EQ(shortcut.unevaluated, 1);
  EXPECT_EQ(shortcut.evaluations, evaluated.evaluations - 1);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(r1.x(i), xs(i), 1e-6);
}

}  // namespace
