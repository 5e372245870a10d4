// Automatic target count (docs/algorithm.md section 5): estimate() without n_targets extracts while the
// normalised Step-1 peak z = max P1 ln 2 / median(P1) stays >= tau = ln(N_cells / false_alarm), at most
// max_targets. Checks the threshold formula, the noise-power estimate, noise-only CPIs (no detections),
// the Table-1 scenario (four detections) and the option validation.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "dsrsic/dsrsic.hpp"
#include "dsrsic/detail/plan.hpp"

namespace {

using namespace dsrsic;

const Ula kUla(16, 0.1, 0.2);
const Sampling kSampling(25.0e6, 25000);

double amp(double snr_db) { return std::pow(10.0, snr_db / 20.0); }
std::vector<Target> table1() {
  return {Target(25.0, 0.2, 4500.0, 85.0, amp(-5.0)), Target(-10.0, -0.1, 2000.0, -40.0, amp(-10.0)),
          Target(-12.0, 0.15, 2500.0, 10.0, amp(-10.0)), Target(50.0, 0.05, 1500.0, 5.0, amp(-15.0))};
}
Options multibeam() {
  Options o;
  o.beam_spacing_deg = 10.0;
  return o;
}
// N_cells = N_b x |a_search| x N_v of the Step-1 map.
double expected_threshold(const Options& o) {
  const detail::Plan plan(kUla, kSampling, SearchGrid{}, o);
  const double cells = static_cast<double>(plan.beam_deg.size()) * plan.a_search.size() * plan.v_grid.size();
  return std::log(cells / o.false_alarm);
}

TEST(Detection, ThresholdIsUnionBound) {
  // tau = ln(N / false_alarm), relative 1e-12; the Table-1 setting gives 15.6 (docs), within 0.05.
  const CMatrix x = simulate(kUla, kSampling, {}, 1.0, 1, 2);
  Options o = multibeam();
  const Result r = Estimator(kUla, kSampling, SearchGrid{}, o).estimate(x);
  EXPECT_NEAR(r.threshold, expected_threshold(o), 1e-12 * r.threshold);
  EXPECT_NEAR(r.threshold, 15.6, 0.05);
  o.false_alarm = 0.5;
  const Result r2 = Estimator(kUla, kSampling, SearchGrid{}, o).estimate(x);
  EXPECT_NEAR(r2.threshold, expected_threshold(o), 1e-12 * r2.threshold);
  EXPECT_LT(r2.threshold, r.threshold);
  // Also reported for a fixed count, where automatic_count is false.
  const Result r3 = Estimator(kUla, kSampling, SearchGrid{}, multibeam()).estimate(x, 1);
  EXPECT_FALSE(r3.automatic_count);
  EXPECT_NEAR(r3.threshold, r.threshold, 1e-12 * r.threshold);
  ASSERT_EQ(r3.targets.size(), 1u);
  EXPECT_GT(r3.targets[0].detection_statistic, 0.0);
}

TEST(Detection, NoiseOnlyCpisGiveNoTargets) {
  // false_alarm = 1e-3 per CPI (a conservative union bound): five noise-only CPIs, fixed seeds, must
  // give no detection. noise_power = ||R||^2 / (D M K') estimates sigma^2 = 2 per full-rate sample:
  // M K' = 16000 complex samples -> relative std 0.8%, checked within 4%.
  const Estimator est(kUla, kSampling, SearchGrid{}, multibeam());
  for (std::uint64_t seed : {11u, 12u, 13u, 14u, 15u}) {
    const Result r = est.estimate(simulate(kUla, kSampling, {}, 2.0, seed, 2));
    EXPECT_TRUE(r.automatic_count);
    EXPECT_TRUE(r.targets.empty()) << "seed " << seed << ": " << r.targets.size() << " false alarm(s), z = "
                                   << (r.targets.empty() ? 0.0 : r.targets[0].detection_statistic)
                                   << " vs tau = " << r.threshold;
    EXPECT_NEAR(r.noise_power, 2.0, 0.04 * 2.0) << "seed " << seed;
  }
}

TEST(Detection, Table1GivesFourTargets) {
  // Unit noise power, Table-1 SNRs (-5 .. -15 dB per sample, >= 41 dB integrated): the stopping rule
  // must find exactly the four targets, each with z >= tau, within 0.2 deg / 10 m/s of the truth, and
  // noise_power within 4% of 1.
  for (std::uint64_t seed : {2025u, 7u}) {
    const Result r = Estimator(kUla, kSampling, SearchGrid{}, multibeam()).estimate(
        simulate(kUla, kSampling, table1(), 1.0, seed, 2));
    EXPECT_TRUE(r.automatic_count);
    ASSERT_EQ(r.targets.size(), 4u) << "seed " << seed;
    for (const TargetEstimate& e : r.targets) EXPECT_GE(e.detection_statistic, r.threshold);
    for (const Target& t : table1()) {
      bool found = false;
      for (const TargetEstimate& e : r.targets)
        found = found || (std::abs(e.theta0_deg - t.theta0_deg) <= 0.2 && std::abs(e.v_r - t.v_r) <= 10.0);
      EXPECT_TRUE(found) << "seed " << seed << ": no estimate near (" << t.theta0_deg << " deg, " << t.v_r << " m/s)";
    }
    EXPECT_NEAR(r.noise_power, 1.0, 0.04) << "seed " << seed;
  }
}

TEST(Detection, MaxTargetsCapsTheCount) {
  Options o = multibeam();
  o.max_targets = 2;
  const Result r = Estimator(kUla, kSampling, SearchGrid{}, o).estimate(simulate(kUla, kSampling, table1(), 1.0, 3, 2));
  EXPECT_TRUE(r.automatic_count);
  EXPECT_EQ(r.targets.size(), 2u);
}

TEST(Detection, BatchWithoutCountEqualsOneByOne) {
  const Estimator est(kUla, kSampling, SearchGrid{}, multibeam());
  CMatrix xb(2 * 16, 25000);
  xb.topRows(16) = simulate(kUla, kSampling, table1(), 1.0, 5, 2);
  xb.bottomRows(16) = simulate(kUla, kSampling, {}, 1.0, 6, 2);
  const std::vector<Result> rb = est.estimate_batch(xb);
  ASSERT_EQ(rb.size(), 2u);
  for (int b = 0; b < 2; ++b) {
    const Result r = est.estimate(CMatrix(xb.middleRows(16 * b, 16)));
    ASSERT_EQ(rb[b].targets.size(), r.targets.size()) << "CPI " << b;
    EXPECT_EQ(rb[b].residual_energy, r.residual_energy) << "CPI " << b;
    EXPECT_EQ(rb[b].noise_power, r.noise_power) << "CPI " << b;
    for (std::size_t p = 0; p < r.targets.size(); ++p) {
      EXPECT_EQ(rb[b].targets[p].theta0_deg, r.targets[p].theta0_deg);
      EXPECT_EQ(rb[b].targets[p].v_r, r.targets[p].v_r);
      EXPECT_EQ(rb[b].targets[p].detection_statistic, r.targets[p].detection_statistic);
    }
  }
}

TEST(Detection, OptionsValidation) {
  auto what = [](auto edit) -> std::string {
    Options o;
    edit(o);
    try {
      o.validate();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(what([](Options& o) { o.false_alarm = 0.0; }).find("false_alarm"), std::string::npos);
  EXPECT_NE(what([](Options& o) { o.false_alarm = 0.6; }).find("false_alarm"), std::string::npos);
  EXPECT_NE(what([](Options& o) { o.false_alarm = std::nan(""); }).find("false_alarm"), std::string::npos);
  EXPECT_NE(what([](Options& o) { o.max_targets = 0; }).find("max_targets"), std::string::npos);
  EXPECT_EQ(what([](Options& o) { o.false_alarm = 0.5; }), "");
  EXPECT_EQ(what([](Options& o) { o.max_targets = 1; }), "");
}

}  // namespace
