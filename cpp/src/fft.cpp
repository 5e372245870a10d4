// FFT plan (Stockham radix 4/2/3/5 + Bluestein) and chirp-z transform, see dsrsic/detail/fft.hpp.
//
// Data are handled as interleaved (re, im) arrays of T and every complex product is written out in real
// arithmetic: std::complex<T>::operator* goes through __muldc3 (NaN/Inf handling) otherwise, and the plain
// form lets the compiler vectorise the unit-stride loop over the stride index q of a pass.
#include "dsrsic/detail/fft.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "dsrsic/detail/check.hpp"
#include "dsrsic/detail/multiversion.hpp"

namespace dsrsic::detail {

namespace {

using Index = std::ptrdiff_t;

// ---------------------------------------------------------------------------------------------------------
// Lane vectors: four sequences transformed side by side (FftPlan::forward_lanes / inverse_lanes), one value
// of each sequence per lane. With the GCC/Clang vector extension a vector of four T with the alignment of
// T (any T buffer can hold lane data; loads are unaligned), else a struct with the same element-wise
// operations. ScalarOf<V> is the element type: butterfly constants and twiddles stay scalars, broadcast
// into the lanes by the products.
// ---------------------------------------------------------------------------------------------------------
template <class T>
struct ScalarOf {
  using type = T;
};

#ifdef DSRSIC_HAVE_VECTOR_EXT
// The vector is wrapped in a struct: attributes of a vector typedef (the alignment of T) are dropped where
// the type is a template argument.
typedef double LaneVecD __attribute__((vector_size(32), aligned(8)));
typedef float LaneVecF __attribute__((vector_size(16), aligned(4)));
#define DSRSIC_FFT_LANE(Name, S, V)                                                                            \
  struct __attribute__((may_alias)) Name {                                                                   \
    V v;                                                                                                       \
  };                                                                                                           \
  DSRSIC_ALWAYS_INLINE Name operator+(Name a, Name b) { return {a.v + b.v}; }                                  \
  DSRSIC_ALWAYS_INLINE Name operator-(Name a, Name b) { return {a.v - b.v}; }                                  \
  DSRSIC_ALWAYS_INLINE Name operator*(Name a, Name b) { return {a.v * b.v}; }                                  \
  DSRSIC_ALWAYS_INLINE Name operator-(Name a) { return {-a.v}; }                                               \
  DSRSIC_ALWAYS_INLINE Name operator*(S s, Name a) { return {s * a.v}; }                                       \
  DSRSIC_ALWAYS_INLINE Name operator*(Name a, S s) { return {a.v * s}; }                                       \
  template <>                                                                                                  \
  struct ScalarOf<Name> {                                                                                      \
    using type = S;                                                                                            \
  };
DSRSIC_FFT_LANE(LaneD, double, LaneVecD)
DSRSIC_FFT_LANE(LaneF, float, LaneVecF)
#undef DSRSIC_FFT_LANE
template <class T>
struct LaneOf;
template <>
struct LaneOf<double> {
  using type = LaneD;
};
template <>
struct LaneOf<float> {
  using type = LaneF;
};
#else
template <class T>
struct Lane4 {
  T v[4];
};
template <class T>
inline Lane4<T> operator+(const Lane4<T>& a, const Lane4<T>& b) {
  return {{a.v[0] + b.v[0], a.v[1] + b.v[1], a.v[2] + b.v[2], a.v[3] + b.v[3]}};
}
template <class T>
inline Lane4<T> operator-(const Lane4<T>& a, const Lane4<T>& b) {
  return {{a.v[0] - b.v[0], a.v[1] - b.v[1], a.v[2] - b.v[2], a.v[3] - b.v[3]}};
}
template <class T>
inline Lane4<T> operator*(const Lane4<T>& a, const Lane4<T>& b) {
  return {{a.v[0] * b.v[0], a.v[1] * b.v[1], a.v[2] * b.v[2], a.v[3] * b.v[3]}};
}
template <class T>
inline Lane4<T> operator-(const Lane4<T>& a) {
  return {{-a.v[0], -a.v[1], -a.v[2], -a.v[3]}};
}
template <class T>
inline Lane4<T> operator*(T s, const Lane4<T>& a) {
  return {{s * a.v[0], s * a.v[1], s * a.v[2], s * a.v[3]}};
}
template <class T>
inline Lane4<T> operator*(const Lane4<T>& a, T s) {
  return {{a.v[0] * s, a.v[1] * s, a.v[2] * s, a.v[3] * s}};
}
template <class T>
struct ScalarOf<Lane4<T>> {
  using type = T;
};
template <class T>
struct LaneOf {
  using type = Lane4<T>;
};
#endif

// ---------------------------------------------------------------------------------------------------------
// Butterflies: b_k = sum_{j<P} a_j exp(-+2 pi i j k / P) (minus sign forward, plus sign for Inv).
// ---------------------------------------------------------------------------------------------------------
template <class T, int P, bool Inv>
struct Butterfly;

template <class T, bool Inv>
struct Butterfly<T, 2, Inv> {
  static DSRSIC_ALWAYS_INLINE void run(const T* ar, const T* ai, T* br, T* bi) {
    br[0] = ar[0] + ar[1];
    bi[0] = ai[0] + ai[1];
    br[1] = ar[0] - ar[1];
    bi[1] = ai[0] - ai[1];
  }
};

template <class T, bool Inv>
struct Butterfly<T, 3, Inv> {
  static DSRSIC_ALWAYS_INLINE void run(const T* ar, const T* ai, T* br, T* bi) {
    using S = typename ScalarOf<T>::type;
    constexpr S s = S(0.86602540378443864676);  // sin(2 pi / 3)
    const T tr = ar[1] + ar[2], ti = ai[1] + ai[2];
    const T dr = ar[1] - ar[2], di = ai[1] - ai[2];
    const T mr = ar[0] - S(0.5) * tr, mi = ai[0] - S(0.5) * ti;
    br[0] = ar[0] + tr;
    bi[0] = ai[0] + ti;
    // forward: b1 = m - i s d, b2 = m + i s d
    const T er = Inv ? -s * di : s * di, ei = Inv ? s * dr : -s * dr;  // (-+ i s) d
    br[1] = mr + er;
    bi[1] = mi + ei;
    br[2] = mr - er;
    bi[2] = mi - ei;
  }
};

template <class T, bool Inv>
struct Butterfly<T, 4, Inv> {
  static DSRSIC_ALWAYS_INLINE void run(const T* ar, const T* ai, T* br, T* bi) {
    const T t0r = ar[0] + ar[2], t0i = ai[0] + ai[2];
    const T t1r = ar[0] - ar[2], t1i = ai[0] - ai[2];
    const T t2r = ar[1] + ar[3], t2i = ai[1] + ai[3];
    const T dr = ar[1] - ar[3], di = ai[1] - ai[3];
    const T t3r = Inv ? -di : di, t3i = Inv ? dr : -dr;  // (-+ i) d
    br[0] = t0r + t2r;
    bi[0] = t0i + t2i;
    br[1] = t1r + t3r;
    bi[1] = t1i + t3i;
    br[2] = t0r - t2r;
    bi[2] = t0i - t2i;
    br[3] = t1r - t3r;
    bi[3] = t1i - t3i;
  }
};

template <class T, bool Inv>
struct Butterfly<T, 5, Inv> {
  static DSRSIC_ALWAYS_INLINE void run(const T* ar, const T* ai, T* br, T* bi) {
    using S = typename ScalarOf<T>::type;
    constexpr S c1 = S(0.30901699437494742410);   // cos(2 pi / 5)
    constexpr S c2 = S(-0.80901699437494742410);  // cos(4 pi / 5)
    constexpr S s1 = S(0.95105651629515357212);   // sin(2 pi / 5)
    constexpr S s2 = S(0.58778525229247312917);   // sin(4 pi / 5)
    const T t1r = ar[1] + ar[4], t1i = ai[1] + ai[4];
    const T t2r = ar[2] + ar[3], t2i = ai[2] + ai[3];
    const T d1r = ar[1] - ar[4], d1i = ai[1] - ai[4];
    const T d2r = ar[2] - ar[3], d2i = ai[2] - ai[3];
    br[0] = ar[0] + t1r + t2r;
    bi[0] = ai[0] + t1i + t2i;
    const T m1r = ar[0] + c1 * t1r + c2 * t2r, m1i = ai[0] + c1 * t1i + c2 * t2i;
    const T m2r = ar[0] + c2 * t1r + c1 * t2r, m2i = ai[0] + c2 * t1i + c1 * t2i;
    const T e1r = s1 * d1r + s2 * d2r, e1i = s1 * d1i + s2 * d2i;
    const T e2r = s2 * d1r - s1 * d2r, e2i = s2 * d1i - s1 * d2i;
    // forward: b1 = m1 - i e1, b4 = m1 + i e1, b2 = m2 - i e2, b3 = m2 + i e2
    const T f1r = Inv ? -e1i : e1i, f1i = Inv ? e1r : -e1r;
    const T f2r = Inv ? -e2i : e2i, f2i = Inv ? e2r : -e2r;
    br[1] = m1r + f1r;
    bi[1] = m1i + f1i;
    br[4] = m1r - f1r;
    bi[4] = m1i - f1i;
    br[2] = m2r + f2r;
    bi[2] = m2i + f2i;
    br[3] = m2r - f2r;
    bi[3] = m2i - f2i;
  }
};

// ---------------------------------------------------------------------------------------------------------
// One Stockham pass (decimation in frequency) of radix P on a sequence of current length n_cur = P m seen
// at stride s (n = n_cur s):
//   a_j = x[q + s (p + j m)],  b = butterfly(a),  y[q + s (P p + k)] = b_k w^{k p},  w = exp(-+2 pi i / n_cur)
// for p < m, q < s; tw holds w^{k p} at tw[2 ((P - 1) p + k - 1)] (forward sign; conjugated for Inv).
// The inner loop runs over q with unit stride. m == 1 (the last pass) has no twiddles. T is a real type or
// a lane vector (x, y then hold a re vector and an im vector per value); the twiddles are scalars.
// ---------------------------------------------------------------------------------------------------------
template <class T, int P, bool Inv, bool Twiddle>
DSRSIC_ALWAYS_INLINE void pass(int m, int s, const typename ScalarOf<T>::type* __restrict tw, const T* __restrict x,
                               T* __restrict y) {
  const Index sm = static_cast<Index>(s) * m;
  for (int p = 0; p < m; ++p) {
    typename ScalarOf<T>::type wr[P], wi[P];
    if (Twiddle) {
      for (int k = 1; k < P; ++k) {
        wr[k] = tw[2 * ((P - 1) * p + k - 1)];
        wi[k] = Inv ? -tw[2 * ((P - 1) * p + k - 1) + 1] : tw[2 * ((P - 1) * p + k - 1) + 1];
      }
    }
    const T* __restrict xp = x + 2 * static_cast<Index>(s) * p;
    T* __restrict yp = y + 2 * static_cast<Index>(s) * P * p;
    for (int q = 0; q < s; ++q) {
      T ar[P], ai[P], br[P], bi[P];
      for (int j = 0; j < P; ++j) {
        ar[j] = xp[2 * (q + j * sm)];
        ai[j] = xp[2 * (q + j * sm) + 1];
      }
      Butterfly<T, P, Inv>::run(ar, ai, br, bi);
      yp[2 * q] = br[0];
      yp[2 * q + 1] = bi[0];
      for (int k = 1; k < P; ++k) {
        const Index o = 2 * (q + static_cast<Index>(k) * s);
        if (Twiddle) {
          yp[o] = br[k] * wr[k] - bi[k] * wi[k];
          yp[o + 1] = br[k] * wi[k] + bi[k] * wr[k];
        } else {
          yp[o] = br[k];
          yp[o + 1] = bi[k];
        }
      }
    }
  }
}

template <class T, int P, bool Inv>
DSRSIC_ALWAYS_INLINE void pass_any(int m, int s, const typename ScalarOf<T>::type* tw, const T* x, T* y) {
  if (m == 1)
    pass<T, P, Inv, false>(m, s, tw, x, y);
  else
    pass<T, P, Inv, true>(m, s, tw, x, y);
}

template <class T, bool Inv>
DSRSIC_ALWAYS_INLINE void run_pass(int radix, int m, int s, const typename ScalarOf<T>::type* tw, const T* x, T* y) {
  switch (radix) {
    case 4: pass_any<T, 4, Inv>(m, s, tw, x, y); break;
    case 2: pass_any<T, 2, Inv>(m, s, tw, x, y); break;
    case 3: pass_any<T, 3, Inv>(m, s, tw, x, y); break;
    default: pass_any<T, 5, Inv>(m, s, tw, x, y); break;
  }
}

// The cloned entry points (baseline + AVX2/FMA), one per precision and direction.
DSRSIC_TARGET_CLONES void pass_fwd_d(int r, int m, int s, const double* tw, const double* x, double* y) {
  run_pass<double, false>(r, m, s, tw, x, y);
}
DSRSIC_TARGET_CLONES void pass_inv_d(int r, int m, int s, const double* tw, const double* x, double* y) {
  run_pass<double, true>(r, m, s, tw, x, y);
}
DSRSIC_TARGET_CLONES void pass_fwd_f(int r, int m, int s, const float* tw, const float* x, float* y) {
  run_pass<float, false>(r, m, s, tw, x, y);
}
DSRSIC_TARGET_CLONES void pass_inv_f(int r, int m, int s, const float* tw, const float* x, float* y) {
  run_pass<float, true>(r, m, s, tw, x, y);
}

// The same on lane data (4 sequences; x, y hold 8 values of T per element).
template <class T, bool Inv>
DSRSIC_ALWAYS_INLINE void run_lane_pass(int r, int m, int s, const T* tw, const T* x, T* y) {
  using L = typename LaneOf<T>::type;
  run_pass<L, Inv>(r, m, s, tw, reinterpret_cast<const L*>(x), reinterpret_cast<L*>(y));
}
DSRSIC_TARGET_CLONES void lane_pass_fwd_d(int r, int m, int s, const double* tw, const double* x, double* y) {
  run_lane_pass<double, false>(r, m, s, tw, x, y);
}
DSRSIC_TARGET_CLONES void lane_pass_inv_d(int r, int m, int s, const double* tw, const double* x, double* y) {
  run_lane_pass<double, true>(r, m, s, tw, x, y);
}
DSRSIC_TARGET_CLONES void lane_pass_fwd_f(int r, int m, int s, const float* tw, const float* x, float* y) {
  run_lane_pass<float, false>(r, m, s, tw, x, y);
}
DSRSIC_TARGET_CLONES void lane_pass_inv_f(int r, int m, int s, const float* tw, const float* x, float* y) {
  run_lane_pass<float, true>(r, m, s, tw, x, y);
}
inline void run_lane_pass_t(bool inv, int r, int m, int s, const double* tw, const double* x, double* y) {
  inv ? lane_pass_inv_d(r, m, s, tw, x, y) : lane_pass_fwd_d(r, m, s, tw, x, y);
}
inline void run_lane_pass_t(bool inv, int r, int m, int s, const float* tw, const float* x, float* y) {
  inv ? lane_pass_inv_f(r, m, s, tw, x, y) : lane_pass_fwd_f(r, m, s, tw, x, y);
}

inline void run_pass_t(bool inv, int r, int m, int s, const double* tw, const double* x, double* y) {
  inv ? pass_inv_d(r, m, s, tw, x, y) : pass_fwd_d(r, m, s, tw, x, y);
}
inline void run_pass_t(bool inv, int r, int m, int s, const float* tw, const float* x, float* y) {
  inv ? pass_inv_f(r, m, s, tw, x, y) : pass_fwd_f(r, m, s, tw, x, y);
}

// out[i] = a[i] * b[i] (complex, interleaved), i < n.
template <class T>
void mul_pointwise(const std::complex<T>* a, const std::complex<T>* b, std::complex<T>* out, int n) {
  const T* pa = reinterpret_cast<const T*>(a);
  const T* pb = reinterpret_cast<const T*>(b);
  T* po = reinterpret_cast<T*>(out);
  for (Index i = 0; i < n; ++i) {
    const T ar = pa[2 * i], ai = pa[2 * i + 1], br = pb[2 * i], bi = pb[2 * i + 1];
    po[2 * i] = ar * br - ai * bi;
    po[2 * i + 1] = ar * bi + ai * br;
  }
}

// exp(i pi f) for a phase given in units of pi (|f| <= 1 after reduction), evaluated in long double.
std::complex<long double> expi_pi(double f) {
  const long double a = 3.14159265358979323846264338327950288L * static_cast<long double>(f);
  return {std::cos(a), std::sin(a)};
}

// (a * b) mod 2 in [-1, 1), exactly up to the final rounding: the product is split error-free
// (hi + lo = a b, lo by fma) and hi is reduced by fmod, which is exact.
double mul_mod2(double a, double b) {
  const double hi = a * b;
  const double lo = std::fma(a, b, -hi);
  double f = std::fmod(hi, 2.0) + lo;
  f -= 2.0 * std::nearbyint(0.5 * f);
  return f;
}

// f mod 2 in [-1, 1).
double mod2(double f) {
  f = std::fmod(f, 2.0);
  return f - 2.0 * std::nearbyint(0.5 * f);
}

// Smallest 2^a 3^b 5^c >= x (x >= 1).
std::int64_t next_smooth(std::int64_t x) {
  std::int64_t best = 1;
  while (best < x) best *= 2;  // a power of two is always a candidate
  for (std::int64_t p5 = 1; p5 < best; p5 *= 5)
    for (std::int64_t p35 = p5; p35 < best; p35 *= 3) {
      std::int64_t v = p35;
      while (v < x) v *= 2;
      best = std::min(best, v);
    }
  return best;
}

bool is_smooth(int n) {
  for (int p : {2, 3, 5})
    while (n % p == 0) n /= p;
  return n == 1;
}

template <class T>
std::complex<T>* thread_scratch(int size) {
  thread_local std::vector<std::complex<T>> buf;
  if (static_cast<int>(buf.size()) < size) buf.resize(static_cast<std::size_t>(size));
  return buf.data();
}

}  // namespace

// -------------------------------------------------------------------------------------------------------------
// FftPlan
// -------------------------------------------------------------------------------------------------------------
template <class T>
FftPlan<T>::FftPlan(int n) : n_(n) {
  DSRSIC_CHECK(n >= 1 && n <= kMaxFftLength, "FftPlan: n (transform length) must be in [1, ", kMaxFftLength,
               "], got ", n);
  int len = n;
  if (!is_smooth(n)) {
    conv_len_ = static_cast<int>(next_smooth(2 * static_cast<std::int64_t>(n) - 1));
    len = conv_len_;
  }
  // Factorisation of the direct length: radix 4 as long as possible, then 2, 3, 5.
  std::vector<int> radices;
  int r = len;
  while (r % 4 == 0) radices.push_back(4), r /= 4;
  while (r % 2 == 0) radices.push_back(2), r /= 2;
  while (r % 3 == 0) radices.push_back(3), r /= 3;
  while (r % 5 == 0) radices.push_back(5), r /= 5;
  int stride = 1;
  std::size_t n_tw = 0;
  for (int p : radices) {
    const int n_cur = len / stride;
    stages_.push_back({p, n_cur / p, stride, static_cast<int>(n_tw)});
    n_tw += static_cast<std::size_t>(p - 1) * (n_cur / p);
    stride *= p;
  }
  twiddles_.resize(n_tw);
  for (const Stage& st : stages_) {
    const int n_cur = st.radix * st.m;
    for (int p = 0; p < st.m; ++p)
      for (int k = 1; k < st.radix; ++k) {
        // exp(-2 pi i k p / n_cur) = exp(i pi f), f = -2 (k p) / n_cur, k p < n_cur exact
        const std::int64_t kp = static_cast<std::int64_t>(k) * p;
        const long double a = -6.28318530717958647692528676655900577L * static_cast<long double>(kp) / n_cur;
        twiddles_[st.tw + static_cast<std::size_t>(st.radix - 1) * p + (k - 1)] =
            Complex(static_cast<T>(std::cos(a)), static_cast<T>(std::sin(a)));
      }
  }
  if (conv_len_ > 0) {
    const int L = conv_len_;
    chirp_.resize(n);
    for (int j = 0; j < n; ++j) {
      // exp(-i pi j^2 / n): j^2 mod 2n exactly in integers
      const std::int64_t j2 = (static_cast<std::int64_t>(j) * j) % (2 * static_cast<std::int64_t>(n));
      const std::complex<long double> c = expi_pi(-static_cast<double>(j2) / n);
      chirp_[j] = Complex(static_cast<T>(c.real()), static_cast<T>(c.imag()));
    }
    // b[t] = conj(chirp[|t|]) / L on t = -(n-1) .. n-1, circularly; kernel = DFT_L(b)
    std::vector<Complex> b(static_cast<std::size_t>(L), Complex(0, 0));
    for (int j = 0; j < n; ++j) {
      const Complex v = std::conj(chirp_[j]) / static_cast<T>(L);
      b[j] = v;
      if (j > 0) b[L - j] = v;
    }
    kernel_.resize(L);
    std::vector<Complex> tmp(static_cast<std::size_t>(L));
    stockham(b.data(), kernel_.data(), tmp.data(), false);
    scratch_size_ = 2 * L;
  } else {
    scratch_size_ = n;
  }
}

template <class T>
void FftPlan<T>::stockham(const Complex* in, Complex* out, Complex* scratch, bool inv) const {
  const int len = conv_len_ > 0 ? conv_len_ : n_;
  const int n_st = static_cast<int>(stages_.size());
  if (n_st == 0) {  // len == 1
    if (out != in) out[0] = in[0];
    return;
  }
  const Complex* src = in;
  if (in == out && n_st % 2 == 1) {  // the first pass must not write where it reads
    std::copy(in, in + len, scratch);
    src = scratch;
  }
  for (int i = 0; i < n_st; ++i) {
    const Stage& st = stages_[i];
    Complex* dst = ((n_st - 1 - i) % 2 == 0) ? out : scratch;  // the last pass lands in out
    run_pass_t(inv, st.radix, st.m, st.stride, reinterpret_cast<const T*>(twiddles_.data() + st.tw),
               reinterpret_cast<const T*>(src), reinterpret_cast<T*>(dst));
    src = dst;
  }
}

template <class T>
void FftPlan<T>::bluestein(const Complex* in, Complex* out, Complex* scratch, bool inv) const {
  // inverse DFT(x) = conj(forward DFT(conj x)): the conjugations ride on the chirp products.
  const int n = n_, L = conv_len_;
  Complex* buf = scratch;
  Complex* work = scratch + L;
  for (int j = 0; j < n; ++j) buf[j] = (inv ? std::conj(in[j]) : in[j]);
  mul_pointwise(buf, chirp_.data(), buf, n);
  std::fill(buf + n, buf + L, Complex(0, 0));
  stockham(buf, buf, work, false);
  mul_pointwise(buf, kernel_.data(), buf, L);
  stockham(buf, buf, work, true);
  mul_pointwise(buf, chirp_.data(), out, n);
  if (inv)
    for (int k = 0; k < n; ++k) out[k] = std::conj(out[k]);
}

template <class T>
void FftPlan<T>::transform(const Complex* in, Complex* out, Complex* scratch, bool inv) const {
  if (conv_len_ > 0)
    bluestein(in, out, scratch, inv);
  else
    stockham(in, out, scratch, inv);
}

template <class T>
void FftPlan<T>::forward(const Complex* in, Complex* out, Complex* scratch) const {
  transform(in, out, scratch, false);
}

template <class T>
void FftPlan<T>::inverse(const Complex* in, Complex* out, Complex* scratch, FftScale scale) const {
  transform(in, out, scratch, true);
  if (scale == FftScale::ByLength) {
    const T s = T(1) / static_cast<T>(n_);
    T* o = reinterpret_cast<T*>(out);
    for (Index i = 0; i < 2 * static_cast<Index>(n_); ++i) o[i] *= s;
  }
}

template <class T>
void FftPlan<T>::forward(const Complex* in, Complex* out) const {
  forward(in, out, thread_scratch<T>(scratch_size_));
}

template <class T>
void FftPlan<T>::inverse(const Complex* in, Complex* out, FftScale scale) const {
  inverse(in, out, thread_scratch<T>(scratch_size_), scale);
}

template <class T>
int FftPlan<T>::lanes_scratch_size() const {
  // direct path: one lane buffer of n values; Bluestein: two single sequences and their scratch
  return conv_len_ > 0 ? 4 * n_ + 2 * scratch_size_ : 2 * kFftLanes * n_;
}

template <class T>
void FftPlan<T>::lanes_transform(const T* in, T* out, T* scratch, bool inv) const {
  constexpr int W = 2 * kFftLanes;  // values of T per element
  if (conv_len_ > 0) {
    Complex* a = reinterpret_cast<Complex*>(scratch);
    Complex* b = a + n_;
    Complex* work = b + n_;
    for (int l = 0; l < kFftLanes; ++l) {  // lane l is read whole before it is written (in == out)
      for (Index j = 0; j < n_; ++j) a[j] = Complex(in[W * j + l], in[W * j + kFftLanes + l]);
      bluestein(a, b, work, inv);
      for (Index j = 0; j < n_; ++j) {
        out[W * j + l] = b[j].real();
        out[W * j + kFftLanes + l] = b[j].imag();
      }
    }
    return;
  }
  const int n_st = static_cast<int>(stages_.size());
  if (n_st == 0) {  // n == 1
    if (out != in) std::copy(in, in + W, out);
    return;
  }
  const T* src = in;
  if (in == out && n_st % 2 == 1) {  // the first pass must not write where it reads
    std::copy(in, in + W * static_cast<Index>(n_), scratch);
    src = scratch;
  }
  for (int i = 0; i < n_st; ++i) {
    const Stage& st = stages_[i];
    T* dst = ((n_st - 1 - i) % 2 == 0) ? out : scratch;  // the last pass lands in out
    run_lane_pass_t(inv, st.radix, st.m, st.stride, reinterpret_cast<const T*>(twiddles_.data() + st.tw), src, dst);
    src = dst;
  }
}

template <class T>
void FftPlan<T>::forward_lanes(const T* in, T* out, T* scratch) const {
  lanes_transform(in, out, scratch, false);
}

template <class T>
void FftPlan<T>::inverse_lanes(const T* in, T* out, T* scratch, FftScale scale) const {
  lanes_transform(in, out, scratch, true);
  if (scale == FftScale::ByLength) {
    const T s = T(1) / static_cast<T>(n_);
    for (Index i = 0; i < 2 * kFftLanes * static_cast<Index>(n_); ++i) out[i] *= s;
  }
}

namespace {
template <class T>
T* thread_lane_scratch(int size) {
  thread_local std::vector<T> buf;
  if (static_cast<int>(buf.size()) < size) buf.resize(static_cast<std::size_t>(size));
  return buf.data();
}
}  // namespace

template <class T>
void FftPlan<T>::forward_lanes(const T* in, T* out) const {
  forward_lanes(in, out, thread_lane_scratch<T>(lanes_scratch_size()));
}

template <class T>
void FftPlan<T>::inverse_lanes(const T* in, T* out, FftScale scale) const {
  inverse_lanes(in, out, thread_lane_scratch<T>(lanes_scratch_size()), scale);
}

// -------------------------------------------------------------------------------------------------------------
// ChirpZ
// -------------------------------------------------------------------------------------------------------------
namespace {

int chirpz_length(int n_in, int n_out, double f0, double df) {
  DSRSIC_CHECK(n_in >= 1, "ChirpZ: n_in (input length N) must be >= 1, got ", n_in);
  DSRSIC_CHECK(n_out >= 1, "ChirpZ: n_out (number of output points M) must be >= 1, got ", n_out);
  const std::int64_t conv = static_cast<std::int64_t>(n_in) + n_out - 1;
  DSRSIC_CHECK(conv <= kMaxFftLength, "ChirpZ: n_in + n_out - 1 (convolution length) must be <= ", kMaxFftLength,
               ", got ", conv, " (n_in = ", n_in, ", n_out = ", n_out, ")");
  DSRSIC_CHECK(std::isfinite(f0), "ChirpZ: f0 (first frequency, cycles/sample) must be finite, got ", f0);
  DSRSIC_CHECK(std::isfinite(df), "ChirpZ: df (frequency step, cycles/sample) must be finite, got ", df);
  return static_cast<int>(next_smooth(conv));
}

}  // namespace

template <class T>
ChirpZ<T>::ChirpZ(int n_in, int n_out, double f0, double df)
    : n_in_(n_in), n_out_(n_out), fft_(chirpz_length(n_in, n_out, f0, df)) {
  const int L = fft_.size();
  // X_k depends on f0 mod 1; c_t = exp(-i pi df t^2) on df mod 2 (t^2 integer): reduce both exactly.
  const double f0r = std::fmod(f0, 1.0), dfr = std::fmod(df, 2.0);
  auto chirp = [dfr](std::int64_t t) {  // phase of c_t in units of pi: -df t^2 (t^2 < 2^53 exact)
    return -mul_mod2(dfr, static_cast<double>(t * t));
  };
  auto to_t = [](std::complex<long double> c) {
    return Complex(static_cast<T>(c.real()), static_cast<T>(c.imag()));
  };
  pre_.resize(n_in);
  for (int n = 0; n < n_in; ++n)  // A^{-n} c_n: phase -2 f0 n - df n^2 (units of pi)
    pre_[n] = to_t(expi_pi(mod2(chirp(n) - mul_mod2(2.0 * f0r, static_cast<double>(n)))));
  post_.resize(n_out);
  for (int k = 0; k < n_out; ++k) post_[k] = to_t(expi_pi(chirp(k)));
  // v_t = conj(c_t) / L at t = 0 .. M-1 and at L + t for t = -(N-1) .. -1 (no overlap: L >= N + M - 1)
  std::vector<Complex> v(static_cast<std::size_t>(L), Complex(0, 0));
  const T inv_l = T(1) / static_cast<T>(L);
  for (int t = 0; t < n_out; ++t) v[t] = to_t(expi_pi(-chirp(t))) * inv_l;
  for (int t = 1; t < n_in; ++t) v[L - t] = to_t(expi_pi(-chirp(t))) * inv_l;
  kernel_.resize(L);
  std::vector<Complex> work(static_cast<std::size_t>(fft_.scratch_size()));
  fft_.forward(v.data(), kernel_.data(), work.data());
  scratch_size_ = L + fft_.scratch_size();
}

template <class T>
void ChirpZ<T>::apply(const Complex* in, Complex* out, Complex* scratch) const {
  const int L = fft_.size();
  Complex* buf = scratch;
  Complex* work = scratch + L;
  mul_pointwise(in, pre_.data(), buf, n_in_);
  std::fill(buf + n_in_, buf + L, Complex(0, 0));
  fft_.forward(buf, buf, work);
  mul_pointwise(buf, kernel_.data(), buf, L);
  fft_.inverse(buf, buf, work, FftScale::Unscaled);
  mul_pointwise(buf, post_.data(), out, n_out_);
}

template <class T>
void ChirpZ<T>::apply(const Complex* in, Complex* out) const {
  apply(in, out, thread_scratch<T>(scratch_size_));
}

template class FftPlan<float>;
template class FftPlan<double>;
template class ChirpZ<float>;
template class ChirpZ<double>;

}  // namespace dsrsic::detail
