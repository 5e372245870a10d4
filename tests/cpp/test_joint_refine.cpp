// Joint variable-projection refinement (docs/algorithm.md section 4, "Joint refinement"): the cluster
// policy, the gradient and Gauss-Newton matrix against finite differences / the explicit Jacobian, recovery
// of a noise-free closely spaced pair that SIC + RELAX leave biased, the residual never growing, the
// search box, thread-count invariance and option validation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <random>
#include <vector>

#include <Eigen/Dense>

#include "dsrsic/dsrsic.hpp"
#include "dsrsic/detail/constants.hpp"
#include "dsrsic/detail/joint_refine.hpp"
#include "dsrsic/detail/plan.hpp"
#include "dsrsic/detail/stages.hpp"
#include "support.hpp"

namespace {

using namespace dsrsic;
using detail::Params;
using cd = std::complex<double>;
constexpr double kDeg = dsrsic::detail::kDegToRad;

// Small scenario (M = 8, T = 1 ms: array cell lambda/(M d) = 0.25 in sin(theta), Doppler cell 200 m/s) with
// a grid fine enough for a pair one Doppler cell apart.
const Ula& kUla = dsrsic_test::kSmallUla;
const Sampling& kSampling = dsrsic_test::kSmallSampling;
SearchGrid fine_grid() {
  return SearchGrid(Grid(-20.0, 20.0, 41), Grid(-0.5, 0.5, 3), Grid(-2000.0, 2000.0, 81), Grid(-100.0, 100.0, 3));
}
Options tight(JointRefine policy) {
  Options o;
  o.decimation = 1;
  o.joint_refine = policy;
  o.refine_step_tol = 1e-9;
  o.joint_step_tol = 1e-9;
  return o;
}
// A pair 0.28 array cells and 1 Doppler cell apart, omega_e and a_r inside the box.
std::vector<Target> close_pair() {
  return {Target(2.0, 0.1, 300.0, 20.0, {1.0, 0.0}), Target(6.0, -0.2, 500.0, -30.0, std::polar(0.8, 1.0))};
}
Params params_of(const Target& t) { return {std::sin(t.theta0_deg * kDeg), t.omega_e, t.v_r, t.a_r}; }
CMatrix working_data(const detail::Plan& plan, const std::vector<Target>& targets, double noise, std::uint64_t seed) {
  return detail::decimate<double>(simulate(kUla, kSampling, targets, noise, seed, 1), plan.decimation, 1);
}
// Residual of the estimates (u, alpha): y - sum alpha_p A(u_p).
CMatrix residual_of(const detail::Plan& plan, CMatrix y, const std::vector<Params>& u, const std::vector<cd>& alpha) {
  for (std::size_t p = 0; p < u.size(); ++p) detail::cancel(plan, y, u[p], alpha[p]);
  return y;
}
// Estimates sorted by DOA, matched to a truth sorted the same way.
std::vector<TargetEstimate> by_doa(std::vector<TargetEstimate> t) {
  std::sort(t.begin(), t.end(), [](const auto& a, const auto& b) { return a.theta0_deg < b.theta0_deg; });
  return t;
}

TEST(JointRefine, ClustersFollowThePolicy) {
  Options o;
  o.decimation = 1;
  const detail::Plan plan(kUla, kSampling, fine_grid(), o);
  // 0 and 1: 0.28 array cells, 1 Doppler cell apart (overlapping main lobes); 2: 2.5 Doppler cells from 1
  // (the Table-1 -10 / -12 deg pair geometry); 3: far from all.
  const std::vector<Params> u = {params_of(Target(2.0, 0.0, 300.0)), params_of(Target(6.0, 0.0, 500.0)),
                                 params_of(Target(6.0, 0.0, 1000.0)), params_of(Target(-15.0, 0.0, -1500.0))};
  EXPECT_EQ(detail::joint_clusters(plan, u), (std::vector<std::vector<int>>{{0, 1}}));
  Options on = o, off = o, narrow = o, wide = o;
  on.joint_refine = JointRefine::On;
  off.joint_refine = JointRefine::Off;
  narrow.joint_cluster_cells = 0.9;  // 1 Doppler cell apart is no longer "close"
  wide.joint_cluster_cells = 3.0;    // 2.5 Doppler cells is
  EXPECT_EQ(detail::joint_clusters(detail::Plan(kUla, kSampling, fine_grid(), on), u),
            (std::vector<std::vector<int>>{{0, 1, 2, 3}}));
  EXPECT_TRUE(detail::joint_clusters(detail::Plan(kUla, kSampling, fine_grid(), off), u).empty());
  EXPECT_TRUE(detail::joint_clusters(detail::Plan(kUla, kSampling, fine_grid(), narrow), u).empty());
  EXPECT_EQ(detail::joint_clusters(detail::Plan(kUla, kSampling, fine_grid(), wide), u),
            (std::vector<std::vector<int>>{{0, 1, 2}}));
  // Both conditions are needed: one Doppler cell but 2.2 array cells apart is not a cluster.
  std::vector<Params> apart = {u[0], u[1]};
  apart[1][0] = apart[0][0] + 2.2 * 0.25;
  EXPECT_TRUE(detail::joint_clusters(plan, apart).empty());
  EXPECT_TRUE(detail::joint_clusters(plan, {u[0]}).empty());
}

TEST(JointRefine, GradientAndNormalMatrixMatchFiniteDifferencesAndExplicitJacobian) {
  // Noisy data, estimates near (not at) the pair. grad J = 2 Re(J_U^H r) is the exact gradient of the
  // concentrated cost; central differences with phase steps of 3e-3 rad at the array / CPI end agree to
  // ~1e-5 of the curvature scale. N is checked against 2 Re((P^perp J_U)^H P^perp J_U) with J_U formed
  // explicitly (relative 1e-9 of its diagonal scale).
  Options o;
  o.decimation = 5;  // t0 != 0
  const detail::Plan plan(kUla, kSampling, fine_grid(), o);
  const CMatrix y = working_data(plan, close_pair(), 0.3, 11);
  std::vector<Params> u = {params_of(close_pair()[0]), params_of(close_pair()[1])};
  u[0][0] += 0.01;
  u[0][2] += 15.0;
  u[1][1] += 0.2;
  u[1][3] -= 40.0;
  Eigen::VectorXd grad;
  Eigen::MatrixXd nmat;
  const double J = detail::joint_cost(plan, y, u, &grad, &nmat);
  ASSERT_TRUE(std::isfinite(J));
  const double k0 = plan.k0, d = kUla.spacing, T = kSampling.duration(), ph = 3e-3;
  const double h[4] = {ph / (k0 * d * 7), ph / (k0 * d * 7 * T), ph / (k0 * T), ph / (0.5 * k0 * T * T)};
  for (int x = 0; x < 8; ++x) {
    std::vector<Params> up = u, um = u;
    up[x / 4][x % 4] += h[x % 4];
    um[x / 4][x % 4] -= h[x % 4];
    const double fd = (detail::joint_cost(plan, y, up) - detail::joint_cost(plan, y, um)) / 2.0;
    const double scale = std::sqrt(J * nmat(x, x)) * h[x % 4];
    EXPECT_NEAR(grad(x) * h[x % 4], fd, 1e-5 * scale) << "coordinate " << x;
  }
  // Explicit Jacobian of the model A alpha: column (p, k) = -i alpha_p g_k a_p.
  const int M = plan.n_sensors, Kw = plan.n_work;
  Eigen::MatrixXcd A(M * Kw, 2), JU(M * Kw, 8);
  Eigen::VectorXcd yv(M * Kw);
  for (int m = 0; m < M; ++m)
    for (int j = 0; j < Kw; ++j) {
      const int row = m * Kw + j;
      yv(row) = y(m, j);
      for (int p = 0; p < 2; ++p) A(row, p) = std::exp(cd(0, -plan.phase(u[p], m).at(j)));
    }
  const Eigen::VectorXcd alpha = A.colPivHouseholderQr().solve(yv);
  for (int m = 0; m < M; ++m)
    for (int j = 0; j < Kw; ++j) {
      const int row = m * Kw + j;
      const double t = plan.time(j), g[4] = {k0 * m * d, k0 * m * d * t, k0 * t, 0.5 * k0 * t * t};
      for (int p = 0; p < 2; ++p)
        for (int k = 0; k < 4; ++k) JU(row, 4 * p + k) = cd(0, -1) * alpha(p) * g[k] * A(row, p);
    }
  const Eigen::MatrixXcd perp = JU - A * A.colPivHouseholderQr().solve(JU);
  const Eigen::MatrixXd n_ref = 2.0 * (perp.adjoint() * perp).real();
  for (int a = 0; a < 8; ++a)
    for (int b = 0; b < 8; ++b)
      EXPECT_NEAR(nmat(a, b), n_ref(a, b), 1e-9 * std::sqrt(n_ref(a, a) * n_ref(b, b))) << a << ", " << b;
}

TEST(JointRefine, RecoversNoiseFreeClosePairThatRelaxLeavesBiased) {
  const std::vector<Target> truth = close_pair();
  const CMatrix x = simulate(kUla, kSampling, truth, 0.0, 1, 1);
  const Result off = Estimator(kUla, kSampling, fine_grid(), tight(JointRefine::Off)).estimate(x, 2);
  const Result on = Estimator(kUla, kSampling, fine_grid(), tight(JointRefine::Auto)).estimate(x, 2);
  ASSERT_EQ(on.targets.size(), 2u);
  EXPECT_EQ(off.joint_status, RefineStatus::NotRefined);
  EXPECT_EQ(on.joint_status, RefineStatus::Converged);
  EXPECT_EQ(on.joint_targets, 2);
  EXPECT_GT(on.joint_iterations, 0);
  const auto e_off = by_doa(off.targets), e_on = by_doa(on.targets);
  double bias_off = 0.0;
  for (int p = 0; p < 2; ++p) {
    bias_off = std::max(bias_off, std::abs(e_off[p].theta0_deg - truth[p].theta0_deg));
    EXPECT_NEAR(e_on[p].theta0_deg, truth[p].theta0_deg, 1e-6);
    EXPECT_NEAR(e_on[p].v_r, truth[p].v_r, 1e-4);
    EXPECT_NEAR(e_on[p].omega_e, truth[p].omega_e, 1e-6);
    EXPECT_NEAR(e_on[p].a_r, truth[p].a_r, 1e-3);
    EXPECT_LT(std::abs(e_on[p].amplitude - truth[p].amplitude), 1e-8);
    // peak = |alpha_p|^2 M K' = J(u_p) on the final residual plus target p (the residual is orthogonal)
    EXPECT_NEAR(e_on[p].peak, std::norm(e_on[p].amplitude) * 8.0 * 1000.0, 1e-6 * e_on[p].peak);
  }
  EXPECT_GT(bias_off, 1e-2);  // SIC + one RELAX cycle: ~0.2 deg
  EXPECT_LT(on.residual_energy, 1e-12 * on.input_energy);
  EXPECT_GT(off.residual_energy, 1e-6 * off.input_energy);
}

TEST(JointRefine, ResidualNeverIncreasesAndRejectedResultsChangeNothing) {
  Options o;
  o.decimation = 5;
  o.joint_refine = JointRefine::On;
  const detail::Plan plan(kUla, kSampling, fine_grid(), o);
  std::mt19937_64 gen(2026);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  int refined = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const std::vector<Target> truth = close_pair();
    const CMatrix y = working_data(plan, truth, trial % 2 ? 1.0 : 0.05, 100 + trial);
    // Starting estimates up to 0.5 cells off (s0, v_r), anywhere in omega_e / a_r, with their LS amplitudes
    // one by one (as SIC leaves them); the third trial in four starts both estimates on the same target.
    std::vector<Params> u;
    std::vector<cd> alpha;
    CMatrix r = y;
    for (int p = 0; p < 2; ++p) {
      Params q = params_of(truth[trial % 4 == 2 ? 0 : p]);
      q[0] += 0.12 * uni(gen);
      q[1] = 0.5 * uni(gen);
      q[2] += 100.0 * uni(gen);
      q[3] = 100.0 * uni(gen);
      const cd a = detail::correlate(plan, r, q) / (8.0 * plan.n_work);
      detail::cancel(plan, r, q, a);
      u.push_back(q);
      alpha.push_back(a);
    }
    const CMatrix r0 = r;
    const std::vector<Params> u0 = u;
    const double e0 = detail::energy(r, 1);
    const detail::JointRefinement jr = detail::joint_refine(plan, r, u, alpha, {0, 1});
    const double e1 = detail::energy(r, 1);
    EXPECT_LE(e1, e0) << "trial " << trial;
    EXPECT_NEAR(jr.residual, e1, 1e-9 * e0);
    if (jr.status == RefineStatus::NotRefined) {
      EXPECT_TRUE(r == r0);
      EXPECT_EQ(u, u0);
    } else {
      ++refined;
      // r is the residual of the returned estimates with their (joint LS) amplitudes
      const CMatrix again = residual_of(plan, y, u, alpha);
      EXPECT_LE((again - r).norm(), 1e-9 * y.norm());
    }
  }
  EXPECT_GE(refined, 8);
}

TEST(JointRefine, KeepsEveryParameterInsideTheSearchBox) {
  // True omega_e and a_r outside the box [-0.5, 0.5] x [-100, 100] and one target beyond the theta range:
  // the joint refinement stays in the box (the coordinates end at their bounds).
  Options o = tight(JointRefine::On);
  const SearchGrid grid(Grid(-20.0, 20.0, 41), Grid(-0.5, 0.5, 3), Grid(-2000.0, 2000.0, 81), Grid(-100.0, 100.0, 3));
  const std::vector<Target> truth = {Target(19.0, 1.5, 300.0, 400.0, {1.0, 0.0}),
                                     Target(22.0, -1.2, 500.0, -350.0, std::polar(0.9, 2.0))};
  const CMatrix x = simulate(kUla, kSampling, truth, 0.01, 5, 1);
  const Result res = Estimator(kUla, kSampling, grid, o).estimate(x, 2);
  ASSERT_NE(res.joint_status, RefineStatus::NotRefined);
  bool at_bound = false;
  for (const TargetEstimate& t : res.targets) {
    EXPECT_GE(t.theta0_deg, -20.0 - 1e-9);
    EXPECT_LE(t.theta0_deg, 20.0 + 1e-9);
    EXPECT_GE(t.omega_e, -0.5);
    EXPECT_LE(t.omega_e, 0.5);
    EXPECT_GE(t.v_r, -2000.0);
    EXPECT_LE(t.v_r, 2000.0);
    EXPECT_GE(t.a_r, -100.0);
    EXPECT_LE(t.a_r, 100.0);
    at_bound = at_bound || std::abs(t.a_r) == 100.0 || std::abs(t.omega_e) == 0.5;
  }
  EXPECT_TRUE(at_bound);
}

TEST(JointRefine, IdenticalForOneAndTwoThreads) {
  // M K' = 16 x 8192 samples: above the size at which the atom kernels use threads.
  const Ula ula(16, 0.1, 0.2);
  const Sampling sampling(8.192e6, 8192);
  const std::vector<Target> truth = {Target(2.0, 0.1, 300.0, 20.0, {1.0, 0.0}),
                                     Target(4.0, -0.2, 500.0, -30.0, std::polar(0.8, 1.0))};
  const CMatrix x = simulate(ula, sampling, truth, 1.0, 3, 1);
  Options o;
  o.decimation = 1;
  o.n_threads = 1;
  const Result r1 = Estimator(ula, sampling, fine_grid(), o).estimate(x, 2);
  o.n_threads = 2;
  const Result r2 = Estimator(ula, sampling, fine_grid(), o).estimate(x, 2);
  ASSERT_EQ(r1.joint_status, RefineStatus::Converged);
  EXPECT_EQ(r1.joint_iterations, r2.joint_iterations);
  EXPECT_EQ(r1.residual_energy, r2.residual_energy);
  for (int p = 0; p < 2; ++p) {
    EXPECT_EQ(r1.targets[p].theta0_deg, r2.targets[p].theta0_deg);
    EXPECT_EQ(r1.targets[p].omega_e, r2.targets[p].omega_e);
    EXPECT_EQ(r1.targets[p].v_r, r2.targets[p].v_r);
    EXPECT_EQ(r1.targets[p].a_r, r2.targets[p].a_r);
    EXPECT_EQ(r1.targets[p].amplitude, r2.targets[p].amplitude);
  }
}

TEST(JointRefine, InvalidOptionsAreRejected) {
  Options o;
  o.joint_cluster_cells = 0.0;
  EXPECT_INVALID(o.validate(), "joint_cluster_cells");
  o = Options();
  o.joint_cluster_cells = std::nan("");
  EXPECT_INVALID(o.validate(), "joint_cluster_cells");
  o = Options();
  o.max_joint_iterations = 0;
  EXPECT_INVALID(o.validate(), "max_joint_iterations");
  o = Options();
  o.joint_step_tol = -1e-3;
  EXPECT_INVALID(o.validate(), "joint_step_tol");
  o = Options();
  o.joint_refine = static_cast<JointRefine>(7);
  EXPECT_INVALID(o.validate(), "joint_refine");
  EXPECT_INVALID(Estimator(kUla, kSampling, fine_grid(), o), "joint_refine");
}

}  // namespace
