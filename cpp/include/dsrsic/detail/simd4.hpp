// A four-lane double vector for the hot kernels (dsrsic/detail/atom_kernel.hpp): the GCC/Clang vector
// extension where it exists (one ymm register in an AVX2 clone, two xmm otherwise), else a plain struct
// with the same element-wise operations in the same order, so that both give the same results.
//
// Complex data are stored interleaved (re, im, re, im, ...). lo(a, b) / hi(a, b) of two loads a = (r0, i0,
// r1, i1), b = (r2, i2, r3, i3) give the real and imaginary parts in *lane order* (r0, r2, r1, r3) /
// (i0, i2, i1, i3), i.e. lane k holds sample kLaneSample[k] of the four; applied again to split (re, im)
// vectors in lane order they give back the interleaved natural order. Tables read together with such data
// (phasors, time powers) are stored in lane order too.
#pragma once

#include <cstring>

#include "dsrsic/detail/multiversion.hpp"

// The helpers below take and return 32-byte vectors; they are always inlined, so the argument-passing ABI
// that GCC warns about (AVX vs SSE builds, -Wpsabi) never applies. The warning is emitted where they are
// called, so it stays off for the rest of the including file (only the kernel sources include this header).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

namespace dsrsic::detail::simd {

inline constexpr int kLanes = 4;  // lanes of a V4 (samples of a tile)
inline constexpr int kLaneSample[kLanes] = {0, 2, 1, 3};

#ifdef DSRSIC_HAVE_VECTOR_EXT
typedef double V4 __attribute__((vector_size(32)));
typedef long long V4i __attribute__((vector_size(32)));

DSRSIC_ALWAYS_INLINE V4 splat(double x) { return V4{x, x, x, x}; }
/// Lanes I0..I3 of the concatenation (a0, a1, a2, a3, b0, b1, b2, b3).
template <int I0, int I1, int I2, int I3>
DSRSIC_ALWAYS_INLINE V4 shuffle(V4 a, V4 b) {
#if defined(__clang__)
  return __builtin_shufflevector(a, b, I0, I1, I2, I3);
#else
  return __builtin_shuffle(a, b, V4i{I0, I1, I2, I3});
#endif
}
DSRSIC_ALWAYS_INLINE double lane(V4 a, int k) { return a[k]; }
/// Lane-wise b > a ? b : a (a where either is NaN).
DSRSIC_ALWAYS_INLINE V4 max(V4 a, V4 b) { return b > a ? b : a; }
#else
struct V4 {
  double v[4];
  double operator[](int k) const { return v[k]; }
};
inline V4 operator+(V4 a, V4 b) { return {{a.v[0] + b.v[0], a.v[1] + b.v[1], a.v[2] + b.v[2], a.v[3] + b.v[3]}}; }
inline V4 operator-(V4 a, V4 b) { return {{a.v[0] - b.v[0], a.v[1] - b.v[1], a.v[2] - b.v[2], a.v[3] - b.v[3]}}; }
inline V4 operator*(V4 a, V4 b) { return {{a.v[0] * b.v[0], a.v[1] * b.v[1], a.v[2] * b.v[2], a.v[3] * b.v[3]}}; }
inline V4& operator+=(V4& a, V4 b) { return a = a + b; }
inline V4 splat(double x) { return {{x, x, x, x}}; }
template <int I0, int I1, int I2, int I3>
inline V4 shuffle(V4 a, V4 b) {
  const auto pick = [&](int i) { return i < 4 ? a.v[i] : b.v[i - 4]; };
  return {{pick(I0), pick(I1), pick(I2), pick(I3)}};
}
inline double lane(V4 a, int k) { return a.v[k]; }
inline V4 max(V4 a, V4 b) {
  V4 r;
  for (int k = 0; k < 4; ++k) r.v[k] = b.v[k] > a.v[k] ? b.v[k] : a.v[k];
  return r;
}
#endif

DSRSIC_ALWAYS_INLINE V4 lo(V4 a, V4 b) { return shuffle<0, 4, 2, 6>(a, b); }  // lane order, see above
DSRSIC_ALWAYS_INLINE V4 hi(V4 a, V4 b) { return shuffle<1, 5, 3, 7>(a, b); }
/// (a1, a0, a3, a2): re and im of interleaved complex numbers exchanged.
DSRSIC_ALWAYS_INLINE V4 swap_pairs(V4 a) { return shuffle<1, 0, 3, 2>(a, a); }
/// (a0, a0, a2, a2) and (a1, a1, a3, a3): the real / imaginary part of each complex number in both slots.
DSRSIC_ALWAYS_INLINE V4 dup_even(V4 a) { return shuffle<0, 0, 2, 2>(a, a); }
DSRSIC_ALWAYS_INLINE V4 dup_odd(V4 a) { return shuffle<1, 1, 3, 3>(a, a); }

DSRSIC_ALWAYS_INLINE V4 load(const double* p) {
  V4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
DSRSIC_ALWAYS_INLINE void store(double* p, V4 v) { std::memcpy(p, &v, sizeof v); }
/// Lane sum in a fixed order.
DSRSIC_ALWAYS_INLINE double sum(V4 a) { return (lane(a, 0) + lane(a, 1)) + (lane(a, 2) + lane(a, 3)); }

/// One step of a four-lane phasor recurrence on split (re, im) vectors: r <- r q, then q <- q s (s the
/// same for every lane), each product written out as (a c - b d, a d + b c).
DSRSIC_ALWAYS_INLINE void phasor_step(V4& rr, V4& ri, V4& qr, V4& qi, V4 sr, V4 si) {
  const V4 nr = rr * qr - ri * qi;
  ri = rr * qi + ri * qr;
  rr = nr;
  const V4 nqr = qr * sr - qi * si;
  qi = qr * si + qi * sr;
  qr = nqr;
}

}  // namespace dsrsic::detail::simd
