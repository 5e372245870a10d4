// Where a Table-1 CPI spends its time, stage by stage: the calls Estimator::estimate makes on the default
// estimator (10-deg beams, 4 targets, 1 thread), each timed alone on the working data of a simulated Table-1
// CPI, so that a change to one stage is measured without the others and without Python. The front end reads
// a fresh CPI from memory on every call (a ring of CPIs larger than the last-level cache); every other stage
// works on the (L2-resident) working data, as inside the estimator. Each timed sample is the mean of a batch
// lasting >= ~0.2 ms; stages are interleaved repeat by repeat; the table shows medians and minima.
//
// "per CPI" multiplies a stage's time by the number of times a Table-1 CPI calls it (4 targets: 4 Step-1
// peaks, 1 map build, 3 map updates, 4 Step-2 peaks from the SIC compression's sums, 4 SIC compressions with
// their refinements and 4 cancellations, 4 backfit refinements with their cancellations); the last line
// times the whole Estimator::estimate on the same CPIs for comparison (the sum of the stages leaves out the
// small steps: LS amplitude, result assembly). Stages that restore their input copy it into a kept buffer
// (~3 us, the "copy" line), so that no stage times an allocation. glibc's malloc thresholds are pinned as the
// Python benchmarks pin them (mmap threshold 32 MiB, trim threshold 128 MiB: the steady state of a
// long-running process), because otherwise the whole CPI moves with the heap's state (benchmarks/README.md);
// --malloc-default leaves glibc's own.
// With --threads N > 1 every stage runs inside a team of N as in the estimator; the whole CPI is also timed
// on 1 thread and with the members taken as near and as far, next to the N-thread call at every repeat
// (the paired speed-up lines), and the cache-line round trip between the caller and a team member is
// printed (what a piece's hand-over costs here).
//
// Build: cmake -S . -B build/bench -DDSRSIC_BUILD_BENCHMARKS=ON && cmake --build build/bench --target bench_stages
// Run:   build/bench/benchmarks/bench_stages [--repeats 31] [--threads 2] [--only TEXT]
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "bench_common.hpp"
#include "dsrsic/estimator.hpp"
#include "dsrsic/simulate.hpp"
#include "dsrsic/detail/openmp.hpp"
#include "dsrsic/detail/plan.hpp"
#include "dsrsic/detail/scaling.hpp"
#include "dsrsic/detail/stages.hpp"
#include "dsrsic/detail/uncertainty.hpp"

namespace {

using dsrsic::CMatrix;
namespace detail = dsrsic::detail;

volatile double g_sink = 0.0;  // keeps results alive

}  // namespace

int main(int argc, char** argv) {
  int repeats = 31, threads = 1;
  std::string only;  // --only TEXT: time only the stages whose name contains TEXT (for perf record)
  bool team_profile = false;  // --team-profile: the per-loop table of a DSRSIC_TEAM_PROFILE build
  bool malloc_default = false;  // --malloc-default: glibc's own thresholds (not pinned)
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--malloc-default") == 0) {
      malloc_default = true;
      continue;
    }
    if (std::strcmp(argv[i], "--only") == 0 && i + 1 < argc) {
      only = argv[++i];
      continue;
    }
    if (std::strcmp(argv[i], "--team-profile") == 0) {
      team_profile = true;
      continue;
    }
    if (std::strcmp(argv[i], "--repeats") == 0 && i + 1 < argc) {
      if (!bench::parse_int("bench_stages", "--repeats", argv[++i], 1, 100000, repeats)) return 2;
    } else if (std::strcmp(argv[i], "--threads") == 0 && i + 1 < argc) {
      if (!bench::parse_int("bench_stages", "--threads", argv[++i], 1, 256, threads)) return 2;
    } else {
      std::fprintf(stderr, "usage: bench_stages [--repeats N (default 31)] [--threads N (default 1)] [--only TEXT] "
                           "[--team-profile] [--malloc-default]\n");
      return 2;
    }
  }
#if defined(__GLIBC__)
  if (!malloc_default) {
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 128 << 20);
  }
#endif
  // The reference array and the Table-1 targets (experiments/table1.py), SNR -5 / -10 / -10 / -15 dB.
  const dsrsic::Ula ula(16, 0.1, 0.2);
  const dsrsic::Sampling sampling(25e6, 25000);
  const double table1[4][5] = {{25.0, 0.2, 4500.0, 85.0, -5.0},
                               {-10.0, -0.1, 2000.0, -40.0, -10.0},
                               {-12.0, 0.15, 2500.0, 10.0, -10.0},
                               {50.0, 0.05, 1500.0, 5.0, -15.0}};
  std::vector<dsrsic::Target> targets;
  for (const auto& t : table1)
    targets.emplace_back(t[0], t[1], t[2], t[3], std::polar(std::sqrt(std::pow(10.0, t[4] / 10.0)), 0.3 * t[0]));
  dsrsic::Options opt;
  opt.beam_spacing_deg = 10.0;
  opt.n_threads = threads;
  const dsrsic::Estimator est(ula, sampling, dsrsic::default_grid(ula, sampling), opt);
  const detail::Plan plan(ula, sampling, dsrsic::default_grid(ula, sampling), opt);
  constexpr int kRing = 16;  // 16 x 6.4 MB: larger than the last-level cache
  std::vector<CMatrix> cpis;
  for (int i = 0; i < kRing; ++i) cpis.push_back(dsrsic::simulate(ula, sampling, targets, 1.0, 100 + i, 1));

  // the working data of CPI 0 and the SIC's estimates, for the stages after the front end
  CMatrix y = detail::decimate<double>(cpis[0], plan.decimation, 1);
  const detail::Normalised scale = detail::normalise_scale(y, plan.decimation);
  const CMatrix r0 = y;
  const dsrsic::Result ref = est.estimate(cpis[0], 4);
  const double norm = static_cast<double>(plan.n_sensors) * plan.n_work;
  std::vector<detail::Params> us;
  std::vector<std::complex<double>> alphas;
  for (const dsrsic::TargetEstimate& t : ref.targets) {
    us.push_back({std::sin(t.theta0_deg * 3.141592653589793 / 180.0), t.omega_e, t.v_r, t.a_r});
    alphas.push_back(detail::correlate(plan, r0, us.back()) / norm);
  }
  // the residual after the SIC (every target cancelled), which backfitting starts from
  CMatrix res = r0;
  for (std::size_t p = 0; p < us.size(); ++p) detail::cancel(plan, res, us[p], alphas[p]);
  const int block = detail::compression_block(plan, plan.options.refine_compression);
  const detail::RadialPeak rp = detail::radial_search(plan, r0);
  // The SIC pass of the first target as the estimator runs it with one omega_e point: one compression
  // around the Step-1 cell (s0 = 0), whose sensor sums give Step 2, then the refinement from the Step-2
  // start on that compression (docs/algorithm.md section 4).
  const detail::Params centre0{0.0, plan.w_grid[plan.w_search[0]], plan.v_grid[rp.i_v], plan.a_grid[rp.i_a]};
  Eigen::MatrixXcd q0(plan.n_sensors, 1);
  CMatrix w_sic = r0;  // not written by a compression without add-back, nor by the refinement
  (void)detail::compress(plan, w_sic, centre0, 0.0, block, q0.data());
  const detail::SteeringPeak sp0 = detail::steering_peak(plan, plan, q0);
  const detail::Params start0{sp0.s_interp, centre0[1], rp.v_interp, centre0[3]};
  CMatrix w_copy = r0, w_bf = res;  // buffers the stages below copy into (no allocation per call)
  std::vector<dsrsic::Target> paper;
  for (const dsrsic::TargetEstimate& t : ref.targets)
    paper.emplace_back(t.theta0_deg, t.omega_e, t.v_r, t.a_r, t.amplitude);

  struct Stage {
    std::string name;
    int per_cpi;
    std::function<void()> f;
    std::vector<double> t;
    int passes = 1;  // calls of the stage in one timed call of f (the table shows the time per call)
  };
  std::vector<Stage> st;
  int ring = 0;
  st.push_back({"front end (block sums, fresh CPI)", 1, [&] {
                  const CMatrix w = detail::decimate<double>(cpis[ring++ % kRing], plan.decimation, plan.n_threads);
                  g_sink = g_sink + w(0, 0).real();
                }, {}});
  // the front end on the other input layouts and precisions (not part of a complex128 CPI: 0 calls)
  using ColMatrix = Eigen::Matrix<std::complex<double>, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor>;
  using ColMatrixF = Eigen::Matrix<std::complex<float>, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor>;
  std::vector<dsrsic::CMatrixF> cpis_f;
  std::vector<ColMatrix> cpis_tm;
  std::vector<ColMatrixF> cpis_tm_f;
  for (const CMatrix& x : cpis) {
    cpis_f.push_back(x.cast<std::complex<float>>());
    cpis_tm.push_back(x);  // time-major: the sensors of a sample adjacent (SigMF, SDR buffers)
    cpis_tm_f.push_back(x.cast<std::complex<float>>());
  }
  st.push_back({"front end, complex64 (fresh CPI)", 0, [&] {
                  const CMatrix w = detail::decimate<float>(cpis_f[ring++ % kRing], plan.decimation, plan.n_threads);
                  g_sink = g_sink + w(0, 0).real();
                }, {}});
  st.push_back({"front end, time-major complex128 (fresh CPI)", 0, [&] {
                  const CMatrix w = detail::decimate_time_major<double>(cpis_tm[ring++ % kRing], plan.decimation,
                                                                        plan.n_threads);
                  g_sink = g_sink + w(0, 0).real();
                }, {}});
  st.push_back({"front end, time-major complex64 (fresh CPI)", 0, [&] {
                  const CMatrix w = detail::decimate_time_major<float>(cpis_tm_f[ring++ % kRing], plan.decimation,
                                                                       plan.n_threads);
                  g_sink = g_sink + w(0, 0).real();
                }, {}});
  st.push_back({"normalise_scale", 1, [&] {
                  w_copy = r0;
                  g_sink = g_sink + detail::normalise_scale(w_copy, plan.decimation).energy;
                }, {}});
  st.push_back({"  copy of the working data (in normalise, backfit)", 0, [&] {
                  w_copy = r0;
                  g_sink = g_sink + w_copy(0, 0).real();
                }, {}});
  st.push_back({"Step-1 map build (RadialMap)", 1, [&] {
                  const detail::RadialMap map(plan, r0);
                  g_sink = g_sink + map.peak().value;
                }, {}});
  std::optional<detail::RadialMap> kept;
  kept.emplace(plan, r0);
  st.push_back({"Step-1 peak (map_peak + median)", 4, [&] { g_sink = g_sink + kept->peak().value; }, {}});
  st.push_back({"Step-1 map update (add_atom)", 3, [&] {
                  kept->add_atom(us[0], -alphas[0]);
                  kept->add_atom(us[0], alphas[0]);
                }, {}});
  st.back().passes = 2;
  // with several omega_e points Step 2 makes its own pass (0 calls for Table 1: one omega_e point)
  st.push_back({"Step-2 steering search (own pass)", 0, [&] {
                  g_sink = g_sink + detail::steering_search(plan, plan, r0, plan.v_grid[rp.i_v], plan.a_grid[rp.i_a]).value;
                }, {}});
  // the compression pass alone (in the line after the next: 0 calls here)
  st.push_back({"  SIC compression (+ Step-2 sums)", 0, [&] {
                  Eigen::MatrixXcd q(plan.n_sensors, 1);
                  g_sink = g_sink + detail::compress(plan, w_sic, centre0, 0.0, block, q.data()).c_centre.real();
                }, {}});
  st.push_back({"Step-2 peak (steering_peak)", 4, [&] {
                  g_sink = g_sink + detail::steering_peak(plan, plan, q0).value;
                }, {}});
  st.push_back({"SIC compression + refinement (tol 1e-2)", 4, [&] {
                  // as the estimator calls it for 4 targets: SIC tolerance, no polishing (backfitting follows)
                  const detail::Compression cmp = detail::compress(plan, w_sic, centre0, 0.0, block);
                  g_sink = g_sink + detail::refine_compressed(plan, w_sic, cmp, start0, 1e-2, false).cost;
                }, {}});
  // one call = two cancellation passes (+alpha, then -alpha, so that y comes back); a CPI makes 8 passes
  st.push_back({"cancellation (pair of passes, +/-alpha)", 4, [&] {
                  CMatrix& w = y;
                  g_sink = g_sink + detail::cancel(plan, w, us[0], alphas[0]);
                  g_sink = g_sink + detail::cancel(plan, w, us[0], -alphas[0]);
                }, {}});
  st.push_back({"backfit refinement (compressed + add-back, + copy)", 4, [&] {
                  w_bf = res;  // target 0 is added back by the compression pass: restore the residual first
                  g_sink = g_sink + detail::refine_compressed(plan, w_bf, us[0], alphas[0], block).cost;
                }, {}});
  st.push_back({"uncertainty (CRB of 4 targets)", 1, [&] {
                  dsrsic::Result out = ref;
                  detail::attach_uncertainty(plan, paper, out);
                  g_sink = g_sink + out.targets[0].crb.theta0_deg;
                }, {}});
  st.push_back({"Estimator::estimate, 0 targets (fresh)", 0, [&] {
                  g_sink = g_sink + est.estimate(cpis[ring++ % kRing], 0).residual_energy;
                }, {}});
  const std::string whole_name = "Estimator::estimate (whole CPI, fresh)";
  st.push_back({whole_name, 1, [&] {
                  g_sink = g_sink + est.estimate(cpis[ring++ % kRing], 4).residual_energy;
                }, {}});
  // with --threads N > 1: the same on 1 thread, timed right after it at every repeat (the speed-ups below),
  // and on N threads with the members taken as near (every loop in pieces) and as far (the front end and
  // the CRB pairs only) instead of the per-CPI measurement (docs/algorithm.md section 7)
  dsrsic::Options opt1 = opt;
  opt1.n_threads = 1;
  const dsrsic::Estimator est1(ula, sampling, dsrsic::default_grid(ula, sampling), opt1);
  const std::string one_thread = whole_name + ", 1 thread";
  const std::string whole_near = whole_name + ", members near";
  const std::string whole_far = whole_name + ", members far";
  if (threads > 1) {
    st.push_back({one_thread, 0, [&] {
                    g_sink = g_sink + est1.estimate(cpis[ring++ % kRing], 4).residual_energy;
                  }, {}});
    st.push_back({whole_near, 0, [&] {
                    const detail::ScopedTeamLocality near(detail::TeamLocality::Near);
                    g_sink = g_sink + est.estimate(cpis[ring++ % kRing], 4).residual_energy;
                  }, {}});
    st.push_back({whole_far, 0, [&] {
                    const detail::ScopedTeamLocality far(detail::TeamLocality::Far);
                    g_sink = g_sink + est.estimate(cpis[ring++ % kRing], 4).residual_energy;
                  }, {}});
  }
  for (int rep = 0; rep < repeats; ++rep)
    for (Stage& s : st)
      if (only.empty() || s.name.find(only) != std::string::npos) {
        // with --threads N > 1 each stage runs as Estimator::estimate runs it: inside a team whose members
        // execute the stage's tasks (the region's start is in the time, a few microseconds)
        const bool team = threads > 1 && s.name.rfind("Estimator", 0) != 0;
        const std::function<void()> f = team ? std::function<void()>([&] {
          detail::run_team(threads, [&] {
            s.f();
            return 0;
          });
        })
                                             : s.f;
        s.t.push_back(bench::time_batch(f, 2e-4));
      }
  std::printf("Table-1 CPI (M = %d, K = %d, K' = %d, 19 beams, 4 targets), %d thread(s), median of %d repeats\n",
              plan.n_sensors, sampling.n_snapshots, plan.n_work, threads, repeats);
  std::printf("plan: D = %d, search stream D2 = %d (%zu taps, K'' = %d), FFT length %d, %d kept a_r, %zu v_r cells, "
              "%d map terms, beams first %d, compression block %d\n",
              plan.decimation, plan.stream.factor, plan.stream.taps.size(), plan.stream.n_out, plan.fft_len,
              static_cast<int>(plan.a_search.size()), plan.v_grid.size(), plan.map_terms, plan.beams_first ? 1 : 0,
              block);
  std::printf("malloc: %s\n", malloc_default ? "glibc's default thresholds (--malloc-default)"
                                              : "mmap threshold 32 MiB, trim threshold 128 MiB (pinned)");
  std::printf("%-46s %10s %10s %8s %12s\n", "stage", "us / call", "min us", "calls", "us per CPI");
  double sum = 0.0;
  bool summed = false;
  for (std::size_t i = 0; i < st.size(); ++i) {
    std::vector<double> t = st[i].t;
    if (t.empty()) continue;  // not selected by --only
    std::sort(t.begin(), t.end());
    const double med = t[t.size() / 2] / st[i].passes * 1e6, mn = t.front() / st[i].passes * 1e6;
    const bool whole = st[i].name.rfind("Estimator", 0) == 0;  // the whole-CPI lines close the table
    if (whole && !summed) {
      std::printf("%-46s %10s %10s %8s %12.1f\n", "sum of the stages", "", "", "", sum);
      summed = true;
    }
    if (!whole) sum += med * st[i].per_cpi;
    std::printf("%-46s %10.1f %10.1f %8d %12.1f\n", st[i].name.c_str(), med, mn, st[i].per_cpi,
                med * st[i].per_cpi);
  }
  if (threads > 1) {
    // The cost of moving a cache line between the caller and a member (the hardware under every 2-thread
    // figure; a VM's two vCPUs may sit on one die or far apart, and the hypervisor moves them): the probe
    // run_team makes per CPI (detail::member_round_trip), here with 20000 round trips
    double rtt = -1.0;
    detail::run_team(threads, [&] {
      rtt = detail::member_round_trip(20000, 0.5);
      return 0;
    });
    if (rtt > 0)
      std::printf("cache-line round trip between the caller and a member: %.0f ns (members count as near below %.0f ns)\n",
                  rtt * 1e9, detail::kNearRoundTrip * 1e9);
    else
      std::printf("cache-line round trip between the caller and a member: not measured (no member took the probe)\n");
  }
  // paired: the N-thread and 1-thread calls of one repeat ran back to back, so a slow phase of the host
  // hits both; the median of the per-repeat ratios
  const auto times_of = [&](const std::string& name) -> const std::vector<double>* {
    for (const Stage& s : st)
      if (s.name == name && !s.t.empty()) return &s.t;
    return nullptr;
  };
  const std::vector<double>* t1 = times_of(one_thread);
  const std::pair<std::string, const char*> paired[] = {
      {whole_name, "members measured per CPI"}, {whole_near, "members taken as near"}, {whole_far, "members taken as far"}};
  for (const auto& [name, label] : paired) {
    const std::vector<double>* tn = times_of(name);
    if (threads < 2 || !t1 || !tn) continue;
    std::vector<double> ratio;
    for (std::size_t i = 0; i < t1->size() && i < tn->size(); ++i) ratio.push_back((*t1)[i] / (*tn)[i]);
    std::sort(ratio.begin(), ratio.end());
    std::printf("speed-up vs 1 thread, %s (median of %zu paired repeats): %.2f (quartiles %.2f, %.2f)\n",
                label, ratio.size(), ratio[ratio.size() / 2], ratio[ratio.size() / 4],
                ratio[3 * ratio.size() / 4]);
  }
  if (threads > 1 && only.empty()) {
    // What the team itself costs (docs/algorithm.md section 7): the parallel region of one estimate, and
    // inside one team the empty pieces of one loop against a taskloop of 16 empty tasks
    std::vector<double> region, pieces, taskloop;
    for (int rep = 0; rep < repeats; ++rep) {
      region.push_back(bench::time_batch([&] { detail::run_team(threads, [] { return 0; }); }, 2e-4));
      detail::run_team(threads, [&] {
        pieces.push_back(bench::time_batch([&] {
          const int tw = detail::team_width();
          const auto piece = [&](int pk) DSRSIC_INLINE_LAMBDA { g_sink = g_sink + pk; };
          DSRSIC_TEAM_PIECES(tw, piece);
        }, 2e-4));
        taskloop.push_back(bench::time_batch([&] {
#pragma omp taskloop default(shared) grainsize(1)
          for (int i = 0; i < 16; ++i) g_sink = g_sink + i;
        }, 2e-4));
        return 0;
      });
    }
    for (auto* v : {&region, &pieces, &taskloop}) std::sort(v->begin(), v->end());
    std::printf("team of %d: start and end of one team %.2f us; one loop in %d empty pieces %.2f us; a taskloop "
                "of 16 empty tasks %.2f us (medians)\n",
                threads, region[region.size() / 2] * 1e6, threads, pieces[pieces.size() / 2] * 1e6,
                taskloop[taskloop.size() / 2] * 1e6);
  }
  if (team_profile) {
#ifdef DSRSIC_TEAM_PROFILE
    // every team loop of kProfiled whole CPIs on the N-thread estimator (docs/algorithm.md section 7)
    constexpr int kProfiled = 50;
    detail::team_profile_reset();
    for (int i = 0; i < kProfiled; ++i) g_sink = g_sink + est.estimate(cpis[ring++ % kRing], 4).residual_energy;
    const std::vector<detail::TeamLoopStats> prof = detail::team_profile();
    std::printf("team loops of %d whole CPIs on %d threads, per CPI (us): caller = the caller's time in its pieces, "
                "wait = its wait for members at the loop's end, delay = loop start to a member's first claim, "
                "member = the members' time in their pieces\n", kProfiled, threads);
    std::printf("%-28s %7s %9s %9s %9s %9s %14s\n", "loop (file:line)", "loops", "caller", "wait", "delay", "member",
                "pieces c / m");
    double tc = 0.0, tw = 0.0;
    for (const detail::TeamLoopStats& p : prof) {
      std::printf("%-28s %7.1f %9.1f %9.1f %9.1f %9.1f %7ld / %ld\n", p.site.c_str(), double(p.loops) / kProfiled,
                  p.caller_s / kProfiled * 1e6, p.wait_s / kProfiled * 1e6, p.delay_s / kProfiled * 1e6,
                  p.member_s / kProfiled * 1e6, p.caller_pieces, p.member_pieces);
      tc += p.caller_s;
      tw += p.wait_s;
    }
    std::printf("%-28s %7s %9.1f %9.1f\n", "all loops", "", tc / kProfiled * 1e6, tw / kProfiled * 1e6);
#else
    std::printf("--team-profile: this build has no loop profile (configure with -DDSRSIC_TEAM_PROFILE=ON)\n");
#endif
  }
  (void)scale;
  return 0;
}
