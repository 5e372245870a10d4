#include "dsrsic/methods/joint_spice.hpp"
#include <Eigen/Dense>
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <numeric>
#include <vector>

#include "dsrsic/detail/check.hpp"
#include "dsrsic/detail/interrupt.hpp"
#include "dsrsic/detail/openmp.hpp"
#include "dsrsic/methods/snapshot_selection.hpp"
#include "joint_fit.hpp"

namespace dsrsic {

void JointSpiceOptions::validate() const {
  DSRSIC_CHECK(decimation >= 1, "decimation: expected an integer >= 1, got ", decimation);
  DSRSIC_CHECK(max_iterations >= 1 && max_iterations <= 100000, "max_iterations: expected an integer in [1, 100000], got ",
               max_iterations);
  DSRSIC_CHECK(std::isfinite(tol) && tol > 0.0 && tol < 1.0, "tol: expected a number in (0, 1), got ", tol);
  DSRSIC_CHECK(std::isfinite(cg_tol) && cg_tol > 0.0 && cg_tol <= 0.1, "cg_tol: expected a number in (0, 0.1], got ",
               cg_tol);
  DSRSIC_CHECK(max_cg_iterations >= 1 && max_cg_iterations <= 1000000,
               "max_cg_iterations: expected an integer in [1, 1000000], got ", max_cg_iterations);
  detail::check_threads(n_threads);
}

// Work vectors: p, p_new, beta, t (coefficients) and y, x, r, z, q, Rq, sigma (data).
JointSpice::JointSpice(const Ula& ula, const Sampling& sampling, const SearchGrid& grid,
                       const JointSpiceOptions& options)
    : options_((options.validate(), options)), dict_(ula, sampling, grid, options.decimation, 8, options.use_fft) {}

namespace {

using Vec = Eigen::Map<CVector>;
using CVec = Eigen::Map<const CVector>;

}  // namespace

RVector JointSpice::powers(const Eigen::Ref<const CMatrix>& X, MethodResult* info) const {
  const CMatrix y = dict_.working_data(X);
  const Eigen::Index N = y.size();
  const long long L = dict_.n_atoms();
  const int nt = options_.n_threads;
  const CVec yv(y.data(), N);
  const double y2 = yv.squaredNorm();
  MethodResult local;
  MethodResult& res = info ? *info : local;
  res.n_snapshots_used = dict_.n_samples();
  res.status = MethodStatus::Converged;
  res.iterations = 0;
  res.inner_iterations = 0;
  res.objective.clear();
  RVector p = RVector::Zero(L);
  if (y2 == 0.0) return p;

  CVector c;
  dict_.adjoint(y, c, nt);
  const double Nd = static_cast<double>(N);
  for (long long k = 0; k < L; ++k) p[k] = std::norm(c[k]) / (Nd * Nd);
  RVector sigma = yv.cwiseAbs2();
  const double scale = (Nd * p.sum() + sigma.sum()) / y2;  // onto sum w p + sum w' sigma = 1
  p /= scale;
  sigma /= scale;
  const double wk = std::sqrt(Nd / y2), wn = std::sqrt(1.0 / y2);

  CMatrix x = CMatrix::Zero(y.rows(), y.cols()), rm(y.rows(), y.cols()), q(y.rows(), y.cols()),
          Rq(y.rows(), y.cols());
  CVector t;
  auto apply_R = [&](const CMatrix& v, CMatrix& out) {  // out = A (p .* A^H v) + sigma .* v
    dict_.adjoint(v, t, nt);
    t.array() *= p.array();
    dict_.forward(t, out, nt);
    Vec(out.data(), N).array() += sigma.array() * CVec(v.data(), N).array();
  };
  for (int it = 0; it < options_.max_iterations; ++it) {
    detail::poll_interrupt();  // Ctrl-C (dsrsic/detail/interrupt.hpp)
    // Jacobi-preconditioned CG for R x = y, warm start.
    const RVector dinv = (p.sum() + sigma.array()).max(DBL_MIN).inverse().matrix();
    apply_R(x, Rq);
    Vec(rm.data(), N) = yv - CVec(Rq.data(), N);
    CVector z = dinv.cwiseProduct(CVec(rm.data(), N));  // real diagonal times complex
    Vec(q.data(), N) = z;
    cdouble rz = CVec(rm.data(), N).dot(z);
    const double stop = options_.cg_tol * std::sqrt(y2);
    for (int cg = 0; cg < options_.max_cg_iterations && CVec(rm.data(), N).norm() > stop; ++cg) {
      detail::poll_interrupt();
      apply_R(q, Rq);
      const cdouble alpha = rz / CVec(q.data(), N).dot(CVec(Rq.data(), N));
      Vec(x.data(), N) += alpha * CVec(q.data(), N);
      Vec(rm.data(), N) -= alpha * CVec(Rq.data(), N);
      z = dinv.cwiseProduct(CVec(rm.data(), N));
      const cdouble rz_new = CVec(rm.data(), N).dot(z);
      Vec(q.data(), N) = z + (rz_new / rz) * CVec(q.data(), N);
      rz = rz_new;
      ++res.inner_iterations;
    }
    const CVec xv(x.data(), N);
    res.objective.push_back(yv.dot(xv).real() / y2);
    CVector beta;
    dict_.adjoint(x, beta, nt);
    const RVector ab = beta.cwiseAbs(), ax = xv.cwiseAbs();
    const double rho = wk * p.dot(ab) + wn * sigma.dot(ax);
    const RVector p_new = p.cwiseProduct(ab) / (wk * rho);
    sigma = sigma.cwiseProduct(ax) / (wn * rho);
    const double change = (p_new - p).norm() / std::max(p.norm(), DBL_MIN);
    p = p_new;
    res.iterations = it + 1;
    if (change <= options_.tol) {
      res.status = MethodStatus::Converged;
      return p;
    }
  }
  res.status = MethodStatus::MaxIterationsReached;
  return p;
}

MethodResult JointSpice::estimate(const Eigen::Ref<const CMatrix>& X, int n_targets) const {
  const long long N = static_cast<long long>(dict_.n_sensors()) * dict_.n_samples();
  const long long cap = std::min<long long>(dict_.n_atoms(), N);
  DSRSIC_CHECK(n_targets >= 1 && n_targets <= cap, "n_targets: expected an integer in [1, ", cap,
               "] (atoms and working samples), got ", n_targets);
  check_memory(16.0 * static_cast<double>(N) * n_targets * 2.0, "Joint-SPICE support matrix");
  MethodResult res;
  const RVector p = powers(X, &res);
  // Local maxima of p over the 4-D grid (neighbours +-1 along every axis; ties: the lower index wins).
  const SearchGrid& g = dict_.grid();
  const int n[4] = {g.theta0_deg.n, g.omega_e.n, g.v_r.n, g.a_r.n};
  auto flat = [&](const std::array<int, 4>& i) {
    return ((static_cast<long long>(i[0]) * n[1] + i[1]) * n[3] + i[3]) * n[2] + i[2];
  };
  std::vector<long long> maxima;
  for (long long j = 0; j < dict_.n_atoms(); ++j) {
    if (!(p[j] > 0.0)) continue;
    const auto i = dict_.index(j);
    bool peak = true;
    for (int d0 = -1; d0 <= 1 && peak; ++d0)
      for (int d1 = -1; d1 <= 1 && peak; ++d1)
        for (int d2 = -1; d2 <= 1 && peak; ++d2)
          for (int d3 = -1; d3 <= 1 && peak; ++d3) {
            const std::array<int, 4> nb{i[0] + d0, i[1] + d1, i[2] + d2, i[3] + d3};
            bool inside = true;
            for (int a = 0; a < 4; ++a) inside = inside && nb[a] >= 0 && nb[a] < n[a];
            if (!inside) continue;
            const long long jn = flat(nb);
            if (jn == j) continue;
            if (jn < j ? !(p[j] > p[jn]) : !(p[j] >= p[jn])) peak = false;
          }
    if (peak) maxima.push_back(j);
  }
  std::stable_sort(maxima.begin(), maxima.end(), [&](long long a, long long b) { return p[a] > p[b]; });
  if (static_cast<long long>(maxima.size()) > n_targets) maxima.resize(n_targets);
  if (!maxima.empty()) {
    const CMatrix y = dict_.working_data(X);
    const Eigen::MatrixXcd A = detail::support_matrix(dict_, maxima);
    const Eigen::Map<const CVector> yv(y.data(), y.size());
    const CVector s = A.colPivHouseholderQr().solve(yv);
    const double resid = (yv - A * s).squaredNorm() * dict_.decimation();
    for (size_t k = 0; k < maxima.size(); ++k) {
      MethodTarget t = detail::joint_target(dict_, maxima[k]);
      t.amplitude = s[static_cast<Eigen::Index>(k)];
      t.peak = p[maxima[k]];
      t.residual_energy = resid;
      res.targets.push_back(t);
    }
  }
  return res;
}

}  // namespace dsrsic
