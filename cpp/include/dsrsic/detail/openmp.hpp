// OpenMP shims so that a build without OpenMP compiles and runs serially, fork safety, and the team in which
// one CPI runs on several threads (run_team, DSRSIC_TEAM_PIECES; docs/algorithm.md section 7).
//
// Fork: libgomp keeps its thread pool across fork(), but the pool threads do not exist in the child, so the
// first multi-threaded parallel region of a child forked after any multi-threaded region of the parent blocks
// forever (multiprocessing's default "fork" start method on Linux). A pthread_atfork child handler, registered
// once per process when this header's library is loaded, marks the process as forked and sets the OpenMP
// max-active-levels of the forking thread to 0, which makes every later parallel region of that thread inactive
// (a team of one) even with an explicit num_threads(n) clause; resolve_threads() also returns 1 in a forked
// child, so every region sized through it runs serially. Results do not depend on the thread count, so a
// child computes exactly what the parent would, on one thread.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <exception>
#include <memory>

#include "dsrsic/detail/check.hpp"
#ifdef DSRSIC_TEAM_PROFILE
#include "dsrsic/detail/team_profile.hpp"  // the hooks of DSRSIC_TEAM_PIECES
#endif

#ifdef _OPENMP
#include <omp.h>
#endif
#if defined(__unix__) || defined(__APPLE__)
#include <pthread.h>
#define DSRSIC_HAVE_PTHREAD_ATFORK 1
#endif

namespace dsrsic::detail {

/// Set in a child process created by fork() (see above); never cleared.
inline std::atomic<bool>& forked_flag() {
  static std::atomic<bool> flag{false};
  return flag;
}

/// True in a process forked from the one that loaded the library (OpenMP then runs on one thread).
inline bool forked() { return forked_flag().load(std::memory_order_relaxed); }

inline void on_fork_child() {
  forked_flag().store(true, std::memory_order_relaxed);
#ifdef _OPENMP
  omp_set_max_active_levels(0);  // every later parallel region of this thread: a team of one
#endif
}

/// Registers on_fork_child() once per process (called by the static initialiser below).
inline bool register_fork_handler() {
#ifdef DSRSIC_HAVE_PTHREAD_ATFORK
  static const bool registered = (pthread_atfork(nullptr, nullptr, &on_fork_child) == 0);
  return registered;
#else
  return false;
#endif
}

/// One registration per process: an inline variable is initialised once across all translation units.
inline const bool kForkHandlerRegistered = register_fork_handler();

/// Largest n_threads any option accepts: 4 per processor. Results never depend on the thread count, and far
/// more threads than processors only invite thread-creation failures, which libgomp answers by ending the
/// process (issue 12: n_threads = 1000 under a memory limit, 10^5 segfaulted).
inline int max_threads() {
#ifdef _OPENMP
  const int procs = omp_get_num_procs();
  return 4 * (procs > 0 ? procs : 1);
#else
  return 4;
#endif
}

/// Throws std::invalid_argument unless 0 <= n <= max_threads() (0 = the OpenMP default).
inline void check_threads(int n) {
  DSRSIC_CHECK(n >= 0 && n <= max_threads(), "n_threads: expected an integer in [0, ", max_threads(),
               "] (0 = OpenMP default; at most 4 per processor, results do not depend on it), got ", n);
}

/// Number of threads for a parallel region: n > 0 as given, 0 = the OpenMP default (1 without OpenMP);
/// 1 in a forked child (see above).
inline int resolve_threads(int n) {
#ifdef _OPENMP
  if (forked()) return 1;
  return n > 0 ? n : omp_get_max_threads();
#else
  (void)n;
  return 1;
#endif
}

/// Size of the team whose run_team f() runs on this thread (0 outside one).
inline int& team_size_slot() {
  thread_local int size = 0;
  return size;
}

/// True on the thread running run_team's f() with a team: the stages then cut their loops in pieces for
/// the team (team_pieces); elsewhere (one thread, estimate_batch's CPIs) they run one piece.
inline bool team_tasks() { return team_size_slot() > 1; }

/// First index of piece k of `width` equal shares of [0, n) (piece k is [piece_begin(k), piece_begin(k+1))).
inline int piece_begin(int k, int width, int n) {
  return static_cast<int>(static_cast<long long>(n) * k / width);
}

/// Members of the caller's team: team_size_slot() inside run_team's f(), 1 outside one.
inline int team_width() { return team_size_slot() > 1 ? team_size_slot() : 1; }

/// Whether the members of a CPI's team count as near one another (docs/algorithm.md section 7): run_team
/// measures it per team by default; tests and benchmarks may fix it (set_team_locality).
/// Unresponsive: as if no member had taken the probe (tests of the fallback below).
enum class TeamLocality { Measure = 0, Near = 1, Far = 2, Unresponsive = 3 };
inline std::atomic<int>& team_locality_setting() {
  static std::atomic<int> setting{static_cast<int>(TeamLocality::Measure)};
  return setting;
}
/// Process-wide; for tests and benchmarks (the default, Measure, is what estimates use).
inline void set_team_locality(TeamLocality l) { team_locality_setting().store(static_cast<int>(l)); }

/// Calls of run_team left to run without a team after an unanswered probe (take_team_skip, below).
inline std::atomic<int>& teams_to_skip() {
  static std::atomic<int> n{0};
  return n;
}

/// Unanswered probes in a row (reset by an answered one): each doubles the skips of the next (kTeamsSkipped).
inline std::atomic<int>& unanswered_probes() {
  static std::atomic<int> n{0};
  return n;
}

/// set_team_locality(l) for a scope, then back to Measure (tests, benchmarks); both also clear the skips
/// an unanswered probe left (teams_to_skip), so that the next calls form teams.
struct ScopedTeamLocality {
  explicit ScopedTeamLocality(TeamLocality l) {
    set_team_locality(l);
    teams_to_skip().store(0);
    unanswered_probes().store(0);
  }
  ~ScopedTeamLocality() {
    set_team_locality(TeamLocality::Measure);
    teams_to_skip().store(0);
    unanswered_probes().store(0);
  }
  ScopedTeamLocality(const ScopedTeamLocality&) = delete;
  ScopedTeamLocality& operator=(const ScopedTeamLocality&) = delete;
};

/// Set by run_team on the caller: the team's members are near (the measured cache-line round trip between
/// the caller and a member is below kNearRoundTrip).
inline bool& team_near_slot() {
  thread_local bool near = false;
  return near;
}
/// True on the thread running run_team's f() with a team whose members are near.
inline bool team_near() { return team_tasks() && team_near_slot(); }

/// Cache-line round trip [s] below which the members count as near: one die here (~0.09-0.13 us, the
/// 2026-12-22 VM when its vCPUs shared a die), against ~0.4-0.5 us when the hypervisor had put them far
/// apart, where every pass over the working data that the members share cost more in moved cache lines
/// than the second core saved (benchmarks/README.md, bench_stages).
inline constexpr double kNearRoundTrip = 0.3e-6;

/// Pieces a loop over n_items independent items is cut into: up to kPiecesPerMember per member inside a
/// CPI's team whose members are near, 1 otherwise. Several pieces per member let the members that finish
/// first take the pieces of a slower one (PieceClaims); a piece costs one atomic claim (~0.1 us without
/// contention). For the loops over the CPI's working data, which the next pass reads again.
inline constexpr int kPiecesPerMember = 4;
/// As team_pieces, also when the members are far apart: for loops whose data no later pass shares (the
/// front end's one read of the CPI from memory, the CRB's pairs of targets), which gain either way.
inline int team_pieces_any(long long n_items) {
  if (team_width() <= 1 || n_items <= 1) return 1;
  const long long cap = static_cast<long long>(kPiecesPerMember) * team_width();
  return static_cast<int>(n_items < cap ? n_items : cap);
}
inline int team_pieces(long long n_items) { return team_near() ? team_pieces_any(n_items) : 1; }

/// The claims of the pieces 0 .. n-1 of one DSRSIC_TEAM_PIECES loop by `width` runners (the caller and
/// width - 1 tasks). The pieces are cut into `width` contiguous shares (piece_begin); runner s takes the
/// pieces of share s from the front, then those of the other shares from the back (the pieces their
/// runner would have reached last), so that every runner first works on the same data at every pass and
/// a slow or descheduled runner's remaining pieces go to whoever is free. Every piece is claimed exactly
/// once. Which runner runs a piece never changes what the piece computes.
class PieceClaims {
 public:
  PieceClaims(int n, int width) : width_(width) {
    shares_ = width <= kInline ? inline_ : (heap_ = std::make_unique<Share[]>(static_cast<std::size_t>(width))).get();
    for (int s = 0; s < width; ++s)
      shares_[s].range.store(pack(piece_begin(s, width, n), piece_begin(s + 1, width, n)), std::memory_order_relaxed);
  }
  PieceClaims(const PieceClaims&) = delete;
  PieceClaims& operator=(const PieceClaims&) = delete;

  /// The next piece for runner s, -1 when every piece is claimed.
  int next(int s) {
    int k = take(shares_[s], true);
    for (int j = 1; k < 0 && j < width_; ++j) k = take(shares_[(s + j) % width_], false);
    return k;
  }

 private:
  struct alignas(64) Share {
    std::atomic<std::uint64_t> range{0};  // unclaimed pieces [front, back): front << 32 | back
  };
  static constexpr int kInline = 4;
  static std::uint64_t pack(int front, int back) {
    return static_cast<std::uint64_t>(static_cast<std::uint32_t>(front)) << 32 | static_cast<std::uint32_t>(back);
  }
  static int take(Share& sh, bool front) {
    std::uint64_t r = sh.range.load(std::memory_order_relaxed);
    for (;;) {
      const int f = static_cast<int>(r >> 32), b = static_cast<int>(r & 0xffffffffu);
      if (f >= b) return -1;
      // relaxed: the pieces' data are ordered by task creation and the taskgroup's end, not by the claims
      if (sh.range.compare_exchange_weak(r, front ? pack(f + 1, b) : pack(f, b - 1), std::memory_order_relaxed))
        return front ? f : b - 1;
    }
  }
  int width_;
  Share inline_[kInline];
  std::unique_ptr<Share[]> heap_;
  Share* shares_ = nullptr;
};

/// Runs PIECE(k) for k = 0 .. PIECES-1, a lambda over a fixed share of a loop (piece_begin(k, PIECES, n)):
/// inside a CPI's team on min(PIECES, team_width()) runners, the caller and one task per other member,
/// which claim the pieces through a PieceClaims; then waits for this group of tasks only (`taskgroup`, not
/// the caller's other tasks). Outside a team the pieces run in order on the caller. With an idle member,
/// member s keeps running the first pieces of share s, so consecutive passes find their share of the
/// working data in that core's cache; pieces that a member has not reached (it started late, it was
/// descheduled, its core is slower) are taken by the others. A macro, so that the task body is outlined
/// from (and target-cloned with) the kernel that uses it; PIECE should be an always-inline lambda
/// (DSRSIC_INLINE_LAMBDA).
#define DSRSIC_TEAM_PIECES(PIECES, PIECE)                                                        \
  do {                                                                                           \
    const int dsrsic_n_ = (PIECES);                                                              \
    const int dsrsic_w_ = dsrsic_n_ < ::dsrsic::detail::team_width() ? dsrsic_n_                 \
                                                                      : ::dsrsic::detail::team_width(); \
    if (dsrsic_w_ <= 1) {                                                                        \
      for (int dsrsic_k_ = 0; dsrsic_k_ < dsrsic_n_; ++dsrsic_k_) PIECE(dsrsic_k_);              \
    } else {                                                                                     \
      ::dsrsic::detail::PieceClaims dsrsic_claims_(dsrsic_n_, dsrsic_w_);                        \
      DSRSIC_TEAM_PROFILE_LOOP(dsrsic_rec_);                                                     \
      _Pragma("omp taskgroup")                                                                   \
      {                                                                                          \
        for (int dsrsic_s_ = 1; dsrsic_s_ < dsrsic_w_; ++dsrsic_s_) {                            \
          _Pragma("omp task default(shared) firstprivate(dsrsic_s_)")                            \
          {                                                                                      \
            DSRSIC_TEAM_PROFILE_MEMBER_START(dsrsic_rec_, dsrsic_t_);                            \
            int dsrsic_ran_ = 0;                                                                 \
            for (int dsrsic_k_; (dsrsic_k_ = dsrsic_claims_.next(dsrsic_s_)) >= 0; ++dsrsic_ran_) \
              PIECE(dsrsic_k_);                                                                  \
            DSRSIC_TEAM_PROFILE_MEMBER_END(dsrsic_rec_, dsrsic_t_, dsrsic_ran_);                 \
          }                                                                                      \
        }                                                                                        \
        int dsrsic_ran_ = 0;                                                                     \
        for (int dsrsic_k_; (dsrsic_k_ = dsrsic_claims_.next(0)) >= 0; ++dsrsic_ran_) PIECE(dsrsic_k_); \
        DSRSIC_TEAM_PROFILE_CALLER_DONE(dsrsic_rec_, dsrsic_ran_);                               \
      }                                                                                          \
    }                                                                                            \
  } while (0)

// Hooks of the loop profile (dsrsic/detail/team_profile.hpp, included above), empty unless
// DSRSIC_TEAM_PROFILE is defined.
#ifndef DSRSIC_TEAM_PROFILE
#define DSRSIC_TEAM_PROFILE_LOOP(REC)
#define DSRSIC_TEAM_PROFILE_MEMBER_START(REC, T)
#define DSRSIC_TEAM_PROFILE_MEMBER_END(REC, T, N) (void)(N)
#define DSRSIC_TEAM_PROFILE_CALLER_DONE(REC, N) (void)(N)
#endif

#if defined(__GNUC__) || defined(__clang__)
#define DSRSIC_INLINE_LAMBDA __attribute__((always_inline))
#else
#define DSRSIC_INLINE_LAMBDA
#endif

/// Waits for the child tasks of the current task when it leaves scope (`omp taskwait`), also when an
/// exception unwinds it, so that no task outlives the data it reads.
struct ChildTasks {
  ChildTasks() = default;
  ChildTasks(const ChildTasks&) = delete;
  ChildTasks& operator=(const ChildTasks&) = delete;
  ~ChildTasks() {
#pragma omp taskwait
  }
};

/// Inside run_team's f() with a team: the mean cache-line round trip [s] between the caller and the member
/// that takes a probe task, over `trips` ping-pongs on one atomic (after one warm-up trip); -1 if no member
/// takes the probe, or a member stops answering, within `timeout` seconds (a descheduled or sleeping
/// member), and outside a team.
inline double member_round_trip(int trips, double timeout) {
#ifdef _OPENMP
  if (!team_tasks() || trips < 1) return -1.0;
  using clock = std::chrono::steady_clock;
  std::atomic<int> flag{0};
  std::atomic<int> state{0};  // 0: not taken, 1: taken by a member, 2: given up by the caller
  // the caller's spin checks the clock every 256 polls only
  const auto wait_until = [&](int value, clock::time_point deadline) {
    for (unsigned polls = 1;; ++polls) {
      if (flag.load(std::memory_order_acquire) == value) return true;
      if (polls % 256 == 0 && clock::now() > deadline) return false;
    }
  };
#pragma omp task default(shared)
  {
    int expected = 0;
    if (state.compare_exchange_strong(expected, 1)) {
      for (int i = 0; i <= trips; ++i) {
        bool given_up = false;
        while (flag.load(std::memory_order_acquire) != 2 * i + 1)
          if (state.load(std::memory_order_relaxed) == 2) {
            given_up = true;
            break;
          }
        if (given_up) break;
        flag.store(2 * i + 2, std::memory_order_release);
      }
    }
  }
  const auto deadline = clock::now() + std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(timeout));
  while (state.load(std::memory_order_acquire) == 0 && clock::now() < deadline) {
  }
  int expected = 0;
  double out = -1.0;
  if (!state.compare_exchange_strong(expected, 2)) {  // a member took the probe
    clock::time_point t0{};
    bool answered = true;
    for (int i = 0; i <= trips && answered; ++i) {
      if (i == 1) t0 = clock::now();  // trip 0 warms the line up
      flag.store(2 * i + 1, std::memory_order_release);
      answered = wait_until(2 * i + 2, deadline);
    }
    if (answered) out = std::chrono::duration<double>(clock::now() - t0).count() / trips;
    else state.store(2, std::memory_order_relaxed);
  }
#pragma omp taskwait
  return out;
#else
  (void)trips;
  (void)timeout;
  return -1.0;
#endif
}

/// Trips and timeout of the probe run_team makes per team (~1-3 us when a member is spinning; a member
/// woken from sleep answers within tens of microseconds).
inline constexpr int kProbeTrips = 8;
inline constexpr double kProbeTimeout = 1e-3;

/// After a probe that no member answered (the other cores busy with other processes: a team would make
/// every CPI wait for a member's next time slice at its closing barrier, ~10 ms against 1.6 ms on one
/// thread, `bench_stages --threads 2` beside a busy loop, 2026-12-22), the next kTeamsSkipped calls of
/// run_team run f() without a team; then a team and its probe are tried again. Every further unanswered
/// probe in a row doubles the skips, up to kTeamsSkipped << kMaxSkipDoublings (4096 calls): on a machine
/// that stays oversubscribed, the ~5-8 ms of a failed probe's team then recur every few seconds of 1 ms
/// CPIs instead of every 65 calls (2 threads pinned to one CPU, 400 Table-1 CPIs: 6 calls above 3 ms,
/// mean +6.6 % over 1 thread, before the doubling). An answered probe resets the doubling. Process-wide.
inline constexpr int kTeamsSkipped = 64;
inline constexpr int kMaxSkipDoublings = 6;
/// Takes one skip if any is left (then run_team calls f() directly).
inline bool take_team_skip() {
  int left = teams_to_skip().load(std::memory_order_relaxed);
  while (left > 0 && !teams_to_skip().compare_exchange_weak(left, left - 1, std::memory_order_relaxed)) {
  }
  return left > 0;
}

/// Runs f() on the calling thread inside a team of n threads (docs/algorithm.md section 7, "Threads"): the
/// other members do not run f; they wait at the team's closing barrier and execute the tasks f creates
/// (the stages' pieces, DSRSIC_TEAM_PIECES). The caller never waits for a member that has not started a
/// task: a member the operating system has descheduled costs no time, and the caller runs the unclaimed
/// pieces itself. Before f() the caller measures its round trip to a member (member_round_trip, ~1-3 us):
/// below kNearRoundTrip the members are near and every loop is cut into pieces (team_pieces); otherwise
/// (far apart, or no member answered within kProbeTimeout) only the loops of team_pieces_any are. The
/// choice never changes a result. A member that does not answer makes the next kTeamsSkipped calls run
/// without a team (take_team_skip; twice as many after each further unanswered probe in a row). Without a team (n <= 1, inside a parallel region, a forked child or no
/// OpenMP), f() runs directly and every stage runs its pieces in turn. Exceptions of f() reach the caller.
template <class F>
auto run_team(int n, F&& f) -> decltype(f()) {
#ifdef _OPENMP
  if (n > 1 && !forked() && !omp_in_parallel() && !take_team_skip()) {
    using R = decltype(f());
    R out{};
    std::exception_ptr err;
#pragma omp parallel num_threads(n)
#pragma omp master
    {
      team_size_slot() = omp_get_num_threads();  // the team may be smaller than asked for
      const int locality = team_locality_setting().load(std::memory_order_relaxed);
      if (!team_tasks()) {
        team_near_slot() = false;  // a team of one: no task, no probe (a task would run at once, here)
      } else if (locality == static_cast<int>(TeamLocality::Measure) ||
                 locality == static_cast<int>(TeamLocality::Unresponsive)) {
        const double rt = locality == static_cast<int>(TeamLocality::Measure)
                              ? member_round_trip(kProbeTrips, kProbeTimeout) : -1.0;
        team_near_slot() = rt >= 0.0 && rt < kNearRoundTrip;
        if (rt < 0.0) {
          const int doublings = std::min(unanswered_probes().fetch_add(1, std::memory_order_relaxed), kMaxSkipDoublings);
          teams_to_skip().store(kTeamsSkipped << doublings, std::memory_order_relaxed);
        } else {
          unanswered_probes().store(0, std::memory_order_relaxed);
        }
      } else {
        team_near_slot() = locality == static_cast<int>(TeamLocality::Near);
      }
      try {
        out = f();
      } catch (...) {
        err = std::current_exception();
      }
      team_size_slot() = 0;
      team_near_slot() = false;
    }
    if (err) std::rethrow_exception(err);
    return out;
  }
#else
  (void)n;
#endif
  return f();
}

}  // namespace dsrsic::detail
