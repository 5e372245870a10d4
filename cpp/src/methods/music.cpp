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

void MusicOptions::validate() const { detail::validate_spectral_options(*this); }

Music::Music(const Ula& ula, const Sampling& sampling, const Grid& theta_deg, const MusicOptions& options)
    : ula_(ula), sampling_(sampling), theta_(theta_deg), options_(options) {
  detail::check_spectral_setup(options_, theta_, sampling_);
  DSRSIC_CHECK(ula_.n_sensors >= 2, "ula.n_sensors: MUSIC needs at least 2 sensors, got ", ula_.n_sensors);
  check_memory(3.0 * 8.0 * theta_.n, "MUSIC spectrum on the theta grid (3 x n doubles)");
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

}  // namespace

Spectrum Music::spectrum(const Eigen::Ref<const CMatrix>& X, int n_sources) const {
  const Eigen::MatrixXcd En = noise_subspace(X, ula_, sampling_, options_, n_sources);
  const auto q = [&](double th) { return null_spectrum(ula_, En, th); };
  return detail::grid_spectrum(theta_, detail::scan_grid(ula_, theta_, options_.n_threads, q),
                               [](double v) { return 1.0 / std::max(v, DBL_MIN); });
}

MethodResult Music::estimate(const Eigen::Ref<const CMatrix>& X, int n_targets) const {
  const Eigen::MatrixXcd En = noise_subspace(X, ula_, sampling_, options_, n_targets);
  const auto neg_q = [&](double th) { return -null_spectrum(ula_, En, th); };  // maximise -Q
  const std::vector<double> g = detail::scan_grid(ula_, theta_, options_.n_threads, neg_q);
  return detail::spectral_result(detail::refined_peaks(g, theta_, n_targets, options_.peak_refinements, neg_q),
                                 selected_count(sampling_.n_snapshots, {options_.sub_cpi, options_.decimation}),
                                 [&](double th) { return 1.0 / std::max(null_spectrum(ula_, En, th), DBL_MIN); });
}

}  // namespace dsrsic
