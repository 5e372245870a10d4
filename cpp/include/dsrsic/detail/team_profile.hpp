// Where a CPI's team loses time (docs/algorithm.md section 7), loop by loop: compiled only with
// DSRSIC_TEAM_PROFILE (the CMake option of the same name, OFF by default; `benchmarks/bench_stages
// --team-profile` prints the table). Every DSRSIC_TEAM_PIECES loop that runs on more than one runner adds,
// under its source location, the caller's time in its pieces, the caller's wait at the loop's end for the
// pieces members are still running, the delay from the loop's start to each member's first claim, the
// members' time in their pieces, and how many pieces the caller and the members ran. A caller that waits
// long while the members' pieces take longer than its own points at a slower member core or at data that
// sits in the other core's cache; a long start delay at the hand-over itself.
//
// Without DSRSIC_TEAM_PROFILE the hooks below expand to nothing and this header is not included.
#pragma once

#include <chrono>
#include <cstring>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace dsrsic::detail {

/// Totals of one loop site (file:line of its DSRSIC_TEAM_PIECES) since the last team_profile_reset().
struct TeamLoopStats {
  std::string site;
  long loops = 0;          // loops run on more than one runner
  long caller_pieces = 0;  // pieces the caller ran (its own and the ones it took from members)
  long member_pieces = 0;  // pieces run by other members
  long member_tasks = 0;   // member tasks that a member (not the caller) started
  double caller_s = 0.0;   // caller: from the loop's start to its last piece's end
  double wait_s = 0.0;     // caller: from then to the loop's end (members still in pieces)
  double delay_s = 0.0;    // members: from the loop's start to the task's start
  double member_s = 0.0;   // members: time in their pieces
};

namespace team_profile_detail {

inline double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Registry {
  std::mutex mutex;
  std::map<std::string, TeamLoopStats> sites;
};

inline Registry& registry() {
  static Registry r;
  return r;
}

inline std::string site_name(const char* file, int line) {
  const char* base = std::strrchr(file, '/');  // the file name only: no build path in the output
  return std::string(base ? base + 1 : file) + ":" + std::to_string(line);
}

}  // namespace team_profile_detail

/// One multi-runner DSRSIC_TEAM_PIECES loop; adds its times to the registry when it is destroyed (after
/// the loop's taskgroup).
class TeamLoopRecord {
 public:
  TeamLoopRecord(const char* file, int line) : file_(file), line_(line), t0_(team_profile_detail::now()) {}
  TeamLoopRecord(const TeamLoopRecord&) = delete;
  TeamLoopRecord& operator=(const TeamLoopRecord&) = delete;
  double start() const { return t0_; }
  /// The caller found no piece left to claim after running `pieces`.
  void caller_done(int pieces) {
    t_caller_ = team_profile_detail::now();
    caller_pieces_ = pieces;
  }
  /// A member task started at `start` and ran `pieces` until now (also called when the caller runs the
  /// task itself at the loop's end: its pieces then count as the caller's).
  void member(double start, int pieces) {
    const double end = team_profile_detail::now();
    bool on_caller = true;
#ifdef _OPENMP
    on_caller = omp_get_thread_num() == 0;  // run_team's f() runs on the team's master
#endif
    std::lock_guard<std::mutex> lock(mutex_);
    if (on_caller) {
      late_caller_pieces_ += pieces;
      return;
    }
    ++member_tasks_;
    member_pieces_ += pieces;
    delay_ += start - t0_;
    busy_ += end - start;
  }
  ~TeamLoopRecord() {
    const double t_end = team_profile_detail::now();
    team_profile_detail::Registry& reg = team_profile_detail::registry();
    const std::string site = team_profile_detail::site_name(file_, line_);
    std::lock_guard<std::mutex> lock(reg.mutex);
    TeamLoopStats& s = reg.sites[site];
    s.site = site;
    ++s.loops;
    s.caller_pieces += caller_pieces_ + late_caller_pieces_;
    s.member_pieces += member_pieces_;
    s.member_tasks += member_tasks_;
    s.caller_s += t_caller_ - t0_;
    s.wait_s += t_end - t_caller_;
    s.delay_s += delay_;
    s.member_s += busy_;
  }

 private:
  const char* file_;
  int line_;
  double t0_, t_caller_ = 0.0;
  int caller_pieces_ = 0;
  std::mutex mutex_;
  long late_caller_pieces_ = 0, member_pieces_ = 0, member_tasks_ = 0;
  double delay_ = 0.0, busy_ = 0.0;
};

/// The totals of every loop site since the last reset, sorted by site.
inline std::vector<TeamLoopStats> team_profile() {
  team_profile_detail::Registry& reg = team_profile_detail::registry();
  std::lock_guard<std::mutex> lock(reg.mutex);
  std::vector<TeamLoopStats> out;
  for (const auto& kv : reg.sites) out.push_back(kv.second);
  return out;
}

/// Clears the totals.
inline void team_profile_reset() {
  team_profile_detail::Registry& reg = team_profile_detail::registry();
  std::lock_guard<std::mutex> lock(reg.mutex);
  reg.sites.clear();
}

}  // namespace dsrsic::detail

#define DSRSIC_TEAM_PROFILE_LOOP(REC) ::dsrsic::detail::TeamLoopRecord REC(__FILE__, __LINE__)
#define DSRSIC_TEAM_PROFILE_MEMBER_START(REC, T) const double T = ::dsrsic::detail::team_profile_detail::now()
#define DSRSIC_TEAM_PROFILE_MEMBER_END(REC, T, N) REC.member(T, N)
#define DSRSIC_TEAM_PROFILE_CALLER_DONE(REC, N) REC.caller_done(N)
