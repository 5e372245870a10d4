// Profiles (options.hpp: Profile, paper_options) and the stage record of Result: the Paper profile equals
// the explicit exact settings bit for bit, its record shows Algorithm 1's stages, the engineered record shows
// the decimation / thinning / stream / series / backfitting actually used, contradictions are refused.
#include <gtest/gtest.h>

#include <vector>

#include "dsrsic/dsrsic.hpp"
#include "dsrsic/detail/plan.hpp"
#include "support.hpp"

namespace {

using namespace dsrsic;
using dsrsic_test::kSmallSampling;
using dsrsic_test::kSmallUla;

const Ula kRefUla(16, 0.1, 0.2);
const Sampling kRefSampling(25.0e6, 25000);

std::vector<Target> pair() {
  return {Target(7.3, 0.1, 1040.0, 30.0, {1.0, 0.0}), Target(-11.0, 0.0, -600.0, 0.0, {0.5, 0.5})};
}

void expect_same_estimates(const Result& a, const Result& b) {
  ASSERT_EQ(a.targets.size(), b.targets.size());
  EXPECT_EQ(a.residual_energy, b.residual_energy);
  EXPECT_EQ(a.noise_power, b.noise_power);
  for (std::size_t p = 0; p < a.targets.size(); ++p) {
    const TargetEstimate &x = a.targets[p], &y = b.targets[p];
    EXPECT_EQ(x.theta0_deg, y.theta0_deg);
    EXPECT_EQ(x.omega_e, y.omega_e);
    EXPECT_EQ(x.v_r, y.v_r);
    EXPECT_EQ(x.a_r, y.a_r);
    EXPECT_EQ(x.amplitude, y.amplitude);
    EXPECT_EQ(x.detection_statistic, y.detection_statistic);
    EXPECT_EQ(x.grid_index, y.grid_index);
    EXPECT_EQ(x.refine_iterations, y.refine_iterations);
  }
  EXPECT_EQ(a.decimation, b.decimation);
  EXPECT_EQ(a.search_decimation, b.search_decimation);
  EXPECT_EQ(a.searched_grid, b.searched_grid);
  EXPECT_EQ(a.map_updates, b.map_updates);
  EXPECT_EQ(a.backfit_cycles, b.backfit_cycles);
  EXPECT_EQ(a.joint_clusters, b.joint_clusters);
}

TEST(Profiles, PaperOptionsSetsTheStagesAndKeepsTheRest) {
  Options base;
  base.beam_spacing_deg = 10.0;
  base.refine = false;
  base.max_targets = 3;
  const Options p = paper_options(base);
  EXPECT_EQ(p.profile, Profile::Paper);
  EXPECT_EQ(p.decimation, 1);
  EXPECT_EQ(p.max_thinning_loss_db, 0.0);
  EXPECT_EQ(p.search_decimation, 1);
  EXPECT_FALSE(p.map_series);
  EXPECT_EQ(p.backfit_cycles, 0);
  EXPECT_EQ(p.joint_refine, JointRefine::Off);
  EXPECT_EQ(p.refine_compression, 1);
  EXPECT_EQ(p.beam_spacing_deg, base.beam_spacing_deg);
  EXPECT_FALSE(p.refine);
  EXPECT_EQ(p.max_targets, 3);
  p.validate();
}

TEST(Profiles, PaperRefusesContradictions) {
  const Options p = paper_options();
  Options o = p;
  o.backfit_cycles = 2;
  EXPECT_INVALID(o.validate(), "backfit_cycles");
  o = p;
  o.decimation = 0;
  EXPECT_INVALID(o.validate(), "decimation");
  o = p;
  o.max_thinning_loss_db = 0.01;
  EXPECT_INVALID(o.validate(), "max_thinning_loss_db");
  o = p;
  o.search_decimation = 0;
  EXPECT_INVALID(o.validate(), "search_decimation");
  o = p;
  o.map_series = true;
  EXPECT_INVALID(o.validate(), "map_series");
  o = p;
  o.joint_refine = JointRefine::Auto;
  EXPECT_INVALID(o.validate(), "joint_refine");
  o = p;
  o.refine_compression = 0;
  EXPECT_INVALID(o.validate(), "refine_compression");
  o.refine_compression = 1;
  EXPECT_NO_THROW(o.validate());
  o.joint_refine = JointRefine::Auto;
  EXPECT_INVALID(Estimator(kSmallUla, kSmallSampling, dsrsic_test::small_grid(), o), "Paper");
}

TEST(Profiles, PaperEqualsTheExplicitExactSettings) {
  const CMatrix x = simulate(kSmallUla, kSmallSampling, pair(), 1.0, 11, 1);
  for (bool refine : {true, false}) {
    Options explicit_exact;
    explicit_exact.beam_spacing_deg = 10.0;
    explicit_exact.refine = refine;
    explicit_exact.decimation = 1;
    explicit_exact.max_thinning_loss_db = 0.0;
    explicit_exact.search_decimation = 1;
    explicit_exact.map_series = false;
    explicit_exact.backfit_cycles = 0;
    explicit_exact.joint_refine = JointRefine::Off;
    explicit_exact.refine_compression = 1;
    Options base;
    base.beam_spacing_deg = 10.0;
    base.refine = refine;
    const SearchGrid g = dsrsic_test::small_grid();
    const Estimator a(kSmallUla, kSmallSampling, g, paper_options(base));
    const Estimator b(kSmallUla, kSmallSampling, g, explicit_exact);
    for (std::optional<int> n : {std::optional<int>(2), std::optional<int>()}) {
      const Result ra = a.estimate(x, n), rb = b.estimate(x, n);
      expect_same_estimates(ra, rb);
      EXPECT_EQ(ra.profile, Profile::Paper);
      EXPECT_EQ(rb.profile, Profile::Engineered);
    }
  }
}

TEST(Profiles, StageRecordOfThePaperProfile) {
  const CMatrix x = simulate(kRefUla, kRefSampling, pair(), 1.0, 12, 2);
  const SearchGrid g(Grid(-30.0, 30.0, 61), Grid(-0.5, 0.5, 5), Grid(-2000.0, 2000.0, 81), Grid(-100.0, 100.0, 3));
  Options base;
  base.n_threads = 2;
  const Result r = Estimator(kRefUla, kRefSampling, g, paper_options(base)).estimate(x, 2);
  EXPECT_EQ(r.profile, Profile::Paper);
  EXPECT_EQ(r.decimation, 1);
  EXPECT_EQ(r.search_decimation, 1);
  EXPECT_EQ(r.searched_grid, (std::array<int, 4>{61, 5, 81, 3}));  // the full grid
  EXPECT_EQ(r.map_updates, 0);
  EXPECT_EQ(r.backfit_cycles, 0);
  EXPECT_EQ(r.joint_clusters, 0);
  EXPECT_EQ(r.joint_targets, 0);
}

TEST(Profiles, StageRecordOfTheEngineeredProfile) {
  const CMatrix x = simulate(kRefUla, kRefSampling, pair(), 1.0, 13, 2);
  Options o;
  o.n_threads = 2;
  const Estimator est(kRefUla, kRefSampling, SearchGrid{}, o);
  const detail::Plan plan(kRefUla, kRefSampling, SearchGrid{}, o);
  ASSERT_GT(plan.map_terms, 0);  // the default grid maps onto FFT bins: the series update is in use
  ASSERT_LT(plan.a_search.size(), 3u);  // the thinning acts (a_r is unresolvable in 1 ms)
  const std::array<int, 4> searched{361, static_cast<int>(plan.w_search.size()), 321,
                                    static_cast<int>(plan.a_search.size())};
  const Result fixed = est.estimate(x, 3);
  EXPECT_EQ(fixed.profile, Profile::Engineered);
  EXPECT_EQ(fixed.decimation, est.decimation());
  EXPECT_GT(fixed.decimation, 1);
  EXPECT_EQ(fixed.search_decimation, est.search_decimation());
  EXPECT_GT(fixed.search_decimation, 1);
  EXPECT_EQ(fixed.searched_grid, searched);
  EXPECT_EQ(fixed.map_updates, 2);     // maps 2 and 3 by the series
  EXPECT_EQ(fixed.backfit_cycles, 1);  // one RELAX cycle after the SIC pass
  const Result automatic = est.estimate(x);
  ASSERT_EQ(automatic.targets.size(), 2u);
  // target 1 then a series-updated map; from target 2 on every extraction refits (one cycle each) and
  // rebuilds the map from the residual
  EXPECT_EQ(automatic.map_updates, 1);
  EXPECT_EQ(automatic.backfit_cycles, 1);
  Options off = o;
  off.map_series = false;
  EXPECT_EQ(Estimator(kRefUla, kRefSampling, SearchGrid{}, off).estimate(x, 3).map_updates, 0);
  Options no_refine = o;
  no_refine.refine = false;
  EXPECT_EQ(Estimator(kRefUla, kRefSampling, SearchGrid{}, no_refine).estimate(x, 3).backfit_cycles, 0);
  const Result none = est.estimate(x, 0);
  EXPECT_EQ(none.search_decimation, 0);
  EXPECT_EQ(none.searched_grid, (std::array<int, 4>{0, 0, 0, 0}));
}

TEST(Profiles, Direct4DWithAFixedCountComputesNoStep1Map) {
  const CMatrix x = simulate(kSmallUla, kSmallSampling, pair(), 1.0, 14, 1);
  Options o;
  o.search = Search::Direct4D;
  const SearchGrid g = dsrsic_test::small_grid();
  const Estimator est(kSmallUla, kSmallSampling, g, o);
  const Result fixed = est.estimate(x, 2);
  EXPECT_EQ(fixed.search_decimation, 0);
  EXPECT_EQ(fixed.map_updates, 0);
  EXPECT_EQ(fixed.searched_grid, (std::array<int, 4>{g.theta0_deg.n, g.omega_e.n, g.v_r.n, g.a_r.n}));
  for (const TargetEstimate& t : fixed.targets) EXPECT_EQ(t.detection_statistic, 0.0);
  const Result automatic = est.estimate(x);  // the stopping rule needs Step 1
  ASSERT_FALSE(automatic.targets.empty());
  EXPECT_GT(automatic.search_decimation, 0);
  EXPECT_GT(automatic.targets[0].detection_statistic, automatic.threshold);
}

}  // namespace
