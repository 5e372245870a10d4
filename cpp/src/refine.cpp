// Local refinement (paper Sec. 3.2 "Refinement", Algorithm 1 line 8), docs/algorithm.md section 4.
// Maximises the exact single-target cost with the amplitude concentrated out,
//   J(u) = |c(u)|^2 / (M K'),  c(u) = sum_{m,j} R[m, j] exp(+i psi_m(t_j; u)),
// over the search box by the bounded Levenberg-Marquardt driver (dsrsic/detail/lm_driver.hpp) on N = -Hessian.
// The phase is linear in u = (s0, omega_e, v_r, a_r) with basis g = k0 (m d, m d t, t, t^2/2), so
//   dc/du_p = i sum g_p z,   d2c/du_p du_q = - sum g_p g_q z,   z = R exp(i psi),
// and everything follows from the 12 moments mu(i, l) = sum m^i t^l z (i <= 2, l <= 4 - i), one data pass.
#include <cmath>

#include "dsrsic/detail/atom_kernel.hpp"
#include "dsrsic/detail/lm_driver.hpp"
#include "dsrsic/detail/stages.hpp"

namespace dsrsic::detail {

CostDerivatives cost_derivatives(const Plan& plan, const CMatrix& r, const Params& u) {
  const int M = plan.n_sensors, Kw = plan.n_work;
  std::complex<double> mu[3][5];
  atom_moments(plan, r, u, mu);
  const double k0 = plan.k0, d = plan.ula.spacing, norm = static_cast<double>(M) * Kw;
  const std::complex<double> I(0.0, 1.0);
  CostDerivatives out;
  out.c = mu[0][0];
  out.cost = std::norm(out.c) / norm;
  std::complex<double> dc[4];
  for (int p = 0; p < 4; ++p) {
    const PhaseBasis& b = kPhaseBasis[p];
    dc[p] = I * (k0 * std::pow(d, b.dexp) * b.f) * mu[b.i][b.l];
  }
  for (int p = 0; p < 4; ++p) {
    out.grad(p) = 2.0 * std::real(std::conj(out.c) * dc[p]) / norm;
    for (int q = 0; q < 4; ++q) {
      const PhaseBasis &bp = kPhaseBasis[p], &bq = kPhaseBasis[q];
      const std::complex<double> d2c = -(k0 * k0 * std::pow(d, bp.dexp + bq.dexp) * bp.f * bq.f) *
                                       mu[bp.i + bq.i][bp.l + bq.l];
      out.hess(p, q) = 2.0 * std::real(std::conj(dc[p]) * dc[q] + std::conj(out.c) * d2c) / norm;
    }
  }
  return out;
}

namespace {

// The single-target cost J(u) for the LM driver: every evaluation gives the exact gradient and Hessian too
// (one data pass), so the normal matrix is N = -Hessian and the width weight of every coordinate is J.
class SingleTargetCost final : public LmProblem {
 public:
  SingleTargetCost(const Plan& plan, const CMatrix& r) : plan_(plan), r_(r) {}

  bool evaluate(const Eigen::VectorXd& x, double& cost) override {
    trial_ = cost_derivatives(plan_, r_, to_params(x));
    cost = trial_.cost;
    return true;
  }
  void accept() override { current_ = trial_; }
  void linearize(Eigen::VectorXd& grad, Eigen::MatrixXd& normal, Eigen::VectorXd& weight) override {
    grad = current_.grad;
    normal = -current_.hess;
    weight = Eigen::VectorXd::Constant(4, current_.cost);
  }
  // c is recomputed at the final point so that the LS amplitude and the cancellation stay exact (Eqs. 30, 31)
  void accept_unevaluated(const Eigen::VectorXd& x) override {
    current_.c = correlate(plan_, r_, to_params(x));
    current_.cost = std::norm(current_.c) / (static_cast<double>(plan_.n_sensors) * plan_.n_work);
  }
  const CostDerivatives& current() const { return current_; }

  static Params to_params(const Eigen::VectorXd& x) { return {x(0), x(1), x(2), x(3)}; }

 private:
  const Plan& plan_;
  const CMatrix& r_;
  CostDerivatives current_, trial_;
};

}  // namespace

Refinement refine(const Plan& plan, const CMatrix& r, const Params& u0, double step_tol) {
  LmSettings settings;
  settings.max_iterations = plan.options.max_refine_iterations;
  settings.step_tol = step_tol > 0 ? step_tol : plan.options.refine_step_tol;
  settings.gauss_newton = false;  // exact Hessian: indefinite away from the peak
  settings.unevaluated_final_step = true;
  const Eigen::Map<const Eigen::Vector4d> x0(u0.data()), lo(plan.lower.data()), hi(plan.upper.data());
  SingleTargetCost problem(plan, r);
  const LmResult lm = lm_maximise(problem, x0, lo, hi, settings);
  Refinement res;
  res.u = SingleTargetCost::to_params(lm.x);
  res.c = problem.current().c;
  res.cost = problem.current().cost;
  res.status = lm.status;
  res.iterations = lm.iterations;
  return res;
}

}  // namespace dsrsic::detail
