// One CPI's team (detail/openmp.hpp, docs/algorithm.md section 7): run_team runs f on the calling thread,
// returns its value, passes its exceptions on, falls back to a direct call where no team can form; the
// tasks f creates all run exactly once; ChildTasks waits for a deferred task when an exception unwinds.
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
using dsrsic::detail::run_team;
using dsrsic::detail::team_tasks;
using dsrsic::detail::team_width;

TEST(Team, RunsOnTheCallingThreadAndReturnsTheValue) {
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
  // DSRSIC_TEAM_PIECES over n = 0, 1, 3, 1000 iterations of unequal length on teams of 1-4: each index is
  // counted once, whatever member ran its piece
  for (int n : {0, 1, 3, 1000})
    for (int threads : {1, 2, 4}) {
      std::vector<std::atomic<int>> hits(static_cast<std::size_t>(n));
      run_team(threads, [&] {
        const int tw = team_width();
        EXPECT_EQ(tw, threads);
        const auto piece = [&](int pk) DSRSIC_INLINE_LAMBDA {
          for (int i = piece_begin(pk, tw, n); i < piece_begin(pk + 1, tw, n); ++i) {
            volatile double x = 0.0;
            for (int k = 0; k < (i % 7) * 100; ++k) x = x + 1.0;
            hits[i].fetch_add(1);
          }
        };
        DSRSIC_TEAM_PIECES(tw, piece);
        return 0;
      });
      for (int i = 0; i < n; ++i) ASSERT_EQ(hits[i].load(), 1) << "n = " << n << ", threads " << threads << ", i " << i;
    }
  EXPECT_EQ(piece_begin(0, 3, 10), 0);
  EXPECT_EQ(piece_begin(1, 3, 10), 3);
  EXPECT_EQ(piece_begin(3, 3, 10), 10);
}

TEST(Team, PiecesDoNotWaitForTheCallersOtherTasks) {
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
          std::this_thread::sleep_for(std::chrono::milliseconds(30));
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
