// The team-loop profile (detail/team_profile.hpp), compiled into this file only: DSRSIC_TEAM_PIECES loops
// on more than one runner are recorded under their file:line (no directory), with every piece counted once
// as the caller's or a member's and non-negative times; loops on one runner leave no record.
#ifndef DSRSIC_TEAM_PROFILE
#define DSRSIC_TEAM_PROFILE 1
#endif

#include <atomic>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "dsrsic/detail/openmp.hpp"

namespace {

using dsrsic::detail::run_team;
using dsrsic::detail::team_profile;
using dsrsic::detail::team_profile_reset;
using dsrsic::detail::team_tasks;
using dsrsic::detail::TeamLoopStats;

TEST(TeamProfile, RecordsEveryMultiRunnerLoopWithItsPieces) {
  team_profile_reset();
  std::atomic<int> hits{0};
  bool formed = false;
  run_team(2, [&] {
    formed = team_tasks();
    for (int rep = 0; rep < 3; ++rep) {
      const auto piece = [&](int) DSRSIC_INLINE_LAMBDA {
        volatile double x = 0.0;
        for (int k = 0; k < 2000; ++k) x = x + 1.0;
        hits.fetch_add(1);
      };
      DSRSIC_TEAM_PIECES(8, piece);
    }
    return 0;
  });
  EXPECT_EQ(hits.load(), 24);
  const std::vector<TeamLoopStats> prof = team_profile();
  if (!formed) {  // no OpenMP or no team: every loop ran on one runner
    EXPECT_TRUE(prof.empty());
    return;
  }
  ASSERT_EQ(prof.size(), 1u);
  const TeamLoopStats& s = prof[0];
  EXPECT_EQ(s.site.rfind("test_team_profile.cpp:", 0), 0u) << s.site;
  EXPECT_EQ(s.site.find('/'), std::string::npos) << "no directory in the site name";
  EXPECT_EQ(s.loops, 3);
  EXPECT_EQ(s.caller_pieces + s.member_pieces, 24);
  EXPECT_LE(s.member_tasks, 3);
  for (double t : {s.caller_s, s.wait_s, s.delay_s, s.member_s}) EXPECT_GE(t, 0.0);
  EXPECT_GT(s.caller_s, 0.0);

  team_profile_reset();
  EXPECT_TRUE(team_profile().empty());
  const auto piece = [&](int) DSRSIC_INLINE_LAMBDA { hits.fetch_add(1); };
  DSRSIC_TEAM_PIECES(4, piece);  // outside a team: one runner, no record
  EXPECT_EQ(hits.load(), 28);
  EXPECT_TRUE(team_profile().empty());
}

}  // namespace
