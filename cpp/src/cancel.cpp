// Step 3 (paper Eqs. 30, 31): LS amplitude and successive interference cancellation,
//   alpha_work = <A(u), R>_F / (M K'),   R <- R - alpha_work A(u),
// so that ||R||^2 drops by |<A, R>|^2 / (M K') (the atom has unit-modulus entries).
#include <vector>

#include "dsrsic/detail/stages.hpp"

namespace dsrsic::detail {

double cancel(const Plan& plan, CMatrix& r, const Params& u, std::complex<double> alpha_work) {
  const int M = plan.n_sensors, Kw = plan.n_work;
  std::vector<double> row(M);
#pragma omp parallel for schedule(static) num_threads(plan.n_threads)
  for (int m = 0; m < M; ++m) {
    add_conj_phasor(r.row(m).data(), Kw, plan.phase(u, m), -alpha_work);
    row[m] = r.row(m).squaredNorm();
  }
  double e = 0.0;
  for (double v : row) e += v;
  return e;
}

}  // namespace dsrsic::detail
