// FftPlan / ChirpZ (dsrsic/detail/fft.hpp) against Eigen::FFT (kissfft) and against the dense product that
// Step 1 uses when the v_r grid is off the FFT bins. One process run, one thread; configurations are
// interleaved repeat by repeat and each timed sample is the mean of a batch of calls lasting >= ~0.2 ms on
// warm caches (plans and buffers built once, outside the timer); the table shows medians over the repeats.
//
// Build: cmake -S . -B build/bench -DDSRSIC_BUILD_BENCHMARKS=ON && cmake --build build/bench --target bench_fft
// Run:   build/bench/benchmarks/bench_fft [--repeats 201]
//
// Prints per length n: median time per transform of FftPlan and Eigen::FFT (double, forward), the ratio
// Eigen / FftPlan, the relative 2-norm difference of the two results; the same for float; then the
// chirp-z (N, M) cases against the precomputed M x N matrix-vector product (Eigen, what the estimator's
// fallback does), with their relative difference. Exit status 1 if any result differs by more than
// 1e-12 (double) / 1e-4 (float) relative: the timing is only reported for correct transforms.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <unsupported/Eigen/FFT>

#include "bench_common.hpp"
#include "dsrsic/detail/fft.hpp"

namespace {

using Clock = std::chrono::steady_clock;

template <class T>
std::vector<std::complex<T>> random_vector(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<std::complex<T>> x(static_cast<std::size_t>(n));
  for (auto& v : x) v = std::complex<T>(static_cast<T>(g(rng)), static_cast<T>(g(rng)));
  return x;
}

template <class T>
double rel_diff(const std::complex<T>* a, const std::complex<T>* b, int n) {
  double num = 0, den = 0;
  for (int i = 0; i < n; ++i) {
    const std::complex<double> x(a[i].real(), a[i].imag()), y(b[i].real(), b[i].imag());
    num += std::norm(x - y);
    den += std::norm(y);
  }
  return std::sqrt(num / den);
}

// Calls per timed sample so that one sample lasts >= ~0.2 ms: short samples, most of which run without
// being descheduled on a shared machine, so the median over many of them is the unloaded time.
int batch_size(const std::function<void()>& f) {
  int reps = 1;
  for (;;) {
    const auto t0 = Clock::now();
    for (int r = 0; r < reps; ++r) f();
    const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
    if (dt >= 2e-4 || reps >= (1 << 20)) return reps;
    reps *= 2;
  }
}

// Median time per call [us] of each configuration, interleaved over `repeats` samples.
std::vector<double> time_interleaved(const std::vector<std::function<void()>>& fs, int repeats) {
  std::vector<int> batch;
  for (const auto& f : fs) {
    f();  // warm-up
    batch.push_back(batch_size(f));
  }
  std::vector<std::vector<double>> samples(fs.size());
  for (int rep = 0; rep < repeats; ++rep)
    for (std::size_t c = 0; c < fs.size(); ++c) {
      const auto t0 = Clock::now();
      for (int r = 0; r < batch[c]; ++r) fs[c]();
      samples[c].push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / batch[c]);
    }
  std::vector<double> med;
  for (auto& s : samples) {
    std::nth_element(s.begin(), s.begin() + s.size() / 2, s.end());
    med.push_back(s[s.size() / 2]);
  }
  return med;
}

template <class T>
bool bench_fft(const char* label, const std::vector<int>& lengths, int repeats, double tol) {
  bool ok = true;
  std::printf("\n%s forward FFT (one thread, median of %d)\n", label, repeats);
  std::printf("%6s %10s %12s %12s %10s %10s\n", "n", "path", "FftPlan[us]", "Eigen[us]", "Eigen/ours", "rel.diff");
  for (int n : lengths) {
    const dsrsic::detail::FftPlan<T> plan(n);
    Eigen::FFT<T> eig;
    const auto x = random_vector<T>(n, 17u + static_cast<unsigned>(n));
    std::vector<std::complex<T>> a(n), b(n), scratch(plan.scratch_size());
    eig.fwd(b.data(), x.data(), n);  // builds kissfft's twiddle cache outside the timer
    const auto t = time_interleaved({[&] { plan.forward(x.data(), a.data(), scratch.data()); },
                                     [&] { eig.fwd(b.data(), x.data(), n); }},
                                    repeats);
    const double d = rel_diff(a.data(), b.data(), n);
    ok = ok && d <= tol;
    std::printf("%6d %10s %12.2f %12.2f %10.2f %10.1e%s\n", n, plan.uses_bluestein() ? "bluestein" : "stockham",
                t[0], t[1], t[1] / t[0], d, d <= tol ? "" : "  FAIL");
  }
  return ok;
}

// Four transforms side by side (FftPlan::forward_lanes, lane layout) against four forward() calls.
template <class T>
bool bench_lanes(const char* label, const std::vector<int>& lengths, int repeats, double tol) {
  bool ok = true;
  std::printf("\n%s: 4 forward FFTs, one call of forward_lanes vs four of forward (one thread, median of %d)\n",
              label, repeats);
  std::printf("%6s %10s %12s %12s %10s %10s\n", "n", "path", "lanes[us]", "4 x one[us]", "ratio", "rel.diff");
  for (int n : lengths) {
    const dsrsic::detail::FftPlan<T> plan(n);
    std::vector<std::vector<std::complex<T>>> x, one(4, std::vector<std::complex<T>>(n));
    std::vector<T> in(static_cast<std::size_t>(8) * n), out(in.size()), lscratch(plan.lanes_scratch_size());
    for (int l = 0; l < 4; ++l) {
      x.push_back(random_vector<T>(n, 31u + 4u * static_cast<unsigned>(n) + static_cast<unsigned>(l)));
      for (int j = 0; j < n; ++j) {
        in[8 * j + l] = x[l][j].real();
        in[8 * j + 4 + l] = x[l][j].imag();
      }
    }
    std::vector<std::complex<T>> scratch(plan.scratch_size());
    const auto t = time_interleaved({[&] { plan.forward_lanes(in.data(), out.data(), lscratch.data()); },
                                     [&] {
                                       for (int l = 0; l < 4; ++l)
                                         plan.forward(x[l].data(), one[l].data(), scratch.data());
                                     }},
                                    repeats);
    double d = 0.0;
    for (int l = 0; l < 4; ++l) {
      std::vector<std::complex<T>> got(n);
      for (int j = 0; j < n; ++j) got[j] = std::complex<T>(out[8 * j + l], out[8 * j + 4 + l]);
      d = std::max(d, rel_diff(got.data(), one[l].data(), n));
    }
    ok = ok && d <= tol;
    std::printf("%6d %10s %12.2f %12.2f %10.2f %10.1e%s\n", n, plan.uses_bluestein() ? "bluestein" : "stockham",
                t[0], t[1], t[1] / t[0], d, d <= tol ? "" : "  FAIL");
  }
  return ok;
}

bool bench_czt(int repeats) {
  bool ok = true;
  const double kPi = 3.14159265358979323846;
  std::printf("\nchirp-z, double (zoom DFT at f0 = 0.0123, df = 0.37 / N; one thread, median of %d)\n", repeats);
  std::printf("%6s %6s %6s %12s %14s %12s %10s\n", "N", "M", "L", "ChirpZ[us]", "M x N matvec", "matvec/czt",
              "rel.diff");
  for (const auto& nm : {std::pair<int, int>{125, 321}, {1000, 321}}) {
    const int N = nm.first, M = nm.second;
    const double f0 = 0.0123, df = 0.37 / N;
    const dsrsic::detail::ChirpZ<double> czt(N, M, f0, df);
    Eigen::MatrixXcd E(M, N);
    for (int k = 0; k < M; ++k)
      for (int n = 0; n < N; ++n) E(k, n) = std::polar(1.0, -2.0 * kPi * std::fmod((f0 + k * df) * n, 1.0));
    const auto xv = random_vector<double>(N, 5u + static_cast<unsigned>(N));
    const Eigen::VectorXcd x = Eigen::Map<const Eigen::VectorXcd>(xv.data(), N);
    Eigen::VectorXcd ref(M);
    std::vector<std::complex<double>> out(M), scratch(czt.scratch_size());
    const auto t = time_interleaved({[&] { czt.apply(x.data(), out.data(), scratch.data()); },
                                     [&] { ref.noalias() = E * x; }},
                                    repeats);
    const double d = rel_diff(out.data(), ref.data(), M);
    ok = ok && d <= 1e-12;
    std::printf("%6d %6d %6d %12.2f %14.2f %12.2f %10.1e%s\n", N, M, czt.fft_length(), t[0], t[1], t[1] / t[0], d,
                d <= 1e-12 ? "" : "  FAIL");
  }
  return ok;
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 201;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--repeats") == 0 && i + 1 < argc) {
      if (!bench::parse_int("bench_fft", "--repeats", argv[++i], 1, 1000000, repeats)) return 2;
    } else {
      std::fprintf(stderr, "usage: %s [--repeats R]  (R >= 1, default 201)\n", argv[0]);
      return 2;
    }
  }
  std::printf("bench_fft: FftPlan / ChirpZ vs Eigen::FFT (kissfft) %d.%d.%d\ncommand:", EIGEN_WORLD_VERSION,
              EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION);
  for (int i = 0; i < argc; ++i) std::printf(" %s", argv[i]);
  std::printf("\n");
  // the sizes, plus one prime (Bluestein here; kissfft's generic O(n^2) butterfly)
  const std::vector<int> lengths = {125, 500, 1000, 2048, 4000, 4096, 1009};
  bool ok = bench_fft<double>("double", lengths, repeats, 1e-12);
  ok = bench_fft<float>("float", lengths, repeats, 1e-4) && ok;
  ok = bench_lanes<double>("double", lengths, repeats, 1e-12) && ok;
  ok = bench_lanes<float>("float", lengths, repeats, 1e-4) && ok;
  ok = bench_czt(repeats) && ok;
  std::printf("\n%s\n", ok ? "OVERALL PASS (all results agree)" : "OVERALL FAIL (a result disagrees)");
  return ok ? 0 : 1;
}
