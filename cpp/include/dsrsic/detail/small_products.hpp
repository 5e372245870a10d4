// Small dense complex products of Steps 1 and 2 (a few dozen rows): the beamforming of the Step-1 map
// (Eq. 20: beam_conj * stream), the map-update series (B += alpha G F, docs/algorithm.md section 4) and the
// sensor sums of Step 2 (Eq. 29: Q[m] = sum_j X_c[m, j] e_j). Eigen's products run these sizes one complex
// number per SSE2 register in the portable build; these loops work on two complex numbers per four-lane
// vector (detail/simd4.hpp, AVX2 in the x86-64-v3 clone) and sum in a fixed order, so their results do not
// depend on the thread count (the x86-64-v3 clone fuses multiply-adds: its last bits may differ from the
// portable clone's).
#pragma once

#include "dsrsic/types.hpp"

namespace dsrsic::detail {

/// out = a x for row-major a (n x M), x (M x L), out (n x L): out(b, j) = sum_m a(b, m) x(m, j), the real
/// and imaginary parts of a(b, m) x(m, j) summed separately over m = 0, 1, ... in order (out is resized).
void combine_rows(const CMatrix& a, const CMatrix& x, CMatrix& out);

/// b += g (alpha f) for column-major b (n x cols), g (n x nk), f (nk x cols) (the map-update series:
/// B[ka] += alpha G F[ka]), by caxpy column by column; per element of b the nk terms are added in order.
void rank_update(const Eigen::MatrixXcd& g, const Eigen::MatrixXcd& f, cdouble alpha, Eigen::MatrixXcd& b);

/// y[i] += c x[i] for i < n.
void caxpy(int n, cdouble c, const cdouble* x, cdouble* y);

/// sum_{j<n} x[j] y[j] (no conjugation), accumulated in eight fixed partial sums (lanes of two vectors).
cdouble dotu(int n, const cdouble* x, const cdouble* y);

}  // namespace dsrsic::detail
