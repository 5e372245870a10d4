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

CostDerivatives cost_derivatives(const TimeAxis& axis, const CMatrix& r, const Params& u) {
  const int M = axis.n_sensors, Kw = axis.n_work;
  std::complex<double> mu[3][5];
  atom_moments(axis, r, u, mu);
  const double k0 = axis.k0, d = axis.ula.spacing, norm = static_cast<double>(M) * Kw;
  const double d_pow[3] = {1.0, d, d * d};  // d^dexp (dexp <= 1 per basis function, <= 2 per product)
  const std::complex<double> I(0.0, 1.0);
  CostDerivatives out;
  out.c = mu[0][0];
  out.cost = std::norm(out.c) / norm;
  for (int p = 0; p < 4; ++p) {
    const PhaseBasis& b = kPhaseBasis[p];
    out.dc(p) = I * (k0 * d_pow[b.dexp] * b.f) * mu[b.i][b.l];
  }
  for (int p = 0; p < 4; ++p) {
    out.grad(p) = 2.0 * std::real(std::conj(out.c) * out.dc(p)) / norm;
    for (int q = 0; q < 4; ++q) {
      const PhaseBasis &bp = kPhaseBasis[p], &bq = kPhaseBasis[q];
      const std::complex<double> d2c = -(k0 * k0 * d_pow[bp.dexp + bq.dexp] * bp.f * bq.f) *
                                       mu[bp.i + bq.i][bp.l + bq.l];
      out.d2c(p, q) = d2c;
      out.hess(p, q) = 2.0 * std::real(std::conj(out.dc(p)) * out.dc(q) + std::conj(out.c) * d2c) / norm;
    }
  }
  return out;
}

namespace {

// The single-target cost J(u) for the LM driver: every evaluation gives the exact gradient and Hessian too
// (one data pass), so the normal matrix is N = -Hessian and the width weight of every coordinate is J.
class SingleTargetCost final : public LmProblem {
 public:
  SingleTargetCost(const TimeAxis& axis, const CMatrix& r, bool taylor_final)
      : axis_(axis), r_(r), taylor_final_(taylor_final) {}

  bool evaluate(const Eigen::VectorXd& x, double& cost) override {
    trial_ = cost_derivatives(axis_, r_, to_params(x));
    trial_x_ = x;
    cost = trial_.cost;
    return true;
  }
  void accept() override {
    current_ = trial_;
    current_x_ = trial_x_;
  }
  void linearize(Eigen::VectorXd& grad, Eigen::MatrixXd& normal, Eigen::VectorXd& weight) override {
    grad = current_.grad;
    normal = -current_.hess;
    weight = Eigen::VectorXd::Constant(4, current_.cost);
  }
  // c at the final point, so that the LS amplitude and the cancellation stay exact (Eqs. 30, 31): recomputed
  // by a correlation pass, or (taylor_final) from the derivatives of the last evaluation,
  //   c(x + delta) = c + dc . delta + delta^T d2c delta / 2 + O(|delta|^3),
  // whose error is third order in a step below the stopping tolerance (~1e-9 relative for 1e-3 widths).
  void accept_unevaluated(const Eigen::VectorXd& x) override {
    if (taylor_final_) {
      std::complex<double> c = current_.c;
      for (int p = 0; p < 4; ++p) {
        const double dp = x(p) - current_x_(p);
        c += current_.dc(p) * dp;
        for (int q = 0; q < 4; ++q) c += 0.5 * current_.d2c(p, q) * (dp * (x(q) - current_x_(q)));
      }
      current_.c = c;
    } else {
      current_.c = atom_correlate(axis_, r_, to_params(x));
    }
    current_.cost = std::norm(current_.c) / (static_cast<double>(axis_.n_sensors) * axis_.n_work);
    current_x_ = x;
  }
  const CostDerivatives& current() const { return current_; }

  static Params to_params(const Eigen::VectorXd& x) { return {x(0), x(1), x(2), x(3)}; }

 private:
  const TimeAxis& axis_;
  const CMatrix& r_;
  bool taylor_final_;
  CostDerivatives current_, trial_;
  Eigen::VectorXd current_x_, trial_x_;
};

}  // namespace

Refinement refine_on(const TimeAxis& axis, const CMatrix& r, const Params& u0, const Params& lo, const Params& hi,
                     const LmSettings& settings, bool taylor_final) {
  const Eigen::Map<const Eigen::Vector4d> x0(u0.data()), lo_v(lo.data()), hi_v(hi.data());
  SingleTargetCost problem(axis, r, taylor_final);
  const LmResult lm = lm_maximise(problem, x0, lo_v, hi_v, settings);
  Refinement res;
  res.u = SingleTargetCost::to_params(lm.x);
  res.c = problem.current().c;
  res.cost = problem.current().cost;
  res.status = lm.status;
  res.iterations = lm.iterations;
  return res;
}

LmSettings refine_settings(const Options& options, double step_tol) {
  LmSettings settings;
  settings.max_iterations = options.max_refine_iterations;
  settings.step_tol = step_tol > 0 ? step_tol : options.refine_step_tol;
  settings.gauss_newton = false;  // exact Hessian: indefinite away from the peak
  settings.unevaluated_final_step = true;
  return settings;
}

Refinement refine(const Plan& plan, const CMatrix& r, const Params& u0, double step_tol) {
  return refine_on(plan, r, u0, plan.lower, plan.upper, refine_settings(plan.options, step_tol), false);
}

}  // namespace dsrsic::detail
