#include "dsrsic/methods/joint_omp.hpp"
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

#include "dsrsic/detail/check.hpp"
#include "dsrsic/detail/interrupt.hpp"
#include "dsrsic/detail/openmp.hpp"
#include "dsrsic/methods/snapshot_selection.hpp"
#include "joint_fit.hpp"

namespace dsrsic {

void JointOmpOptions::validate() const {
  DSRSIC_CHECK(decimation >= 1, "decimation: expected an integer >= 1, got ", decimation);
  detail::check_threads(n_threads);
}

JointOmp::JointOmp(const Ula& ula, const Sampling& sampling, const SearchGrid& grid, const JointOmpOptions& options)
    : options_((options.validate(), options)), dict_(ula, sampling, grid, options.decimation, 3, options.use_fft) {}

MethodResult JointOmp::estimate(const Eigen::Ref<const CMatrix>& X, int n_targets) const {
  const CMatrix y = dict_.working_data(X);
  const Eigen::Index N = y.size();
  const long long cap = std::min<long long>(dict_.n_atoms(), N);
  DSRSIC_CHECK(n_targets >= 1 && n_targets <= cap, "n_targets: expected an integer in [1, ", cap,
               "] (atoms and working samples), got ", n_targets);
  check_memory(16.0 * static_cast<double>(N) * n_targets * 2.0, "Joint-OMP support matrix");
  const Eigen::Map<const CVector> yv(y.data(), N);
  CMatrix r = y;
  CVector c;
  std::vector<long long> support;
  std::vector<double> peaks, residuals;
  CVector s;
  Eigen::MatrixXcd A(N, 0);
  for (int p = 0; p < n_targets; ++p) {
    detail::poll_interrupt();  // Ctrl-C (dsrsic/detail/interrupt.hpp)
    dict_.adjoint(r, c, options_.n_threads);
    for (long long j : support) c[j] = 0.0;  // already chosen
    long long best = -1;
    double best_v = -1.0;
    for (long long j = 0; j < dict_.n_atoms(); ++j) {
      const double v = std::norm(c[j]);
      if (v > best_v) {
        best_v = v;
        best = j;
      }
    }
    support.push_back(best);
    peaks.push_back(best_v / static_cast<double>(N));
    A.conservativeResize(N, p + 1);
    const CMatrix a = dict_.atom(best);
    A.col(p) = Eigen::Map<const CVector>(a.data(), N);
    s = A.colPivHouseholderQr().solve(yv);
    const CVector rv = yv - A * s;
    Eigen::Map<CVector>(r.data(), N) = rv;
    residuals.push_back(rv.squaredNorm() * dict_.decimation());
  }
  MethodResult out;
  out.n_snapshots_used = dict_.n_samples();
  for (int p = 0; p < n_targets; ++p) {
    MethodTarget t = detail::joint_target(dict_, support[p]);
    t.amplitude = s[p];
    t.peak = peaks[p];
    t.residual_energy = residuals[p];
    out.targets.push_back(t);
  }
  return out;
}

}  // namespace dsrsic
