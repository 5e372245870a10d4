// Argument validation of the value types (Ula, Sampling, Target, Grid, SearchGrid), Options::validate,
// the Estimator constructor and Estimator::estimate: every bad input throws std::invalid_argument whose
// what() names the offending field (house style point 5). Also Grid point placement (exact end points).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include "dsrsic/dsrsic.hpp"
#include "dsrsic/detail/constants.hpp"

#include "support.hpp"

namespace {

using namespace dsrsic;

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();


TEST(Geometry, UlaValidation) {
  EXPECT_INVALID(Ula(0, 0.1, 0.2), "n_sensors");
  EXPECT_INVALID(Ula(-2, 0.1, 0.2), "n_sensors");
  EXPECT_INVALID(Ula(4, 0.0, 0.2), "spacing");
  EXPECT_INVALID(Ula(4, -0.1, 0.2), "spacing");
  EXPECT_INVALID(Ula(4, kNaN, 0.2), "spacing");
  EXPECT_INVALID(Ula(4, kInf, 0.2), "spacing");
  EXPECT_INVALID(Ula(4, 0.1, kInf), "wavelength");
  EXPECT_INVALID(Ula(4, 0.1, 0.0), "wavelength");
  EXPECT_INVALID(Ula(4, 0.1, kNaN), "wavelength");
  const Ula ula(1, 0.1, 0.2);  // M = 1 is valid
  EXPECT_EQ(ula.n_sensors, 1);
  EXPECT_DOUBLE_EQ(Ula(16, 0.1, 0.2).wavenumber(), 2.0 * dsrsic::detail::kPi / 0.2);
}

TEST(Geometry, SamplingValidation) {
  EXPECT_INVALID(Sampling(0.0, 100), "fs");
  EXPECT_INVALID(Sampling(-1.0e6, 100), "fs");
  EXPECT_INVALID(Sampling(kNaN, 100), "fs");
  EXPECT_INVALID(Sampling(kInf, 100), "fs");
  EXPECT_INVALID(Sampling(1.0e6, 0), "n_snapshots");
  EXPECT_INVALID(Sampling(1.0e6, -5), "n_snapshots");
  EXPECT_DOUBLE_EQ(Sampling(25.0e6, 25000).duration(), 1.0e-3);
  EXPECT_EQ(Sampling(1.0, 1).n_snapshots, 1);
}

TEST(Geometry, TargetValidation) {
  EXPECT_INVALID(Target(90.5), "theta0_deg");
  EXPECT_INVALID(Target(-90.01), "theta0_deg");
  EXPECT_INVALID(Target(kNaN), "theta0_deg");
  EXPECT_INVALID(Target(0.0, kNaN), "omega_e");
  EXPECT_INVALID(Target(0.0, 0.0, kInf), "v_r");
  EXPECT_INVALID(Target(0.0, 0.0, kNaN), "v_r");
  EXPECT_INVALID(Target(0.0, 0.0, 0.0, -kInf), "a_r");
  EXPECT_INVALID(Target(0.0, 0.0, 0.0, 0.0, {kNaN, 0.0}), "amplitude");
  EXPECT_INVALID(Target(0.0, 0.0, 0.0, 0.0, {0.0, kInf}), "amplitude");
  // Aggregate-style edits are caught by validate(), which prefixes the caller's name.
  Target t;
  t.v_r = kNaN;
  EXPECT_INVALID(t.validate("targets[3]"), "targets[3].v_r");
  EXPECT_NO_THROW(Target(90.0, -0.5, 8000.0, 100.0, {0.3, -0.2}));
  EXPECT_NO_THROW(Target(-90.0));
}

TEST(Geometry, GridValidation) {
  EXPECT_INVALID(Grid(1.0, 0.0, 5), "lo <= hi");  // inverted
  EXPECT_INVALID(Grid(0.0, 1.0, 0), "Grid.n");
  EXPECT_INVALID(Grid(0.0, 1.0, -3), "Grid.n");
  EXPECT_INVALID(Grid(0.0, 1.0, 1), "n = 1");       // n = 1 needs lo == hi
  EXPECT_INVALID(Grid(2.0, 2.0, 3), "lo < hi");     // n > 1 needs lo < hi
  EXPECT_INVALID(Grid(kNaN, 1.0, 3), "finite");
  EXPECT_INVALID(Grid(0.0, kInf, 3), "finite");
  EXPECT_NO_THROW(Grid(2.0, 2.0, 1));
}

TEST(Geometry, SearchGridRejectsThetaBeyond90) {
  const Grid w(-0.5, 0.5, 3), v(-100.0, 100.0, 3), a(0.0, 0.0, 1);
  EXPECT_INVALID(SearchGrid(Grid(-90.0, 90.5, 11), w, v, a), "theta0_deg");
  EXPECT_INVALID(SearchGrid(Grid(-95.0, 0.0, 11), w, v, a), "theta0_deg");
  EXPECT_NO_THROW(SearchGrid(Grid(-90.0, 90.0, 11), w, v, a));
}

TEST(Geometry, GridPointsAreUniformWithExactEndPoints) {
  const Grid g(-90.0, 90.0, 361);
  const std::vector<double> p = g.points();
  ASSERT_EQ(p.size(), 361u);
  EXPECT_EQ(p.front(), -90.0);
  EXPECT_EQ(p.back(), 90.0);
  EXPECT_EQ(g.step(), 0.5);
  for (int i = 0; i < g.n; ++i) {
    EXPECT_EQ(p[i], g.point(i));
    EXPECT_NEAR(p[i], -90.0 + 0.5 * i, 1e-12);  // uniform spacing, 1e-12 absolute
  }
  // An end point that lo + (n-1) step misses in floating point: -2 + 2 * 0.55 = -0.8999999999999999.
  const Grid h(-2.0, -0.9, 3);
  ASSERT_NE(h.lo + 2 * h.step(), -0.9);  // the premise of this check
  EXPECT_EQ(h.points().front(), -2.0);
  EXPECT_EQ(h.points().back(), -0.9);
  EXPECT_EQ(h.point(2), -0.9);
  const Grid one(3.25, 3.25, 1);
  EXPECT_EQ(one.points(), std::vector<double>{3.25});
  EXPECT_EQ(one.step(), 0.0);
  // Index outside [0, n): a logic_error (invalid_argument today; out_of_range per house style 5).
  EXPECT_THROW(g.point(-1), std::logic_error);
  EXPECT_THROW(g.point(361), std::logic_error);
}

TEST(Geometry, DefaultSearchGridCoversSpecBounds) {
  // SPEC section 2: at least theta0 in [-90, 90], omega_e in [-0.5, 0.5], v_r in [-8000, 8000],
  // a_r in [-100, 100]; docs/algorithm.md section 3 fixes the steps.
  const SearchGrid g;
  EXPECT_LE(g.theta0_deg.lo, -90.0);
  EXPECT_GE(g.theta0_deg.hi, 90.0);
  EXPECT_LE(g.omega_e.lo, -0.5);
  EXPECT_GE(g.omega_e.hi, 0.5);
  EXPECT_LE(g.v_r.lo, -8000.0);
  EXPECT_GE(g.v_r.hi, 8000.0);
  EXPECT_LE(g.a_r.lo, -100.0);
  EXPECT_GE(g.a_r.hi, 100.0);
  EXPECT_EQ(g.theta0_deg.step(), 0.5);
  EXPECT_EQ(g.omega_e.step(), 0.25);
  EXPECT_EQ(g.v_r.step(), 50.0);
  EXPECT_EQ(g.a_r.step(), 100.0);
  EXPECT_EQ(g.size(), 361LL * 5 * 321 * 3);
}

TEST(Geometry, OptionsValidateNamesEachBadField) {
  EXPECT_NO_THROW(Options{}.validate());
  auto bad = [](auto edit) {
    Options o;
    edit(o);
    return o;
  };
  EXPECT_INVALID(bad([](Options& o) { o.beam_spacing_deg = 0.0; }).validate(), "beam_spacing_deg");
  EXPECT_INVALID(bad([](Options& o) { o.beam_spacing_deg = -10.0; }).validate(), "beam_spacing_deg");
  EXPECT_INVALID(bad([](Options& o) { o.beam_spacing_deg = kNaN; }).validate(), "beam_spacing_deg");
  EXPECT_INVALID(bad([](Options& o) { o.beam_spacing_deg = kInf; }).validate(), "beam_spacing_deg");
  EXPECT_INVALID(bad([](Options& o) { o.decimation = -1; }).validate(), "decimation");
  EXPECT_INVALID(bad([](Options& o) { o.max_decimation_loss_db = 0.0; }).validate(), "max_decimation_loss_db");
  EXPECT_INVALID(bad([](Options& o) { o.max_decimation_loss_db = 3.01; }).validate(), "max_decimation_loss_db");
  EXPECT_INVALID(bad([](Options& o) { o.max_decimation_loss_db = kNaN; }).validate(), "max_decimation_loss_db");
  EXPECT_INVALID(bad([](Options& o) { o.max_thinning_loss_db = -0.01; }).validate(), "max_thinning_loss_db");
  EXPECT_INVALID(bad([](Options& o) { o.max_thinning_loss_db = 3.5; }).validate(), "max_thinning_loss_db");
  EXPECT_INVALID(bad([](Options& o) { o.max_thinning_loss_db = kNaN; }).validate(), "max_thinning_loss_db");
  EXPECT_INVALID(bad([](Options& o) { o.max_refine_iterations = 0; }).validate(), "max_refine_iterations");
  EXPECT_INVALID(bad([](Options& o) { o.refine_step_tol = 0.0; }).validate(), "refine_step_tol");
  EXPECT_INVALID(bad([](Options& o) { o.refine_step_tol = -1e-7; }).validate(), "refine_step_tol");
  EXPECT_INVALID(bad([](Options& o) { o.refine_step_tol = kNaN; }).validate(), "refine_step_tol");
  EXPECT_INVALID(bad([](Options& o) { o.backfit_cycles = -1; }).validate(), "backfit_cycles");
  EXPECT_INVALID(bad([](Options& o) { o.n_threads = -1; }).validate(), "n_threads");
  // Edges that are valid.
  EXPECT_NO_THROW(bad([](Options& o) { o.max_decimation_loss_db = 3.0; }).validate());
  EXPECT_NO_THROW(bad([](Options& o) { o.backfit_cycles = 0; }).validate());
  EXPECT_NO_THROW(bad([](Options& o) { o.max_thinning_loss_db = 0.0; }).validate());  // 0 = no thinning
  EXPECT_NO_THROW(bad([](Options& o) { o.beam_spacing_deg = 1e-3; }).validate());
}

TEST(Geometry, OptionsDefaultsAreDocumented) {
  // the values documented in options.hpp and docs/algorithm.md
  const Options o;
  EXPECT_FALSE(o.beam_spacing_deg.has_value());
  EXPECT_TRUE(o.refine);
  EXPECT_EQ(o.decimation, 0);
  EXPECT_EQ(o.max_decimation_loss_db, 0.05);
  EXPECT_EQ(o.backfit_cycles, 1);
  EXPECT_EQ(o.max_thinning_loss_db, 0.01);
  EXPECT_TRUE(o.use_fft);
  EXPECT_EQ(o.max_refine_iterations, 30);
  EXPECT_EQ(o.refine_step_tol, 1e-3);
  EXPECT_EQ(o.search, Search::Decomposed);
  EXPECT_EQ(o.false_alarm, 1e-3);
  EXPECT_EQ(o.max_targets, 8);
  EXPECT_EQ(o.n_threads, 0);
}

// A small estimator: M = 4, K = 100, fs = 1 MHz, full-rate working data (capacity M K' = 400).
SearchGrid small_grid() {
  return SearchGrid(Grid(-30.0, 30.0, 13), Grid(0.0, 0.0, 1), Grid(-1000.0, 1000.0, 11), Grid(0.0, 0.0, 1));
}

TEST(Geometry, EstimatorConstructorValidates) {
  const Ula ula(4, 0.1, 0.2);
  const Sampling s(1.0e6, 100);
  Options o;
  o.decimation = 7;  // does not divide K = 100
  EXPECT_INVALID(Estimator(ula, s, small_grid(), o), "decimation");
  o.decimation = 200;  // larger than K
  EXPECT_INVALID(Estimator(ula, s, small_grid(), o), "decimation");
  o.decimation = 100;  // K' = 1: too few working samples for the model (at least 4)
  EXPECT_INVALID(Estimator(ula, s, small_grid(), o), "at least 4");
  o.decimation = 50;  // K' = 2
  EXPECT_INVALID(Estimator(ula, s, small_grid(), o), "leaves K / D = 2");
  o.decimation = 25;  // K' = 4, the floor
  EXPECT_NO_THROW(Estimator(ula, s, small_grid(), o));
  o.decimation = 0;
  o.max_refine_iterations = 0;  // the constructor runs Options::validate
  EXPECT_INVALID(Estimator(ula, s, small_grid(), o), "max_refine_iterations");
}

TEST(Geometry, EstimateRejectsBadInput) {
  const Ula ula(4, 0.1, 0.2);
  const Sampling s(1.0e6, 100);
  Options o;
  o.decimation = 1;
  const Estimator est(ula, s, small_grid(), o);
  const CMatrix x = CMatrix::Zero(4, 100);
  EXPECT_INVALID(est.estimate(CMatrix(CMatrix::Zero(100, 4)), 1), "X:");  // transposed
  EXPECT_INVALID(est.estimate(CMatrix(CMatrix::Zero(4, 99)), 1), "X:");
  EXPECT_INVALID(est.estimate(CMatrix(CMatrix::Zero(3, 100)), 1), "X:");
  EXPECT_INVALID(est.estimate(x, -1), "n_targets");
  EXPECT_INVALID(est.estimate(x, 134), "unidentifiable");  // > M K' / 3 = 133 (6 unknowns in 2 M K' data)
  CMatrix xn = x;
  xn(2, 17) = {std::numeric_limits<double>::quiet_NaN(), 0.0};
  EXPECT_INVALID(est.estimate(xn, 1), "NaN");
  CMatrix xi = x;
  xi(3, 99) = {0.0, kInf};
  EXPECT_INVALID(est.estimate(xi, 1), "Inf");
  CMatrixF xf = CMatrixF::Zero(4, 100);
  xf(0, 0) = {std::numeric_limits<float>::quiet_NaN(), 0.0f};
  EXPECT_INVALID(est.estimate(xf, 1), "NaN");
  EXPECT_INVALID(est.estimate(CMatrixF(CMatrixF::Zero(100, 4)), 1), "X:");
  // Edges that are valid: zero targets, and exactly M K' / 3 targets (cheap here: refinement off).
  const Result r0 = est.estimate(x, 0);
  EXPECT_TRUE(r0.targets.empty());
  Options o2 = o;
  o2.refine = false;
  const Estimator est2(ula, s, small_grid(), o2);
  EXPECT_NO_THROW(est2.estimate(CMatrix(CMatrix::Constant(4, 100, {1.0, 0.5})), 133));
}

// The identifiable count is M K' / 3 with K' = K / D, not M K / 3.
TEST(Geometry, EstimateCapacityUsesWorkingLength) {
  const Ula ula(4, 0.1, 0.2);
  const Sampling s(1.0e6, 100);
  Options o;
  o.decimation = 10;  // K' = 10, at most M K' / 3 = 13 targets
  o.refine = false;
  const Estimator est(ula, s, small_grid(), o);
  EXPECT_EQ(est.decimation(), 10);
  EXPECT_INVALID(est.estimate(CMatrix(CMatrix::Zero(4, 100)), 14), "n_targets");
  EXPECT_NO_THROW(est.estimate(CMatrix(CMatrix::Zero(4, 100)), 13));
}

}  // namespace
