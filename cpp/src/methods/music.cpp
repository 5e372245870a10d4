#include "dsrsic/methods/music.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cfloat>
#include <cmath>

#include "dsrsic/detail/check.hpp"
#include "dsrsic/detail/openmp.hpp"
#include "dsrsic/methods/covariance.hpp"
#include "method_checks.hpp"
#include "spatial_scan.hpp"

namespace dsrsic {

void MusicOptions::validate() const {
  DSRSIC_CHECK(sub_cpi >= 1, "sub_cpi: expected an integer >= 1 (1 = full CPI), got ", sub_cpi);
  DSRSIC_CHECK(decimation >= 1, "decimation: expected an integer >= 1, got ", decimation);
  DSRSIC_CHECK(peak_refinements >= 0 && peak_refinements <= 20,
               "peak_refinements: expected an integer in [0, 20], got ", peak_refinements);
  DSRSIC_CHECK(n_threads >= 0, "n_threads: expected an integer >= 0 (0 = OpenMP default), got ", n_threads);
}

Music::Music(const Ula& ula, const Sampling& sampling, const Grid& theta_deg, const MusicOptions& options)
    : ula_(ula), sampling_(sampling), theta_(theta_deg), options_(options) {
  options_.validate();
  DSRSIC_CHECK(theta_.lo >= -90.0 && theta_.hi <= 90.0, "grid.theta0_deg: expected a range within [-90, 90] deg, got [",
               theta_.lo, ", ", theta_.hi, "]");
  DSRSIC_CHECK(ula_.n_sensors >= 2, "ula.n_sensors: MUSIC needs at least 2 sensors, got ", ula_.n_sensors);
  selected_count(sampling_.n_snapshots, {options_.sub_cpi, options_.decimation});
  check_memory(16.0 * ula_.n_sensors * static_cast<double>(ula_.n_sensors) * 3.0, "MUSIC covariance and eigenvectors");
}

namespace {

// Null spectrum Q(theta) = ||E_n^H a(theta)||^2 / M.
double null_spectrum(const Ula& ula, const Eigen::MatrixXcd& En, double theta_deg) {
  const CVector a = detail::ula_steering(ula, theta_deg);
  return (En.adjoint() * a).squaredNorm() / static_cast<double>(ula.n_sensors);
}

Eigen::MatrixXcd noise_subspace(const Eigen::Ref<const CMatrix>& X, const Ula& ula, const Sampling& sampling,
                                const MusicOptions& o, int n_sources) {
  detail::check_cpi(X, ula, sampling);
  const int M = ula.n_sensors;
  DSRSIC_CHECK(n_sources >= 1 && n_sources < M, "n_targets: MUSIC needs 1 <= n_targets < M = ", M, ", got ",
               n_sources);
  const Eigen::MatrixXcd R = sample_covariance(X, {o.sub_cpi, o.decimation});
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> es(R);  // eigenvalues ascending
  return es.eigenvectors().leftCols(M - n_sources);
}

std::vector<double> scan(const Ula& ula, const Grid& grid, const Eigen::MatrixXcd& En, int n_threads) {
  std::vector<double> q(grid.n);
#ifdef _OPENMP
#pragma omp parallel for schedule(static) num_threads(detail::resolve_threads(n_threads))
#else
  (void)n_threads;
#endif
  for (int i = 0; i < grid.n; ++i) q[i] = null_spectrum(ula, En, grid.point(i));
  return q;
}

}  // namespace

Spectrum Music::spectrum(const Eigen::Ref<const CMatrix>& X, int n_sources) const {
  const Eigen::MatrixXcd En = noise_subspace(X, ula_, sampling_, options_, n_sources);
  const std::vector<double> q = scan(ula_, theta_, En, options_.n_threads);
  Spectrum s;
  s.theta_deg.resize(theta_.n);
  s.values.resize(theta_.n);
  for (int i = 0; i < theta_.n; ++i) {
    s.theta_deg[i] = theta_.point(i);
    s.values[i] = 1.0 / std::max(q[i], DBL_MIN);
  }
  return s;
}

MethodResult Music::estimate(const Eigen::Ref<const CMatrix>& X, int n_targets) const {
  const Eigen::MatrixXcd En = noise_subspace(X, ula_, sampling_, options_, n_targets);
  std::vector<double> g = scan(ula_, theta_, En, options_.n_threads);
  for (double& v : g) v = -v;  // maximise -Q
  const auto peaks = detail::refined_peaks(g, theta_, n_targets, options_.peak_refinements,
                                           [&](double th) { return -null_spectrum(ula_, En, th); });
  MethodResult r;
  r.n_snapshots_used = selected_count(sampling_.n_snapshots, {options_.sub_cpi, options_.decimation});
  for (const auto& p : peaks) {
    MethodTarget t;
    t.theta0_deg = p.theta_deg;
    t.peak = 1.0 / std::max(null_spectrum(ula_, En, p.theta_deg), DBL_MIN);
    t.grid_index = {p.index, -1, -1, -1};
    r.targets.push_back(t);
  }
  return r;
}

}  // namespace dsrsic
