#include "dsrsic/methods/esprit.hpp"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "dsrsic/detail/check.hpp"
#include "dsrsic/methods/covariance.hpp"
#include "method_checks.hpp"
#include "spatial_scan.hpp"

namespace dsrsic {

void EspritOptions::validate() const {
  DSRSIC_CHECK(sub_cpi >= 1, "sub_cpi: expected an integer >= 1 (1 = full CPI), got ", sub_cpi);
  DSRSIC_CHECK(decimation >= 1, "decimation: expected an integer >= 1, got ", decimation);
}

Esprit::Esprit(const Ula& ula, const Sampling& sampling, const EspritOptions& options)
    : ula_(ula), sampling_(sampling), options_(options) {
  options_.validate();
  DSRSIC_CHECK(ula_.n_sensors >= 2, "ula.n_sensors: ESPRIT needs at least 2 sensors, got ", ula_.n_sensors);
  selected_count(sampling_.n_snapshots, {options_.sub_cpi, options_.decimation});
  check_memory(16.0 * ula_.n_sensors * static_cast<double>(ula_.n_sensors) * 3.0, "ESPRIT covariance and eigenvectors");
}

MethodResult Esprit::estimate(const Eigen::Ref<const CMatrix>& X, int n_targets) const {
  detail::check_cpi(X, ula_, sampling_);
  const int M = ula_.n_sensors;
  const int P = n_targets;
  DSRSIC_CHECK(P >= 1 && P < M, "n_targets: ESPRIT needs 1 <= n_targets < M = ", M, ", got ", P);
  const Eigen::MatrixXcd R = sample_covariance(X, {options_.sub_cpi, options_.decimation});
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> es(R);  // ascending
  const Eigen::MatrixXcd Es = es.eigenvectors().rightCols(P);
  const double sigma2 = es.eigenvalues().head(M - P).mean();

  // TLS: eigenvectors of [E1 E2]^H [E1 E2], descending.
  Eigen::MatrixXcd E12(M - 1, 2 * P);
  E12 << Es.topRows(M - 1), Es.bottomRows(M - 1);
  const Eigen::MatrixXcd C = E12.adjoint() * E12;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> ec(C);
  const Eigen::MatrixXcd V = ec.eigenvectors().rowwise().reverse();
  const Eigen::MatrixXcd V12 = V.block(0, P, P, P);
  const Eigen::MatrixXcd V22 = V.block(P, P, P, P);
  const Eigen::MatrixXcd Psi = -V12 * V22.fullPivLu().inverse();
  const Eigen::ComplexEigenSolver<Eigen::MatrixXcd> ep(Psi);

  const double kd = ula_.wavenumber() * ula_.spacing;
  std::vector<double> theta(P);
  Eigen::MatrixXcd A(M, P);
  for (int p = 0; p < P; ++p) {
    const double u = std::clamp(-std::arg(ep.eigenvalues()[p]) / kd, -1.0, 1.0);
    theta[p] = std::asin(u) / detail::kDegToRad;
    A.col(p) = detail::ula_steering(ula_, theta[p]);
  }
  // Source powers diag(A^+ (R - sigma^2 I) A^+^H).
  const Eigen::MatrixXcd Ap = A.completeOrthogonalDecomposition().pseudoInverse();
  const Eigen::MatrixXcd Rs = R - sigma2 * Eigen::MatrixXcd::Identity(M, M);
  const Eigen::MatrixXcd S = Ap * Rs * Ap.adjoint();
  std::vector<int> order(P);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    if (S(a, a).real() != S(b, b).real()) return S(a, a).real() > S(b, b).real();
    return theta[a] < theta[b];
  });
  MethodResult r;
  r.n_snapshots_used = selected_count(sampling_.n_snapshots, {options_.sub_cpi, options_.decimation});
  for (int p : order) {
    MethodTarget t;
    t.theta0_deg = theta[p];
    t.peak = S(p, p).real();
    r.targets.push_back(t);
  }
  return r;
}

}  // namespace dsrsic
