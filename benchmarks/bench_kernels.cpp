// The passes over the working data that a Table-1 CPI is made of, one by one: time per pass and per working
// sample (M K' = 16 x 1000 complex doubles for the reference array at D = 25), so that a change to a kernel
// is measured without the rest of the estimator. One thread; every kernel runs on the same random residual
// (L2-resident, as inside the estimator); each timed sample is the mean of a batch of calls lasting >= ~0.2 ms,
// configurations interleaved repeat by repeat; the table shows medians (and minima) over the repeats.
//
// Build: cmake -S . -B build/bench -DDSRSIC_BUILD_BENCHMARKS=ON && cmake --build build/bench --target bench_kernels
// Run:   build/bench/benchmarks/bench_kernels [--repeats 101]
#include <algorithm>
#include <chrono>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "bench_common.hpp"
#include "dsrsic/detail/atom_kernel.hpp"
#include "dsrsic/detail/phasor.hpp"
#include "dsrsic/detail/time_axis.hpp"

namespace {

using dsrsic::CMatrix;
using dsrsic::detail::Params;
using dsrsic::detail::TimeAxis;

volatile double g_sink = 0.0;  // keeps results alive

}  // namespace

int main(int argc, char** argv) {
  int repeats = 101, decimation = 25;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--repeats") == 0 && i + 1 < argc) {
      if (!bench::parse_int("bench_kernels", "--repeats", argv[++i], 1, 1000000, repeats)) return 2;
    } else if (std::strcmp(argv[i], "--decimation") == 0 && i + 1 < argc) {
      if (!bench::parse_int("bench_kernels", "--decimation", argv[++i], 1, 25000, decimation)) return 2;
    } else {
      std::fprintf(stderr, "usage: bench_kernels [--repeats N] [--decimation D (divides 25000, default 25)]\n");
      return 2;
    }
  }
  if (decimation < 1 || 25000 % decimation != 0 || 25000 / decimation < 100) {
    std::fprintf(stderr, "bench_kernels: --decimation must divide 25000 and leave >= 100 samples\n");
    return 2;
  }
  // The reference array (M = 16, lambda = 0.2 m, d = lambda / 2), fs = 25 MHz, K = 25000, working D = 25.
  const dsrsic::Ula ula(16, 0.1, 0.2);
  const dsrsic::Sampling sampling(25e6, 25000);
  const TimeAxis axis(ula, sampling, decimation, 1);
  const int block = 25;  // the compression block of the default estimator for K' = 1000
  const TimeAxis compressed(ula, sampling, decimation * block, 1);
  const int M = axis.n_sensors, Kw = axis.n_work;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  CMatrix r(M, Kw);
  for (int m = 0; m < M; ++m)
    for (int j = 0; j < Kw; ++j) r(m, j) = {g(rng), g(rng)};
  const CMatrix r0 = r;
  const Params u = {std::sin(25.0 * 3.141592653589793 / 180.0), 0.2, 4500.0, 85.0};
  CMatrix rc;

  struct Kernel {
    std::string name;
    std::function<void()> f;
    std::vector<double> t;
  };
  std::vector<Kernel> ks;
  ks.push_back({"atom_moments (12 moments)", [&] {
                  std::complex<double> mu[3][5];
                  dsrsic::detail::atom_moments(axis, r, u, mu);
                  g_sink = g_sink + mu[2][2].real();
                }, {}});
  ks.push_back({"atom_correlate", [&] { g_sink = g_sink + dsrsic::detail::atom_correlate(axis, r, u).real(); }, {}});
  ks.push_back({"atom_add (cancel)", [&] {
                  // +alpha then -alpha: r returns to (nearly) r0, two passes per call
                  g_sink = g_sink + dsrsic::detail::atom_add(axis, r, u, {0.5, 0.25});
                  g_sink = g_sink + dsrsic::detail::atom_add(axis, r, u, {-0.5, -0.25});
                }, {}});
  ks.push_back({"atom_compress (no write-back)", [&] {
                  g_sink = g_sink + dsrsic::detail::atom_compress(axis, r, u, 0.0, block, compressed, rc).real();
                }, {}});
  ks.push_back({"atom_compress (write-back, +/-)", [&] {
                  g_sink = g_sink + dsrsic::detail::atom_compress(axis, r, u, {0.5, 0.25}, block, compressed, rc).real();
                  g_sink = g_sink + dsrsic::detail::atom_compress(axis, r, u, {-0.5, -0.25}, block, compressed, rc).real();
                }, {}});
  ks.push_back({"matrix-vector R e (Step 2, Eigen)", [&] {
                  static dsrsic::CVector e = dsrsic::CVector::Constant(Kw, {0.6, 0.8});
                  const dsrsic::CVector q = r * e;
                  g_sink = g_sink + q(3).real();
                }, {}});
  ks.push_back({"||R||^2 (Eigen squaredNorm)", [&] { g_sink = g_sink + r.squaredNorm(); }, {}});
  const int passes[] = {1, 1, 2, 1, 2, 1, 1};

  for (int rep = 0; rep < repeats; ++rep)
    for (Kernel& k : ks) k.t.push_back(bench::time_batch(k.f, 2e-4));
  if ((r - r0).cwiseAbs().maxCoeff() > 1e-9) {
    std::fprintf(stderr, "bench_kernels: the +/- passes did not restore R\n");
    return 1;
  }
  std::printf("M = %d, K' = %d (%d working samples), one thread, median of %d repeats\n", M, Kw, M * Kw, repeats);
  std::printf("%-36s %12s %14s %12s\n", "kernel", "us / pass", "ns / sample", "min us");
  for (std::size_t i = 0; i < ks.size(); ++i) {
    std::vector<double> t = ks[i].t;
    std::sort(t.begin(), t.end());
    const double per_pass = t[t.size() / 2] / passes[i];
    std::printf("%-36s %12.2f %14.3f %12.2f\n", ks[i].name.c_str(), per_pass * 1e6, per_pass * 1e9 / (M * Kw),
                t.front() / passes[i] * 1e6);
  }
  return 0;
}
