// Discrete Fourier transform of any length n >= 1 (FftPlan) and the chirp-z / zoom DFT built on it (ChirpZ).
// Self-contained replacement for Eigen's unsupported Eigen::FFT (kissfft) on the Step-1 v_r search
// (docs/algorithm.md section 4; the Eq. 26 map over a v_r grid): RadialTables::fft_plan, used by
// radial_search.cpp for the Step-1 map and its series update.
//
// Convention (identical to Eigen::FFT, so a call can replace it one-for-one):
//   forward:  X[k] = sum_{j=0}^{n-1} x[j] exp(-2 pi i j k / n),   k = 0 .. n-1   (unscaled)
//   inverse:  x[j] = s * sum_{k=0}^{n-1} X[k] exp(+2 pi i j k / n), j = 0 .. n-1
// with s = 1 for FftScale::Unscaled (= Eigen::FFT with the Unscaled flag, what radial_search.cpp uses)
// and s = 1/n for FftScale::ByLength (= Eigen::FFT's default inv), so inverse(forward(x), ByLength) = x.
//
// Algorithms: n = 2^a 3^b 5^c is factored into radix-4 stages (at most one radix-2 stage) followed by
// radix-3 and radix-5 stages, each a Stockham autosort pass (no bit reversal; out-of-place between two
// buffers) with twiddles precomputed per stage and a unit-stride inner loop over the stride index; the
// passes are compiled twice (baseline and x86-64-v3 AVX2/FMA clone, dsrsic/detail/multiversion.hpp). Any
// other n goes through Bluestein's algorithm: with the chirp w_j = exp(-i pi j^2 / n),
//   X[k] = w_k sum_j (x[j] w_j) conj(w_{k-j}),
// a linear convolution evaluated by FFTs of the smallest 2^a 3^b 5^c length L >= 2n - 1.
// Rounding: relative 2-norm error of a random input measured <= 2.6e-16 (double, direct path, n <= 4096),
// <= 5.6e-16 (Bluestein, n = 4999), <= 2.8e-7 (float); tests/cpp/test_fft.cpp bounds it by 1e-15 log2(n)
// (double) and 1e-6 log2(n) (float). Timings vs Eigen::FFT: benchmarks/bench_fft.cpp.
//
// Memory and threads: a plan is immutable after construction; every const member may be called
// concurrently from any number of threads. Each transform needs scratch_size() elements of work space:
// either passed by the caller (three-argument overloads, no allocation at all) or taken from a per-thread
// buffer of the library (two-argument overloads), which grows to the largest scratch_size() that thread has
// used and is then reused: an allocation only on a thread's first call at a larger size, none afterwards.
// In-place use (in == out) is allowed; otherwise in and out must not overlap, nor overlap the scratch.
#pragma once

#include <complex>
#include <vector>

namespace dsrsic::detail {

/// Largest transform length accepted by FftPlan (and largest Bluestein length of ChirpZ): 2^22 points.
/// A Bluestein plan of this size holds ~3 * 2^23 complex values (384 MB in double); larger requests are
/// refused rather than allowed to exhaust the machine's memory.
constexpr int kMaxFftLength = 1 << 22;

/// Scaling of FftPlan::inverse (see the convention above).
enum class FftScale {
  Unscaled,  ///< s = 1   (Eigen::FFT with Flag Unscaled)
  ByLength,  ///< s = 1/n (Eigen::FFT default)
};

/// Sequences transformed side by side by FftPlan::forward_lanes / inverse_lanes.
inline constexpr int kFftLanes = 4;

/// Plan for the length-n DFT, T = float or double (explicitly instantiated in fft.cpp).
template <class T>
class FftPlan {
 public:
  using Complex = std::complex<T>;

  /// Builds twiddle tables (and, for lengths not of the form 2^a 3^b 5^c, the Bluestein chirp and its
  /// transform). n: transform length, 1 <= n <= kMaxFftLength; throws std::invalid_argument otherwise.
  explicit FftPlan(int n);

  int size() const { return n_; }                      ///< n
  int scratch_size() const { return scratch_size_; }   ///< work-space elements (Complex) per call
  bool uses_bluestein() const { return conv_len_ > 0; }  ///< n has a prime factor other than 2, 3, 5
  int bluestein_length() const { return conv_len_; }    ///< L (0 when the direct path is used)

  /// out = DFT(in) (forward, unscaled). in, out: n contiguous values; scratch: scratch_size() values.
  void forward(const Complex* in, Complex* out, Complex* scratch) const;
  /// out = s * IDFT(in) (inverse, s from `scale`). Arrays as for forward.
  void inverse(const Complex* in, Complex* out, Complex* scratch, FftScale scale = FftScale::Unscaled) const;

  /// As above with the calling thread's internal scratch buffer (see the header comment).
  void forward(const Complex* in, Complex* out) const;
  void inverse(const Complex* in, Complex* out, FftScale scale = FftScale::Unscaled) const;

  /// kFftLanes = 4 transforms side by side, in lane layout: value j of sequence l is
  /// (re, im) = (data[8 j + l], data[8 j + 4 + l]) (8 n values of T per call). Every pass runs once on
  /// four-lane vectors (one AVX2 register of double in the x86-64-v3 clone): about twice the throughput of
  /// four forward() calls (benchmarks/bench_fft.cpp). Each lane equals the one-sequence transform to
  /// rounding, not bit for bit (the compiler vectorises the one-sequence passes differently); lanes never
  /// mix, so a lane's result does not depend on what the other lanes hold. A Bluestein length runs each
  /// lane through the one-sequence path. in == out allowed, otherwise no overlap. scratch:
  /// lanes_scratch_size() values of T.
  void forward_lanes(const T* in, T* out, T* scratch) const;
  void inverse_lanes(const T* in, T* out, T* scratch, FftScale scale = FftScale::Unscaled) const;
  /// As above with the calling thread's internal lane buffer.
  void forward_lanes(const T* in, T* out) const;
  void inverse_lanes(const T* in, T* out, FftScale scale = FftScale::Unscaled) const;
  int lanes_scratch_size() const;  ///< values of T (not Complex) per *_lanes call

 private:
  struct Stage {
    int radix;   // 2, 3, 4 or 5
    int m;       // butterflies per stride index: n_cur / radix
    int stride;  // s: product of the radices of the earlier stages
    int tw;      // offset (in Complex) of this stage's (radix - 1) * m twiddles in twiddles_
  };

  void transform(const Complex* in, Complex* out, Complex* scratch, bool inv) const;
  void stockham(const Complex* in, Complex* out, Complex* scratch, bool inv) const;
  void bluestein(const Complex* in, Complex* out, Complex* scratch, bool inv) const;
  void lanes_transform(const T* in, T* out, T* scratch, bool inv) const;

  int n_ = 0;
  int scratch_size_ = 0;
  std::vector<Stage> stages_;     // direct path (n itself, or L for Bluestein)
  std::vector<Complex> twiddles_;
  // Bluestein (conv_len_ = L > 0): chirp_[j] = exp(-i pi j^2 / n), j < n; kernel_ = DFT_L(b) / L with
  // b[t] = conj(chirp_[|t|]) on the circular index range -(n-1) .. n-1.
  int conv_len_ = 0;
  std::vector<Complex> chirp_;
  std::vector<Complex> kernel_;
};

/// Chirp-z transform on the unit circle (Rabiner, Schafer & Rader 1969) of an N-point sequence at the M
/// points z_k = A W^{-k} with A = exp(2 pi i f0), W = exp(-2 pi i df):
///   X_k = sum_{n=0}^{N-1} x[n] z_k^{-n} = sum_n x[n] exp(-2 pi i (f0 + k df) n),   k = 0 .. M-1,
/// i.e. the zoom DFT X(f0 + k df) of a sampled signal (f0, df in cycles per sample; any real values: the
/// grid need not fall on DFT bins, nor cover or stay within one period). For the Step-1 map
/// sum_n y[n] exp(+i k0 v_k tau_n) over v_k = v_0 + k dv (tau_n = t0 + n dt), take
/// f0 = -k0 v_0 dt / (2 pi), df = -k0 dv dt / (2 pi) and multiply X_k by exp(+i k0 v_k t0).
/// Bluestein: with nk = (n^2 + k^2 - (k - n)^2) / 2,
///   X_k = c_k sum_n (x[n] A^{-n} c_n) conj(c_{k-n}),   c_t = exp(-i pi df t^2),
/// one linear convolution of length N + M - 1 by FFTs of the smallest 2^a 3^b 5^c length L >= N + M - 1.
/// The phases pi df t^2 and 2 pi f0 n are reduced modulo 2 pi exactly (error-free products via fma), so
/// the error stays at rounding level for any t. Cost: two L-point FFTs plus O(N + M) per call.
/// Thread safety, scratch and memory as for FftPlan.
template <class T>
class ChirpZ {
 public:
  using Complex = std::complex<T>;

  /// n_in = N >= 1, n_out = M >= 1 with N + M - 1 <= kMaxFftLength; f0, df finite [cycles/sample].
  /// Throws std::invalid_argument otherwise.
  ChirpZ(int n_in, int n_out, double f0, double df);

  int n_in() const { return n_in_; }                          ///< N
  int n_out() const { return n_out_; }                        ///< M
  int fft_length() const { return fft_.size(); }              ///< L
  int scratch_size() const { return scratch_size_; }          ///< work-space elements per call

  /// out[k] = X_k, k < M. in: N values; out: M values; scratch: scratch_size() values. in may equal out
  /// only when N == M.
  void apply(const Complex* in, Complex* out, Complex* scratch) const;
  /// As above with the calling thread's internal scratch buffer.
  void apply(const Complex* in, Complex* out) const;

 private:
  int n_in_ = 0, n_out_ = 0, scratch_size_ = 0;
  FftPlan<T> fft_;
  std::vector<Complex> pre_;     // (N): A^{-n} c_n
  std::vector<Complex> post_;    // (M): c_k
  std::vector<Complex> kernel_;  // (L): DFT_L(conj c on -(N-1) .. M-1) / L
};

extern template class FftPlan<float>;
extern template class FftPlan<double>;
extern template class ChirpZ<float>;
extern template class ChirpZ<double>;

}  // namespace dsrsic::detail
