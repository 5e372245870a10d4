// OpenMP shims so that a build without OpenMP compiles and runs serially.
#pragma once

#ifdef _OPENMP
#include <omp.h>
#endif

namespace dsrsic::detail {

/// Number of threads for a parallel region: n > 0 as given, 0 = the OpenMP default (1 without OpenMP).
inline int resolve_threads(int n) {
#ifdef _OPENMP
  return n > 0 ? n : omp_get_max_threads();
#else
  (void)n;
  return 1;
#endif
}

}  // namespace dsrsic::detail
