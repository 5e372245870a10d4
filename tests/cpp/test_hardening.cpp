// Hardened value types and crb (issue 12): derived quantities that overflow a double (2 pi / lambda, the
// aperture phase, 1 / fs, K / fs, |alpha|^2, a grid's span and step, the target phase over the CPI, the FIM),
// a SearchGrid point count beyond 64 bits and crb work beyond its limits throw std::invalid_argument naming
// the field; the OpenMP fork handler makes a forked child run parallel regions on one thread.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "dsrsic/detail/openmp.hpp"
#include "dsrsic/dsrsic.hpp"
#include "support.hpp"

namespace {

using namespace dsrsic;

TEST(Hardening, UlaDerivedQuantities) {
  EXPECT_INVALID(Ula(16, 0.1, 5e-324), "wavelength");  // k0 = inf
  EXPECT_INVALID(Ula(16, 1e308, 0.2), "spacing");      // (M-1) d = inf
  EXPECT_INVALID(Ula(2, 1e300, 1e-10), "spacing");     // k0 (M-1) d = inf
  const Ula tiny(16, 0.1, 1e-300);
  EXPECT_TRUE(std::isfinite(tiny.wavenumber()));
}

TEST(Hardening, SamplingDerivedQuantities) {
  EXPECT_INVALID(Sampling(5e-324, 100), "fs");            // 1 / fs = inf
  EXPECT_INVALID(Sampling(1e-307, 2147483647), "fs");     // K / fs = inf
  EXPECT_TRUE(std::isfinite(Sampling(1e-300, 10).duration()));
}

TEST(Hardening, TargetAmplitudePower) {
  EXPECT_INVALID(Target(0.0, 0.0, 0.0, 0.0, {1e200, 0.0}), "amplitude");
  EXPECT_NO_THROW(Target(0.0, 0.0, 0.0, 0.0, {1e150, 1e150}));
}

TEST(Hardening, GridSpanStepAndDistinctPoints) {
  EXPECT_INVALID(Grid(-1e308, 1e308, 3), "span");
  EXPECT_INVALID(Grid(1.0, 1.0 + 1e-15, 100), "not distinct");
  EXPECT_INVALID(Grid(0.0, 1.0, kMaxGridPoints + 1), "Grid.n");
  const Grid g(-1e307, 1e307, 3);
  for (double p : g.points()) EXPECT_TRUE(std::isfinite(p));
  EXPECT_EQ(g.point(1), 0.0);
}

TEST(Hardening, SearchGridSizeOverflow) {
  const Grid big(-1.0, 1.0, 1000000), theta(-80.0, 80.0, 1000000);
  EXPECT_INVALID(SearchGrid(theta, big, big, big), "overflows a 64-bit integer");
  const SearchGrid ok(theta, big, Grid(-1.0, 1.0, 1000), Grid(-1.0, 1.0, 3));
  EXPECT_EQ(ok.size(), 1000000LL * 1000000LL * 1000LL * 3LL);
}

TEST(Hardening, PhaseOverflowNamed) {
  const Ula ula(4, 0.1, 0.2);
  const Sampling s(2e5, 200);
  EXPECT_INVALID(check_phase_finite(ula, s, Target(0.0, 0.0, 0.0, 1e308), "targets[0]"), "targets[0].a_r");
  EXPECT_INVALID(check_phase_finite(ula, s, Target(0.0, 0.0, 1e308, 0.0), "t"), "t.v_r");
  EXPECT_INVALID(check_phase_finite(ula, s, Target(0.0, 1e308, 0.0, 0.0), ""), "omega_e");
  EXPECT_NO_THROW(check_phase_finite(ula, s, Target(10.0, 0.5, 8000.0, 100.0), "t"));
}

TEST(Hardening, CrbLimitsRefusedUpFront) {
  const Ula ula(4, 0.1, 0.2);
  const Sampling s(2e5, 200);
  CrbOptions o;
  o.noise_power = 1e-320;
  EXPECT_INVALID((crb(ula, s, {Target(10.0)}, o)), "noise_power");
  o.noise_power = 1e-150;
  EXPECT_INVALID((crb(ula, s, {Target(10.0, 0.0, 0.0, 0.0, {1e150, 0.0})}, o)), "Fisher information overflows");
  o.noise_power = 1.0;
  EXPECT_INVALID((crb(ula, s, {Target(0.0, 0.0, 0.0, 1e308)}, o)), "targets[0].a_r");
  EXPECT_INVALID(crb(ula, s, std::vector<Target>(257, Target(0.0)), o), "at most 256");
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_INVALID((crb(Ula(2147483647, 0.1, 0.2), s, {Target(10.0), Target(-20.0, 0.0, 100.0)}, o)), "phasor steps");
  EXPECT_INVALID((crb(ula, Sampling(2e5, 1 << 27), {Target(10.0), Target(-20.0)}, o)), "phasor steps");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
}

// A child forked after a multi-threaded region runs its own parallel regions (on one thread) instead of
// blocking on the parent's dead libgomp pool.
TEST(Hardening, ForkChildAfterParallelRegion) {
  ASSERT_TRUE(detail::register_fork_handler());
  const Ula ula(8, 0.1, 0.2);
  const Sampling s(2e6, 2000);
  const std::vector<Target> t{Target(12.0, 0.1, 1200.0, 20.0, {2.0, 0.0})};
  const CMatrix parent = simulate(ula, s, t, 1.0, 5, 2);
  EXPECT_FALSE(detail::forked());
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    alarm(60);  // a regression ends the child instead of hanging the test
    const CMatrix child = simulate(ula, s, t, 1.0, 5, 2);
    const bool ok = detail::forked() && detail::resolve_threads(2) == 1 && child == parent;
    _exit(ok ? 0 : 3);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "child ended by signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

}  // namespace
