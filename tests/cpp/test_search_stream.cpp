// Step-1 search stream (detail/search_stream.hpp): filter design, the filter-and-decimate kernel against
// the explicit filter matrix, cell norms and loss against their definitions, the automatic choice, and
// the stream map against direct sums.
#include <cmath>
#include <complex>
#include <random>
#include <vector>

#include "support.hpp"

#include "dsrsic/detail/plan.hpp"
#include "dsrsic/detail/constants.hpp"
#include "dsrsic/detail/search_stream.hpp"
#include "dsrsic/detail/stages.hpp"
#include "dsrsic/simulate.hpp"

namespace {

using namespace dsrsic;
using cd = std::complex<double>;

// The reference scenario (fs = 25 MHz, K = 25000, lambda = 0.2 m, M = 16): D = 25, K' = 1000.
const Ula kUla(16, 0.1, 0.2);
const Sampling kSampling(25.0e6, 25000);

detail::SearchStreamSpec reference_spec() {
  const detail::Plan plan(kUla, kSampling, SearchGrid{}, Options{});
  detail::SearchStreamSpec spec;
  spec.n_work = plan.n_work;
  spec.t0 = plan.t0;
  spec.dt = plan.dt;
  spec.k0 = plan.k0;
  spec.f_band = 8000.0 / 0.2 + 100.0 * (25000 - 1) / 25.0e6 / 0.2 + 15 * 0.1 * 1.0 / 0.2;
  spec.v_grid = plan.v_grid;
  spec.n_rows = 16;
  spec.fft_len = 4000;
  return spec;
}

// Explicit (K'' x K') filter matrix of the stream.
std::vector<std::vector<double>> filter_matrix(const detail::SearchStream& s) {
  std::vector<std::vector<double>> f(s.n_out, std::vector<double>(s.n_in, 0.0));
  const int N = static_cast<int>(s.taps.size());
  for (int n = 0; n < s.n_out; ++n)
    for (int i = 0; i < N; ++i) {
      const int j = n * s.factor + s.offset + i;
      if (j >= 0 && j < s.n_in) f[n][j] = s.taps[i];
    }
  return f;
}

TEST(SearchStream, TapsAreASymmetricUnitGainLowPassCentredOnTheStreamTimes) {
  const detail::SearchStream s = detail::make_search_stream(reference_spec(), 8);
  const int N = static_cast<int>(s.taps.size());
  ASSERT_GT(N, 8);
  EXPECT_EQ((N - 8) % 2, 0);  // centre on tau_n: parity of D2
  EXPECT_EQ(s.offset, (8 - N) / 2);
  double sum = 0.0;
  for (int i = 0; i < N; ++i) {
    sum += s.taps[i];
    EXPECT_NEAR(s.taps[i], s.taps[N - 1 - i], 1e-15);
  }
  EXPECT_NEAR(sum, 1.0, 1e-14);
  // Pass band flat to 2e-3 (ripple of a 60 dB Kaiser design) up to f_band, stop band below -59 dB
  // from fs'' - f_band: the response H(f) = sum_i h[i] cos(2 pi f dt (i - c)).
  const detail::SearchStreamSpec spec = reference_spec();
  auto H = [&](double f) {
    double acc = 0.0;
    for (int i = 0; i < N; ++i) acc += s.taps[i] * std::cos(2 * dsrsic::detail::kPi * f * spec.dt * (i - 0.5 * (N - 1)));
    return acc;
  };
  for (double f = 0; f <= spec.f_band; f += spec.f_band / 50) EXPECT_NEAR(H(f), 1.0, 2e-3) << f;
  const double fs2 = 1.0 / (8 * spec.dt);
  for (double f = fs2 - spec.f_band; f <= 0.5 / spec.dt; f += 1000.0) EXPECT_LT(std::abs(H(f)), 1.2e-3) << f;
  EXPECT_DOUBLE_EQ(s.dt, 8 * spec.dt);
  EXPECT_DOUBLE_EQ(s.t0, spec.t0 + 3.5 * spec.dt);
}

TEST(SearchStream, ApplyEqualsTheFilterMatrix) {
  // Random input, several D2 (even and odd, edge outputs included): relative 1e-14.
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g;
  const detail::SearchStreamSpec spec = reference_spec();
  for (int factor : {2, 4, 5, 8, 10}) {
    const detail::SearchStream s = detail::make_search_stream(spec, factor);
    std::vector<cd> x(s.n_in), y(s.n_out);
    for (cd& v : x) v = {g(rng), g(rng)};
    s.apply(x.data(), y.data());
    const auto f = filter_matrix(s);
    for (int n = 0; n < s.n_out; ++n) {
      cd ref = 0.0;
      for (int j = 0; j < s.n_in; ++j) ref += f[n][j] * x[j];
      EXPECT_NEAR(std::abs(y[n] - ref), 0.0, 1e-14 * (1.0 + std::abs(ref))) << factor << " " << n;
    }
  }
}

TEST(SearchStream, CellNormsAndLossMatchTheirDefinitions) {
  // ||g_v||^2 with g_v = F^T e_v, eta(v) = |<g_v, exp(+i k0 v t)>|^2 / (K' ||g_v||^2) (relative 1e-12).
  const detail::SearchStreamSpec spec = reference_spec();
  const detail::SearchStream s = detail::make_search_stream(spec, 5);
  const auto f = filter_matrix(s);
  double worst = 1.0;
  for (std::size_t iv = 0; iv < spec.v_grid.size(); iv += 16) {
    const double v = spec.v_grid[iv];
    std::vector<cd> gv(s.n_in, 0.0);
    for (int n = 0; n < s.n_out; ++n) {
      const cd e = std::polar(1.0, spec.k0 * v * (s.t0 + n * s.dt));
      for (int j = 0; j < s.n_in; ++j) gv[j] += f[n][j] * e;
    }
    double nrm = 0.0;
    cd dot = 0.0;
    for (int j = 0; j < s.n_in; ++j) {
      nrm += std::norm(gv[j]);
      dot += gv[j] * std::polar(1.0, -spec.k0 * v * (spec.t0 + j * spec.dt));
    }
    EXPECT_NEAR(s.cell_norm(static_cast<Eigen::Index>(iv)), nrm, 1e-12 * nrm);
    worst = std::min(worst, std::norm(dot) / (s.n_in * nrm));
  }
  EXPECT_GE(s.loss_db, -10 * std::log10(worst) - 1e-12);  // the stream's worst case covers every cell
  EXPECT_GT(s.loss_db, 0.0);
  EXPECT_LT(s.loss_db, 0.01);
}

TEST(SearchStream, AutomaticChoiceOnTheReferenceScenario) {
  // Cheapest modelled cost within 0.01 dB: D2 = 8 (K'' = 125, FFT L'' = 500, 82 taps, ~0.006 dB).
  Options o;
  o.beam_spacing_deg = 10.0;
  const detail::Plan plan(kUla, kSampling, SearchGrid{}, o);
  EXPECT_EQ(plan.stream.factor, 8);
  EXPECT_EQ(plan.stream.n_out, 125);
  EXPECT_EQ(plan.fft_len, 500);
  EXPECT_LE(plan.stream.loss_db, o.max_search_loss_db);
  // A tighter budget moves to a smaller D2 that meets it; off means D2 = 1 with the plain map.
  o.max_search_loss_db = 0.002;
  const detail::Plan tight(kUla, kSampling, SearchGrid{}, o);
  EXPECT_LT(tight.stream.factor, 8);
  EXPECT_LE(tight.stream.loss_db, 0.002);
  o.search_decimation = 1;
  const detail::Plan off(kUla, kSampling, SearchGrid{}, o);
  EXPECT_EQ(off.stream.factor, 1);
  EXPECT_EQ(off.fft_len, 4000);
  EXPECT_DOUBLE_EQ(off.stream.cell_norm(0), 1000.0);
  // A forced D2 keeps the FFT path on the stream (L'' = 4000 / 5) and reports its loss.
  o.search_decimation = 5;
  const detail::Plan five(kUla, kSampling, SearchGrid{}, o);
  EXPECT_EQ(five.stream.factor, 5);
  EXPECT_EQ(five.fft_len, 800);
  EXPECT_GT(five.stream.loss_db, 0.0);
}

TEST(SearchStream, BadForcedFactorsAreRejected) {
  Options o;
  o.search_decimation = 7;  // does not divide K' = 1000
  EXPECT_INVALID(detail::Plan(kUla, kSampling, SearchGrid{}, o), "search_decimation");
  o.search_decimation = 20;  // 50 kHz stream < 2 x 40 kHz Doppler: no transition band
  EXPECT_INVALID(detail::Plan(kUla, kSampling, SearchGrid{}, o), "transition band");
  o.search_decimation = -1;
  EXPECT_INVALID(o.validate(), "search_decimation");
  Options l;
  l.max_search_loss_db = 0.0;
  EXPECT_INVALID(l.validate(), "max_search_loss_db");
  l.max_search_loss_db = NAN;
  EXPECT_INVALID(l.validate(), "max_search_loss_db");
}

TEST(SearchStream, NoiseFreeTargetPeaksAtItsCellWithTheDesignedEfficiency) {
  // One on-grid target at a beam angle, a_r = omega_e = 0: the stream map peaks at its (beam, v) cell with
  // P1 = |alpha_w|^2 K' eta(v) (Cauchy-Schwarz equality case of the definitions; relative 1e-9).
  Options o;
  o.beam_spacing_deg = 10.0;
  const detail::Plan plan(kUla, kSampling, SearchGrid{}, o);
  ASSERT_GT(plan.stream.factor, 1);
  for (double v : {-7950.0, -1200.0, 0.0, 4500.0, 8000.0}) {
    const CMatrix x = simulate(kUla, kSampling, {Target(30.0, 0.0, v, 0.0, {0.3, -0.4})}, 0.0, 1, 1);
    const CMatrix y = detail::decimate<double>(x, plan.decimation, 1);
    const detail::RadialPeak rp = detail::radial_search(plan, y);
    EXPECT_DOUBLE_EQ(plan.beam_deg[rp.beam], 30.0) << v;
    EXPECT_DOUBLE_EQ(plan.v_grid[rp.i_v], v);
    // alpha_w = alpha D G_D(f): the working-domain amplitude (block sums of the tone)
    const cd aw = y(0, 0) * std::polar(1.0, plan.k0 * v * plan.t0);
    // eta(v) from the definition (independent of the stream's own cell norms)
    const detail::SearchStream& s = plan.stream;
    std::vector<cd> gv(s.n_in, 0.0);
    for (int n = 0; n < s.n_out; ++n) {
      const cd e = std::polar(1.0, plan.k0 * v * (s.t0 + n * s.dt));
      for (std::size_t i = 0; i < s.taps.size(); ++i) {
        const int j = n * s.factor + s.offset + static_cast<int>(i);
        if (j >= 0 && j < s.n_in) gv[j] += s.taps[i] * e;
      }
    }
    double nrm = 0.0;
    cd dot = 0.0;
    for (int j = 0; j < s.n_in; ++j) {
      nrm += std::norm(gv[j]);
      dot += gv[j] * std::polar(1.0, -plan.k0 * v * plan.time(j));
    }
    const double expected = std::norm(aw) * std::norm(dot) / nrm;
    EXPECT_NEAR(rp.value, expected, 1e-9 * expected) << v;
    EXPECT_GE(expected, std::norm(aw) * s.n_in * std::pow(10.0, -s.loss_db / 10) * (1 - 1e-12));
  }
}

TEST(SearchStream, NoiseCellsHaveTheWorkingNoiseMean) {
  // White working noise of variance sigma_w^2 per sample: every stream cell has mean sigma_w^2 / M per beam
  // (the beam weights are 1/M), so the map-median noise estimate keeps its meaning. Mean over all
  // 19 x 321 cells and 20 CPIs within 3 %.
  Options o;
  o.beam_spacing_deg = 10.0;
  const detail::Plan plan(kUla, kSampling, SearchGrid{}, o);
  double mean = 0.0, noise_work = 0.0;
  const int n_cpi = 20;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0.0, std::sqrt(0.5));
  for (int c = 0; c < n_cpi; ++c) {
    CMatrix y(plan.n_sensors, plan.n_work);
    for (Eigen::Index m = 0; m < y.rows(); ++m)
      for (Eigen::Index j = 0; j < y.cols(); ++j) y(m, j) = {g(rng), g(rng)};  // sigma_w^2 = 1
    const detail::RadialMap map(plan, y);
    const detail::RadialPeak rp = map.peak();
    noise_work += rp.noise_work / n_cpi;
    // the peak of pure noise is the largest of ~6000 Exp(1) cells times 1/M
    EXPECT_LT(rp.value * plan.n_sensors, 20.0);
  }
  mean = noise_work;  // M median(P1) / ln 2 estimates sigma_w^2 = 1
  EXPECT_NEAR(mean, 1.0, 0.03);
}

}  // namespace
