// Step 3 (paper Eqs. 30, 31): LS amplitude and successive interference cancellation,
//   alpha_work = <A(u), R>_F / (M K'),   R <- R - alpha_work A(u),
// so that ||R||^2 drops by |<A, R>|^2 / (M K') (the atom has unit-modulus entries).
#include "dsrsic/detail/atom_kernel.hpp"
#include "dsrsic/detail/stages.hpp"

namespace dsrsic::detail {

double cancel(const Plan& plan, CMatrix& r, const Params& u, std::complex<double> alpha_work) {
  return atom_add(plan, r, u, -alpha_work);
}

}  // namespace dsrsic::detail
