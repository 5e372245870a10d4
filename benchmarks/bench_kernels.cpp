// The passes over the working data that a Table-1 CPI is made of, one by one: time per pass and per working
// sample (M K' = 16 x 1000 complex doubles for the reference array at D = 25), so that a change to a kernel
// is measured without the rest of the estimator. One thread; every kernel runs on the same random residual
// (L2-resident, as inside the estimator); each timed sample is the mean of a batch of calls lasting >= ~0.2 ms,
// configurations interleaved repeat by repeat; the table shows medians (and minima) over the repeats.
//
// --scaling: what two cores gain on these passes when nothing is shared. Each of two halves of the array
// (8 sensors x K', separately allocated) is run by one thread after the other, then by two threads at once,
// each on its own half, with plain read and read-modify-write loops over the same bytes beside them. No
// team, no claims, no data moved between the cores: the ratio is the machine's, the ceiling of what the
// CPI's team can gain on that pass. On the 2026-12-22 VM it moved between two states within minutes: every
// pass ~1.8-2.0x (and one thread slower), or every pass ~1.3x and the plain read-modify-write loop ~1.0x
// (one thread faster): the two vCPUs then behave like two hardware threads of one core.
//
// Build: cmake -S . -B build/bench -DDSRSIC_BUILD_BENCHMARKS=ON && cmake --build build/bench --target bench_kernels
// Run:   build/bench/benchmarks/bench_kernels [--repeats 101] [--scaling]
#include <algorithm>
#include <chrono>
#include <complex>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "bench_common.hpp"
#include "dsrsic/detail/atom_kernel.hpp"
#include "dsrsic/detail/openmp.hpp"
#include "dsrsic/detail/phasor.hpp"
#include "dsrsic/detail/time_axis.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace {

using dsrsic::CMatrix;
using dsrsic::detail::Params;
using dsrsic::detail::TimeAxis;

volatile double g_sink = 0.0;  // keeps results alive

CMatrix random_rows(int rows, int cols, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  CMatrix r(rows, cols);
  for (int m = 0; m < rows; ++m)
    for (int j = 0; j < cols; ++j) r(m, j) = {g(rng), g(rng)};
  return r;
}

// --scaling (see the header): one thread on both halves in turn against two threads on one half each; and
// the full array on one thread against the same passes inside one CPI's team of two (members forced near,
// so that every pass is cut into pieces, as Estimator::estimate runs them on near members).
int run_scaling(const dsrsic::Sampling& sampling, int decimation, int repeats) {
#ifndef _OPENMP
  (void)sampling;
  (void)decimation;
  (void)repeats;
  std::fprintf(stderr, "bench_kernels: --scaling needs a build with OpenMP\n");
  return 2;
#else
  const dsrsic::Ula half(8, 0.1, 0.2), full(16, 0.1, 0.2);
  // (working axis, compressed axis) of a half on one thread, of the full array on one and on two threads
  const TimeAxis half_axis(half, sampling, decimation, 1), half_comp(half, sampling, decimation * 25, 1);
  const TimeAxis full1(full, sampling, decimation, 1), comp1(full, sampling, decimation * 25, 1);
  const TimeAxis full2(full, sampling, decimation, 2), comp2(full, sampling, decimation * 25, 2);
  const int Kw = half_axis.n_work;
  CMatrix h[2] = {random_rows(8, Kw, 11), random_rows(8, Kw, 12)};
  CMatrix whole = random_rows(16, Kw, 13);
  const Params u = {std::sin(25.0 * 3.141592653589793 / 180.0), 0.2, 4500.0, 85.0};
  constexpr int kInner = 16;  // passes per thread and timed call (amortises the parallel region's start)
  using PassFn = std::function<double(const TimeAxis&, const TimeAxis&, CMatrix&)>;
  struct Pass {
    const char* name;
    PassFn run;          // kInner passes over x on (axis, compressed axis)
    bool team_pass;      // a pass the estimator cuts into pieces in a team (the plain loops are not)
  };
  const std::vector<Pass> passes = {
      {"atom_moments (reads)", [&](const TimeAxis& a, const TimeAxis&, CMatrix& x) {
         std::complex<double> mu[3][5];
         double s = 0.0;
         for (int i = 0; i < kInner; ++i) {
           dsrsic::detail::atom_moments(a, x, u, mu);
           s += mu[2][2].real();
         }
         return s;
       }, true},
      {"atom_add (read-modify-write)", [&](const TimeAxis& a, const TimeAxis&, CMatrix& x) {
         double s = 0.0;
         for (int i = 0; i < kInner; ++i) s += dsrsic::detail::atom_add(a, x, u, {i % 2 ? -0.5 : 0.5, 0.25});
         return s;
       }, true},
      {"atom_compress (write-back)", [&](const TimeAxis& a, const TimeAxis& c, CMatrix& x) {
         CMatrix rc;
         double s = 0.0;
         for (int i = 0; i < kInner; ++i)
           s += dsrsic::detail::atom_compress(a, x, u, {i % 2 ? -0.5 : 0.5, 0.25}, 25, c, rc).real();
         return s;
       }, true},
      {"plain read (sum of the doubles)", [&](const TimeAxis&, const TimeAxis&, CMatrix& x) {
         const double* p = reinterpret_cast<const double*>(x.data());
         const std::size_t n = 2 * static_cast<std::size_t>(x.size());
         double s = 0.0;
         for (int i = 0; i < kInner; ++i) {
           double a[4] = {0, 0, 0, 0};
           for (std::size_t k = 0; k + 4 <= n; k += 4)
             for (int q = 0; q < 4; ++q) a[q] += p[k + q];
           s += a[0] + a[1] + a[2] + a[3];
         }
         return s;
       }, false},
      {"plain read-modify-write (x += c)", [&](const TimeAxis&, const TimeAxis&, CMatrix& x) {
         double* p = reinterpret_cast<double*>(x.data());
         const std::size_t n = 2 * static_cast<std::size_t>(x.size());
         for (int i = 0; i < kInner; ++i) {
           const double c = i % 2 ? -0.125 : 0.125;
           for (std::size_t k = 0; k < n; ++k) p[k] += c;
         }
         return p[0];
       }, false},
  };
  int team = 0;
#pragma omp parallel num_threads(2)
#pragma omp master
  team = omp_get_num_threads();
  if (team != 2) {
    std::fprintf(stderr, "bench_kernels: --scaling needs 2 threads, OpenMP gave %d\n", team);
    return 1;
  }
  const dsrsic::detail::ScopedTeamLocality near(dsrsic::detail::TeamLocality::Near);
  const std::size_t n = passes.size();
  std::vector<std::vector<double>> one(n), two(n), ratio(n), whole1(n), team2(n), team_ratio(n);
  for (int rep = 0; rep < repeats; ++rep)
    for (std::size_t i = 0; i < n; ++i) {  // interleaved: load changes hit every column alike
      const Pass& ps = passes[i];
      const double t1 = bench::time_batch([&] {
        g_sink = g_sink + ps.run(half_axis, half_comp, h[0]) + ps.run(half_axis, half_comp, h[1]);
      }, 2e-4);
      const double t2 = bench::time_batch([&] {
        double s[2] = {0.0, 0.0};
#pragma omp parallel num_threads(2)
        s[omp_get_thread_num()] = ps.run(half_axis, half_comp, h[omp_get_thread_num()]);
        g_sink = g_sink + s[0] + s[1];
      }, 2e-4);
      one[i].push_back(t1);
      two[i].push_back(t2);
      ratio[i].push_back(t1 / t2);
      if (!ps.team_pass) continue;
      const double w1 = bench::time_batch([&] { g_sink = g_sink + ps.run(full1, comp1, whole); }, 2e-4);
      const double w2 = bench::time_batch([&] {
        g_sink = g_sink + dsrsic::detail::run_team(2, [&] { return ps.run(full2, comp2, whole); });
      }, 2e-4);
      whole1[i].push_back(w1);
      team2[i].push_back(w2);
      team_ratio[i].push_back(w1 / w2);
    }
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  std::printf("16 x %d working samples, %d passes per timed call; median of %d repeats\n", Kw, kInner, repeats);
  std::printf("%-34s %12s %12s %9s %12s %12s %9s\n", "pass", "halves 1 th", "halves 2 th", "machine",
              "whole 1 th", "team of 2", "team");
  for (std::size_t i = 0; i < n; ++i) {
    std::printf("%-34s %12.1f %12.1f %9.2f", passes[i].name, median(one[i]) * 1e6, median(two[i]) * 1e6,
                median(ratio[i]));
    if (passes[i].team_pass)
      std::printf(" %12.1f %12.1f %9.2f\n", median(whole1[i]) * 1e6, median(team2[i]) * 1e6, median(team_ratio[i]));
    else
      std::printf(" %12s %12s %9s\n", "-", "-", "-");
  }
  std::printf("(us per timed call of %d passes; machine = the two halves on one thread in turn / on two threads at\n"
              " once, nothing shared; team = the whole array on one thread / inside run_team(2), members near;\n"
              " speed-ups are medians of the paired ratios)\n", kInner);
  return 0;
#endif
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 101, decimation = 25;
  bool scaling = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--scaling") == 0) {
      scaling = true;
    } else if (std::strcmp(argv[i], "--repeats") == 0 && i + 1 < argc) {
      if (!bench::parse_int("bench_kernels", "--repeats", argv[++i], 1, 1000000, repeats)) return 2;
    } else if (std::strcmp(argv[i], "--decimation") == 0 && i + 1 < argc) {
      if (!bench::parse_int("bench_kernels", "--decimation", argv[++i], 1, 25000, decimation)) return 2;
    } else {
      std::fprintf(stderr, "usage: bench_kernels [--repeats N] [--decimation D (divides 25000, default 25)] [--scaling]\n");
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
  if (scaling) return run_scaling(sampling, decimation, repeats);
  const TimeAxis axis(ula, sampling, decimation, 1);
  const int block = 25;  // the compression block of the default estimator for K' = 1000
  const TimeAxis compressed(ula, sampling, decimation * block, 1);
  const int M = axis.n_sensors, Kw = axis.n_work;
  CMatrix r = random_rows(M, Kw, 7);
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
