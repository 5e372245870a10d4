#include "dsrsic/methods/cbf.hpp"

#include "dsrsic/detail/check.hpp"
#include "dsrsic/detail/openmp.hpp"
#include "dsrsic/methods/covariance.hpp"
#include "method_checks.hpp"
#include "spatial_scan.hpp"

namespace dsrsic {

void CbfOptions::validate() const { detail::validate_spectral_options(*this); }

Cbf::Cbf(const Ula& ula, const Sampling& sampling, const Grid& theta_deg, const CbfOptions& options)
    : ula_(ula), sampling_(sampling), theta_(theta_deg), options_(options) {
  detail::check_spectral_setup(options_, theta_, sampling_);
  check_memory(3.0 * 8.0 * theta_.n, "CBF spectrum on the theta grid (3 x n doubles)");
  check_memory(16.0 * ula_.n_sensors * static_cast<double>(ula_.n_sensors), "CBF covariance");
}

namespace {

// Bartlett power P(theta) = a^H R a / M.
double beam_power(const Ula& ula, const Eigen::MatrixXcd& R, double theta_deg) {
  const CVector a = detail::ula_steering(ula, theta_deg);
  return a.dot(R * a).real() / static_cast<double>(ula.n_sensors);  // dot conjugates its first argument
}

}  // namespace

Spectrum Cbf::spectrum(const Eigen::Ref<const CMatrix>& X) const {
  detail::check_cpi(X, ula_, sampling_);
  const Eigen::MatrixXcd R = sample_covariance(X, {options_.sub_cpi, options_.decimation});
  const auto power = [&](double th) { return beam_power(ula_, R, th); };
  return detail::grid_spectrum(theta_, detail::scan_grid(ula_, theta_, options_.n_threads, power),
                               [](double p) { return p; });
}

MethodResult Cbf::estimate(const Eigen::Ref<const CMatrix>& X, int n_targets) const {
  detail::check_cpi(X, ula_, sampling_);
  DSRSIC_CHECK(n_targets >= 1 && n_targets <= theta_.n, "n_targets: expected an integer in [1, ", theta_.n,
               "] (grid points), got ", n_targets);
  const Eigen::MatrixXcd R = sample_covariance(X, {options_.sub_cpi, options_.decimation});
  const auto power = [&](double th) { return beam_power(ula_, R, th); };
  const std::vector<double> p = detail::scan_grid(ula_, theta_, options_.n_threads, power);
  return detail::spectral_result(detail::refined_peaks(p, theta_, n_targets, options_.peak_refinements, power),
                                 selected_count(sampling_.n_snapshots, {options_.sub_cpi, options_.decimation}),
                                 power);
}

}  // namespace dsrsic
