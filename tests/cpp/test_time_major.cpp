// Time-major input (dsrsic::TimeMajor, Estimator::estimate_time_major / estimate_batch_time_major): the
// front end's block sums from the interleaved layout are bit-identical to those of the (M, K) row-major
// layout for every decimation (D % 4 = 0 .. 3, D = 1) and sensor count, complex128 and complex64, in and
// outside a team; whole estimates are identical to estimate() on the same values, also for the first M
// channels of a wider file (outer stride > M) and for batches of consecutive CPIs; bad shapes and a NaN
// are refused with the messages of the row-major path.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "dsrsic/dsrsic.hpp"
#include "dsrsic/detail/openmp.hpp"
#include "dsrsic/detail/stages.hpp"
#include "support.hpp"

namespace {

using namespace dsrsic;

template <class T>
using ColMatrix = Eigen::Matrix<std::complex<T>, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor>;

// (C, K) time-major storage of C channels (column k = time sample k), random values of a wide range.
template <class T>
ColMatrix<T> random_time_major(int C, int K, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<T> g(0, 1);
  ColMatrix<T> x(C, K);
  for (Eigen::Index k = 0; k < K; ++k)
    for (Eigen::Index c = 0; c < C; ++c) x(c, k) = {g(rng) * T(1000), g(rng) * T(1e-3)};
  return x;
}

template <class T>
void expect_same_block_sums(int M, int C, int K, int D, int threads) {
  const ColMatrix<T> file = random_time_major<T>(C, K, 3u + static_cast<unsigned>(M * 131 + D));
  const TimeMajor<std::complex<T>> tm(file.topRows(M));
  const RowMatrix<std::complex<T>> rows = file.topRows(M);  // the same values in (M, K) row-major layout
  CMatrix a, b;
  const detail::ScopedTeamLocality near(detail::TeamLocality::Near);
  detail::run_team(threads, [&] {
    a = detail::decimate<T>(Eigen::Ref<const RowMatrix<std::complex<T>>>(rows), D, threads);
    b = detail::decimate_time_major<T>(tm, D, threads);
    return 0;
  });
  ASSERT_EQ(a.rows(), b.rows());
  ASSERT_EQ(a.cols(), b.cols());
  EXPECT_TRUE(a == b) << "M=" << M << " C=" << C << " K=" << K << " D=" << D << " threads=" << threads
                      << " max diff " << (a - b).cwiseAbs().maxCoeff();
}

TEST(TimeMajor, BlockSumsEqualTheRowMajorPathBitForBit) {
  for (int threads : {1, 2})
    for (int D : {1, 2, 3, 4, 5, 7, 8, 25}) {
      expect_same_block_sums<double>(16, 16, 1000, D, threads);
      expect_same_block_sums<float>(16, 16, 1000, D, threads);
      expect_same_block_sums<double>(3, 5, 210, D, threads);  // odd M, first 3 of 5 channels
      expect_same_block_sums<float>(5, 7, 330, D, threads);   // one vector chunk of 4 sensors + 1
      expect_same_block_sums<float>(1, 2, 100, D, threads);
      // 2 and 3 vector chunks, 4 + 1 and 4 + 3 chunks + 1 sensor (every pass width of the kernel)
      expect_same_block_sums<double>(8, 9, 200, D, threads);
      expect_same_block_sums<float>(12, 12, 200, D, threads);
      expect_same_block_sums<double>(20, 21, 200, D, threads);
      expect_same_block_sums<float>(29, 32, 200, D, threads);
    }
}

const Ula kRefUla(16, 0.1, 0.2);
const Sampling kRefSampling(25.0e6, 25000);

std::vector<Target> table1() {
  const auto amp = [](double db) { return std::pow(10.0, db / 20.0); };
  return {Target(25.0, 0.2, 4500.0, 85.0, amp(-5.0)), Target(-10.0, -0.1, 2000.0, -40.0, amp(-10.0)),
          Target(-12.0, 0.15, 2500.0, 10.0, amp(-10.0)), Target(50.0, 0.05, 1500.0, 5.0, amp(-15.0))};
}

TEST(TimeMajor, EstimatesEqualTheRowMajorEstimates) {
  // a 20-channel file whose first 16 channels hold the CPI (outer stride 20), 2 consecutive CPIs
  const int C = 20, K = kRefSampling.n_snapshots, B = 2;
  ColMatrix<double> file(C, B * K);
  file.setZero();
  std::vector<CMatrix> cpis;
  for (int b = 0; b < B; ++b) {
    cpis.push_back(simulate(kRefUla, kRefSampling, table1(), 1.0, 70 + b, 2));
    file.block(0, b * K, 16, K) = cpis.back();
  }
  const ColMatrix<float> file_f = file.cast<std::complex<float>>();
  for (int threads : {1, 2}) {
    Options o;
    o.beam_spacing_deg = 10.0;
    o.n_threads = threads;
    const Estimator est(kRefUla, kRefSampling, SearchGrid{}, o);
    const std::vector<Result> rb = est.estimate_batch_time_major(TimeMajor<cdouble>(file.topRows(16)), 4);
    const std::vector<Result> rf = est.estimate_batch_time_major(TimeMajor<cfloat>(file_f.topRows(16)), 4);
    ASSERT_EQ(rb.size(), static_cast<std::size_t>(B));
    ASSERT_EQ(rf.size(), static_cast<std::size_t>(B));
    for (int b = 0; b < B; ++b) {
      const Result one = est.estimate(cpis[b], 4);
      dsrsic_test::expect_identical(est.estimate_time_major(TimeMajor<cdouble>(file.block(0, b * K, 16, K)), 4), one);
      dsrsic_test::expect_identical(rb[b], one);
      const CMatrixF xf = cpis[b].cast<cfloat>();
      dsrsic_test::expect_identical(rf[b], est.estimate(xf, 4));
    }
  }
}

TEST(TimeMajor, BadShapesAndNaNAreRefused) {
  const Estimator est(kRefUla, kRefSampling);
  const ColMatrix<double> wrong = ColMatrix<double>::Zero(15, 25000);
  EXPECT_THROW(est.estimate_time_major(TimeMajor<cdouble>(wrong), 1), std::invalid_argument);
  const ColMatrix<double> short_batch = ColMatrix<double>::Zero(16, 25001);
  EXPECT_THROW(est.estimate_batch_time_major(TimeMajor<cdouble>(short_batch), 1), std::invalid_argument);
  ColMatrix<double> x = simulate(kRefUla, kRefSampling, table1(), 1.0, 5, 2);
  x(7, 1234) = {0.0, std::nan("")};
  try {
    est.estimate_time_major(TimeMajor<cdouble>(x), 1);
    ADD_FAILURE() << "no exception for a NaN";
  } catch (const NonFiniteInput& e) {  // a std::invalid_argument with the position
    EXPECT_NE(std::string(e.what()).find("X: contains NaN or Inf at (7, 1234)"), std::string::npos) << e.what();
    EXPECT_EQ(e.cpi(), -1);
    EXPECT_EQ(e.sensor(), 7);
    EXPECT_EQ(e.sample(), 1234);
  }
  ColMatrix<double> batch(16, 2 * 25000);
  batch.leftCols(25000) = simulate(kRefUla, kRefSampling, table1(), 1.0, 6, 2);
  batch.rightCols(25000) = x;
  try {
    est.estimate_batch_time_major(TimeMajor<cdouble>(batch), 1);
    ADD_FAILURE() << "no exception for a NaN in CPI 1";
  } catch (const NonFiniteInput& e) {
    EXPECT_EQ(std::string(e.what()).find("X[1]: X: contains NaN or Inf at (7, 1234)"), 0u) << e.what();
    EXPECT_EQ(e.cpi(), 1);
    EXPECT_EQ(e.sensor(), 7);
    EXPECT_EQ(e.sample(), 1234);
  }
  // finite values whose block sums overflow: no position; row-major batches alike
  RowMatrix<cdouble> rows(2 * 16, 25000);
  rows.topRows(16) = simulate(kRefUla, kRefSampling, table1(), 1.0, 7, 2);
  rows.bottomRows(16) = simulate(kRefUla, kRefSampling, table1(), 1.0, 8, 2) * 1e307;
  try {
    est.estimate_batch(rows, 1);
    ADD_FAILURE() << "no exception for an overflow in CPI 1";
  } catch (const NonFiniteInput& e) {
    EXPECT_EQ(std::string(e.what()).find("X[1]: X: contains NaN or Inf (block sums overflow"), 0u) << e.what();
    EXPECT_EQ(e.cpi(), 1);
    EXPECT_EQ(e.sensor(), -1);
    EXPECT_EQ(e.sample(), -1);
  }
}

}  // namespace
