// One CPI's team (detail/openmp.hpp, docs/algorithm.md section 7): run_team runs f on the calling thread,
// returns its value, passes its exceptions on, falls back to a direct call where no team can form; the
// tasks f creates all run exactly once, also with more pieces than members; a slow member's pieces go to the
// caller (PieceClaims); ChildTasks waits for a deferred task when an exception unwinds.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "dsrsic/detail/openmp.hpp"

namespace {

using dsrsic::detail::ChildTasks;
using dsrsic::detail::piece_begin;
using dsrsic::detail::PieceClaims;
using dsrsic::detail::run_team;
using dsrsic::detail::member_round_trip;
using dsrsic::detail::ScopedTeamLocality;
using dsrsic::detail::set_team_locality;
using dsrsic::detail::team_near;
using dsrsic::detail::team_pieces;
using dsrsic::detail::team_pieces_any;
using dsrsic::detail::TeamLocality;
using dsrsic::detail::team_tasks;
using dsrsic::detail::team_width;

TEST(Team, RunsOnTheCallingThreadAndReturnsTheValue) {
  const ScopedTeamLocality near(TeamLocality::Near);  // teams form, whatever this machine measures
  for (int n : {1, 2, 3}) {
    const std::thread::id caller = std::this_thread::get_id();
    bool same = false, in_team = false;
    int width = 0;
    const int v = run_team(n, [&] {
      same = std::this_thread::get_id() == caller;
      in_team = team_tasks();
      width = team_width();
      return 7 * n;
    });
    EXPECT_EQ(v, 7 * n);
    EXPECT_TRUE(same) << "n = " << n;
#ifdef _OPENMP
    EXPECT_EQ(in_team, n > 1) << "n = " << n;
    EXPECT_EQ(width, n) << "one task per member";
#else
    EXPECT_FALSE(in_team);
#endif
    EXPECT_FALSE(team_tasks()) << "the flag is cleared after the team";
    EXPECT_EQ(team_width(), 1);
  }
}

TEST(Team, PassesExceptionsOnAndClearsTheFlag) {
  const ScopedTeamLocality near(TeamLocality::Near);  // teams form, whatever this machine measures
  try {
    run_team(2, []() -> int { throw std::invalid_argument("X: expected shape (16, 25000), got (16, 3)"); });
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "X: expected shape (16, 25000), got (16, 3)");
  }
  EXPECT_FALSE(team_tasks());
  EXPECT_EQ(run_team(2, [] { return 1; }), 1) << "a team forms again after an exception";
}

TEST(Team, EveryPieceIndexRunsExactlyOnce) {
  const ScopedTeamLocality near(TeamLocality::Near);  // teams form, whatever this machine measures
  // DSRSIC_TEAM_PIECES over n = 0, 1, 3, 1000 iterations of unequal length, cut into 1, 2, 3, team_width()
  // and team_pieces_any(n) pieces, on teams of 1-4: each index is counted once, whatever member ran its piece
  for (int n : {0, 1, 3, 1000})
    for (int threads : {1, 2, 4})
      for (int cut : {1, 2, 3, -1, -2}) {
        std::vector<std::atomic<int>> hits(static_cast<std::size_t>(n));
        std::atomic<int> pieces_run{0};
        int pieces = 0;
        run_team(threads, [&] {
#ifdef _OPENMP
          EXPECT_EQ(team_width(), threads);
#endif
          pieces = cut == -1 ? team_width() : cut == -2 ? team_pieces_any(n) : cut;
          const auto piece = [&](int pk) DSRSIC_INLINE_LAMBDA {
            pieces_run.fetch_add(1);
            for (int i = piece_begin(pk, pieces, n); i < piece_begin(pk + 1, pieces, n); ++i) {
              volatile double x = 0.0;
              for (int k = 0; k < (i % 7) * 100; ++k) x = x + 1.0;
              hits[i].fetch_add(1);
            }
          };
          DSRSIC_TEAM_PIECES(pieces, piece);
          return 0;
        });
        EXPECT_EQ(pieces_run.load(), pieces) << "n = " << n << ", threads " << threads;
        for (int i = 0; i < n; ++i)
          ASSERT_EQ(hits[i].load(), 1) << "n = " << n << ", threads " << threads << ", pieces " << pieces << ", i " << i;
      }
  EXPECT_EQ(piece_begin(0, 3, 10), 0);
  EXPECT_EQ(piece_begin(1, 3, 10), 3);
  EXPECT_EQ(piece_begin(3, 3, 10), 10);
}

TEST(Team, TeamPiecesIsOneOutsideATeamAndAtMostFourPerMember) {
  EXPECT_EQ(team_pieces(1000), 1);
  EXPECT_EQ(team_pieces_any(1000), 1);
  {
    const ScopedTeamLocality near(TeamLocality::Near);
    run_team(2, [] {
      const bool team = team_tasks();  // false in a serial build: one piece everywhere
      EXPECT_EQ(team_near(), team);
      EXPECT_EQ(team_pieces(0), 1);
      EXPECT_EQ(team_pieces(1), 1);
      EXPECT_EQ(team_pieces(5), team ? 5 : 1);
      EXPECT_EQ(team_pieces(1000), team ? 8 : 1);
      return 0;
    });
  }
  {
    // far members: one piece for the working-data loops, all of them for the loops of team_pieces_any
    const ScopedTeamLocality far(TeamLocality::Far);
    run_team(2, [] {
      const bool team = team_tasks();
      EXPECT_FALSE(team_near());
      EXPECT_EQ(team_pieces(1000), 1);
      EXPECT_EQ(team_pieces_any(5), team ? 5 : 1);
      EXPECT_EQ(team_pieces_any(1000), team ? 8 : 1);
      return 0;
    });
  }
  EXPECT_FALSE(team_near()) << "cleared after the team";
}

TEST(Team, AnUnansweredProbeRunsTheNextCallsWithoutATeam) {
  // a probe no member answers (the other cores busy) skips the team for the next kTeamsSkipped calls,
  // then a team forms again
  bool first = false;
  dsrsic::detail::teams_to_skip().store(0);
  dsrsic::detail::unanswered_probes().store(0);  // the first unanswered probe in a row
  set_team_locality(TeamLocality::Unresponsive);  // not scoped: a scope's end would clear the skips
  run_team(2, [&] {
    first = team_tasks();
    EXPECT_FALSE(team_near());
    return 0;
  });
  if (!first) {  // no team at all (serial build, forked child): nothing to skip
    EXPECT_EQ(dsrsic::detail::teams_to_skip().load(), 0);
    set_team_locality(TeamLocality::Measure);
    return;
  }
  set_team_locality(TeamLocality::Near);  // no probe below: only the skips decide (kept by this call)
  for (int i = 0; i < dsrsic::detail::kTeamsSkipped; ++i)
    ASSERT_FALSE(run_team(2, [] { return team_tasks(); })) << "call " << i << " after the unanswered probe";
  EXPECT_TRUE(run_team(2, [] { return team_tasks() && team_near(); })) << "a team again after the skips";
  EXPECT_EQ(dsrsic::detail::teams_to_skip().load(), 0);
  set_team_locality(TeamLocality::Measure);
}

TEST(Team, UnansweredProbesInARowDoubleTheSkipsAndAnAnsweredOneResetsThem) {
  // each further unanswered probe in a row doubles the calls without a team, up to kMaxSkipDoublings
  // doublings; an answered probe resets them
  namespace d = dsrsic::detail;
  d::teams_to_skip().store(0);
  d::unanswered_probes().store(0);
  set_team_locality(TeamLocality::Unresponsive);
  bool team = false;
  for (int k = 0; k <= d::kMaxSkipDoublings + 1; ++k) {
    d::teams_to_skip().store(0);  // as if the previous skips had run out
    run_team(2, [&] {
      team = team_tasks();
      return 0;
    });
    if (!team) break;  // no team at all (serial build, forked child): nothing to skip
    EXPECT_EQ(d::teams_to_skip().load(), d::kTeamsSkipped << std::min(k, d::kMaxSkipDoublings)) << "probe " << k;
  }
  if (team) {
    EXPECT_EQ(d::unanswered_probes().load(), d::kMaxSkipDoublings + 2);
    d::teams_to_skip().store(0);
    set_team_locality(TeamLocality::Measure);
    run_team(2, [] { return 0; });  // a measured probe
    if (d::teams_to_skip().load() == 0) {  // the member answered it (not on a loaded machine)
      EXPECT_EQ(d::unanswered_probes().load(), 0);
    } else {
      EXPECT_EQ(d::teams_to_skip().load(), d::kTeamsSkipped << d::kMaxSkipDoublings);  // capped
    }
  }
  d::teams_to_skip().store(0);
  d::unanswered_probes().store(0);
  set_team_locality(TeamLocality::Measure);
}

TEST(Team, MemberRoundTripIsMeasuredInsideATeamOnly) {
  const ScopedTeamLocality near(TeamLocality::Near);  // the team forms; the test's own probe measures
  EXPECT_EQ(member_round_trip(8, 0.1), -1.0) << "outside a team";
  double rt = -2.0;
  bool team = false;
  run_team(2, [&] {
    team = team_tasks();
    // the fastest of five probes (a generous timeout each: a member of an idle team takes the probe);
    // one probe whose member is descheduled meanwhile averages in a time slice of the other process
    for (int probe = 0; probe < 5; ++probe) {
      const double t = member_round_trip(20, 1.0);
      if (t >= 0.0 && (rt < 0.0 || t < rt)) rt = t;
    }
    return 0;
  });
  if (!team) {
    EXPECT_EQ(rt, -2.0) << "member_round_trip measured outside a team";
    return;
  }
  if (rt < 0.0) GTEST_SKIP() << "no member answered within 1 s (a loaded machine)";
  EXPECT_GT(rt, 0.0);
  // in seconds: nanoseconds to microseconds on idle cores, up to a time slice (milliseconds) of another
  // process on the member's core (seen: 4.4 ms for one 100-trip probe while a benchmark ran beside)
  EXPECT_LT(rt, 0.1) << "a cache-line round trip, in seconds";
}

TEST(Team, PieceClaimsTakeTheOwnShareFromTheFrontThenTheOthersFromTheBack) {
  // shares of 10 pieces for 3 runners: [0, 3), [3, 6), [6, 10)
  PieceClaims claims(10, 3);
  std::vector<int> order;
  for (int k; (k = claims.next(0)) >= 0;) order.push_back(k);
  EXPECT_EQ(order, (std::vector<int>{0, 1, 2, 5, 4, 3, 9, 8, 7, 6}));
  EXPECT_EQ(claims.next(1), -1);
  EXPECT_EQ(claims.next(2), -1);
  PieceClaims two(5, 2);  // [0, 2), [2, 5)
  EXPECT_EQ(two.next(1), 2);
  EXPECT_EQ(two.next(0), 0);
  EXPECT_EQ(two.next(0), 1);
  EXPECT_EQ(two.next(0), 4);  // runner 0 is done with its share: the back of runner 1's
  EXPECT_EQ(two.next(1), 3);
  EXPECT_EQ(two.next(1), -1);
  EXPECT_EQ(two.next(0), -1);
  PieceClaims wide(7, 9);  // more runners than the inline shares, some with empty shares
  std::vector<int> seen;
  for (int s = 8; s >= 0; --s)
    for (int k; (k = wide.next(s)) >= 0;) seen.push_back(k);
  std::sort(seen.begin(), seen.end());
  EXPECT_EQ(seen, (std::vector<int>{0, 1, 2, 3, 4, 5, 6}));
}

TEST(Team, ASlowMembersPiecesGoToTheCaller) {
  const ScopedTeamLocality near(TeamLocality::Near);  // teams form, whatever this machine measures
  // 8 pieces on a team of 2 whose member takes 100 ms per piece: the caller, done with its own share in
  // microseconds, takes the member's unstarted pieces from the back, so the member runs at most the one it
  // started
#ifndef _OPENMP
  GTEST_SKIP() << "without OpenMP the caller runs every piece";
#else
  std::atomic<int> by_caller{0}, by_member{0};
  std::vector<std::atomic<int>> hits(8);
  run_team(2, [&] {
    if (!team_tasks()) return 0;  // no team could form (a forked child): nothing to test
    const auto piece = [&](int pk) DSRSIC_INLINE_LAMBDA {
      hits[pk].fetch_add(1);
      if (omp_get_thread_num() == 0) {
        by_caller.fetch_add(1);
      } else {
        by_member.fetch_add(1);
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
    };
    DSRSIC_TEAM_PIECES(8, piece);
    return 0;
  });
  if (by_caller.load() + by_member.load() == 0) GTEST_SKIP() << "no team formed";
  for (int k = 0; k < 8; ++k) EXPECT_EQ(hits[k].load(), 1) << "piece " << k;
  EXPECT_LE(by_member.load(), 1);
  EXPECT_GE(by_caller.load(), 7);
#endif
}

TEST(Team, PiecesDoNotWaitForTheCallersOtherTasks) {
  const ScopedTeamLocality near(TeamLocality::Near);  // teams form, whatever this machine measures
  // the pieces' taskgroup waits for the pieces only: a slow task created before them is still running
  // when they are done (a taskwait there would have waited for it)
#ifndef _OPENMP
  GTEST_SKIP() << "without OpenMP every task runs when it is created";
#endif
  std::atomic<bool> slow_done{false};
  bool done_after_pieces = true;
  run_team(2, [&] {
    ChildTasks guard;
#pragma omp task default(shared) if (team_tasks())
    {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      slow_done.store(true);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // let the member start the slow task
    const auto piece = [&](int) DSRSIC_INLINE_LAMBDA {};
    DSRSIC_TEAM_PIECES(2, piece);
    done_after_pieces = slow_done.load();
    return 0;
  });
  EXPECT_FALSE(done_after_pieces);
  EXPECT_TRUE(slow_done.load()) << "ChildTasks waited for it at the end";
}

TEST(Team, InsideAParallelRegionFIsCalledDirectly) {
  // estimate_batch's CPIs: a team inside a parallel region would be nested; run_team calls f instead
  std::atomic<int> calls{0}, flagged{0};
#pragma omp parallel num_threads(2)
  {
    run_team(2, [&] {
      calls.fetch_add(1);
      if (team_tasks()) flagged.fetch_add(1);
      return 0;
    });
  }
  EXPECT_GE(calls.load(), 1);
  EXPECT_EQ(flagged.load(), 0);
}

TEST(Team, ChildTasksWaitsForTheTaskAlsoWhenAnExceptionUnwinds) {
  const ScopedTeamLocality near(TeamLocality::Near);  // teams form, whatever this machine measures
  // the deferred task writes to the caller's frame; after the guard's scope (left normally or by an
  // exception) it has finished
  for (bool throws : {false, true}) {
    std::atomic<bool> done{false};
    bool seen = false;
    run_team(2, [&] {
      try {
        ChildTasks guard;
#pragma omp task default(shared) if (team_tasks())
        {
          std::this_thread::sleep_for(std::chrono::milliseconds(100));
          done.store(true);
        }
        if (throws) throw std::runtime_error("interrupted");
      } catch (const std::runtime_error&) {
      }
      seen = done.load();
      return 0;
    });
    EXPECT_TRUE(seen) << "throws = " << throws;
  }
}

}  // namespace
