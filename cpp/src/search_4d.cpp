// Direct 4-D matched-filter search (paper Sec. 3.3), the timing baseline:
//   argmax over the full grid of |<A(u), R>_F|^2 / (M K'),  A(u) generated on the fly (no dictionary).
// Cost O(M K' N_theta N_omega N_v N_a). Each grid point is evaluated by one thread; thread-local maxima
// are merged with ties going to the smallest flat index, so the result is thread-count invariant.
// Interruption (dsrsic/detail/interrupt.hpp): every thread polls once per slab of kPollSlab grid points and
// skips the rest of its points after a stop; the search then throws detail::Interrupted.
#include <vector>

#include "dsrsic/detail/interrupt.hpp"
#include "dsrsic/detail/openmp.hpp"
#include "dsrsic/detail/stages.hpp"

namespace dsrsic::detail {

namespace {
// Grid points between two polls of one thread (each point costs M K' multiply-adds, >= ~1 us).
constexpr long long kPollSlab = 64;
}  // namespace

std::array<int, 4> search_4d(const TimeAxis& axis, const SteeringTables& steering, const RadialTables& radial,
                             const CMatrix& r) {
  const long long nth = static_cast<long long>(steering.s_grid.size());
  const long long nw = static_cast<long long>(steering.w_grid.size());
  const long long nv = static_cast<long long>(radial.v_grid.size());
  const long long na = static_cast<long long>(radial.a_grid.size());
  const long long total = nth * nw * nv * na;
  std::vector<double> best_val(axis.n_threads, -1.0);
  std::vector<long long> best_idx(axis.n_threads, 0);
  RegionInterrupt stop;
#pragma omp parallel num_threads(axis.n_threads)
  {
    int tid = 0;
#ifdef _OPENMP
    tid = omp_get_thread_num();
#endif
    long long since_poll = 0;
    bool stopped = false;
#pragma omp for schedule(static)
    for (long long flat = 0; flat < total; ++flat) {
      if (stopped) continue;
      if (++since_poll == kPollSlab) {
        since_poll = 0;
        if ((stopped = stop.poll())) continue;
      }
      const int ia = static_cast<int>(flat % na);
      const int iv = static_cast<int>((flat / na) % nv);
      const int iw = static_cast<int>((flat / (na * nv)) % nw);
      const int ith = static_cast<int>(flat / (na * nv * nw));
      // literal on-the-fly atom, one phasor recurrence per sensor row
      const Params u = {steering.s_grid[ith], steering.w_grid[iw], radial.v_grid[iv], radial.a_grid[ia]};
      std::complex<double> c = 0.0;
      for (int m = 0; m < axis.n_sensors; ++m) c += dot_phasor(r.row(m).data(), axis.n_work, axis.phase(u, m));
      const double p = std::norm(c);
      if (p > best_val[tid]) {
        best_val[tid] = p;
        best_idx[tid] = flat;
      }
    }
  }
  stop.rethrow();
  double v = -1.0;
  long long flat = 0;
  for (int t = 0; t < axis.n_threads; ++t)
    if (best_val[t] > v || (best_val[t] == v && best_idx[t] < flat)) {
      v = best_val[t];
      flat = best_idx[t];
    }
  return {static_cast<int>(flat / (na * nv * nw)), static_cast<int>((flat / (na * nv)) % nw),
          static_cast<int>((flat / na) % nv), static_cast<int>(flat % na)};
}

}  // namespace dsrsic::detail
