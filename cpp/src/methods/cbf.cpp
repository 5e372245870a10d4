#include "dsrsic/methods/cbf.hpp"

#include "dsrsic/detail/check.hpp"
#include "dsrsic/detail/openmp.hpp"
#include "dsrsic/methods/covariance.hpp"
#include "method_checks.hpp"
#include "spatial_scan.hpp"

namespace dsrsic {

void CbfOptions::validate() const {
  DSRSIC_CHECK(sub_cpi >= 1, "sub_cpi: expected an integer >= 1 (1 = full CPI), got ", sub_cpi);
  DSRSIC_CHECK(decimation >= 1, "decimation: expected an integer >= 1, got ", decimation);
  DSRSIC_CHECK(peak_refinements >= 0 && peak_refinements <= 20,
               "peak_refinements: expected an integer in [0, 20], got ", peak_refinements);
  DSRSIC_CHECK(n_threads >= 0, "n_threads: expected an integer >= 0 (0 = OpenMP default), got ", n_threads);
}

Cbf::Cbf(const Ula& ula, const Sampling& sampling, const Grid& theta_deg, const CbfOptions& options)
    : ula_(ula), sampling_(sampling), theta_(theta_deg), options_(options) {
  options_.validate();
  DSRSIC_CHECK(theta_.lo >= -90.0 && theta_.hi <= 90.0, "grid.theta0_deg: expected a range within [-90, 90] deg, got [",
               theta_.lo, ", ", theta_.hi, "]");
  selected_count(sampling_.n_snapshots, {options_.sub_cpi, options_.decimation});
  check_memory(16.0 * ula_.n_sensors * static_cast<double>(ula_.n_sensors), "CBF covariance");
}

namespace {

double beam_power(const Ula& ula, const Eigen::MatrixXcd& R, double theta_deg) {
  const CVector a = detail::ula_steering(ula, theta_deg);
  return a.dot(R * a).real() / static_cast<double>(ula.n_sensors);  // dot conjugates its first argument
}

std::vector<double> scan(const Ula& ula, const Grid& grid, const Eigen::MatrixXcd& R, int n_threads) {
  std::vector<double> p(grid.n);
#ifdef _OPENMP
#pragma omp parallel for schedule(static) num_threads(detail::resolve_threads(n_threads))
#else
  (void)n_threads;
#endif
  for (int i = 0; i < grid.n; ++i) p[i] = beam_power(ula, R, grid.point(i));
  return p;
}

}  // namespace

Spectrum Cbf::spectrum(const Eigen::Ref<const CMatrix>& X) const {
  detail::check_cpi(X, ula_, sampling_);
  const Eigen::MatrixXcd R = sample_covariance(X, {options_.sub_cpi, options_.decimation});
  const std::vector<double> p = scan(ula_, theta_, R, options_.n_threads);
  Spectrum s;
  s.theta_deg.resize(theta_.n);
  s.values.resize(theta_.n);
  for (int i = 0; i < theta_.n; ++i) {
    s.theta_deg[i] = theta_.point(i);
    s.values[i] = p[i];
  }
  return s;
}

MethodResult Cbf::estimate(const Eigen::Ref<const CMatrix>& X, int n_targets) const {
  detail::check_cpi(X, ula_, sampling_);
  DSRSIC_CHECK(n_targets >= 1 && n_targets <= theta_.n, "n_targets: expected an integer in [1, ", theta_.n,
               "] (grid points), got ", n_targets);
  const Eigen::MatrixXcd R = sample_covariance(X, {options_.sub_cpi, options_.decimation});
  const std::vector<double> p = scan(ula_, theta_, R, options_.n_threads);
  const auto peaks = detail::refined_peaks(p, theta_, n_targets, options_.peak_refinements,
                                           [&](double th) { return beam_power(ula_, R, th); });
  MethodResult r;
  r.n_snapshots_used = selected_count(sampling_.n_snapshots, {options_.sub_cpi, options_.decimation});
  for (const auto& pk : peaks) {
    MethodTarget t;
    t.theta0_deg = pk.theta_deg;
    t.peak = beam_power(ula_, R, pk.theta_deg);
    t.grid_index = {pk.index, -1, -1, -1};
    r.targets.push_back(t);
  }
  return r;
}

}  // namespace dsrsic
