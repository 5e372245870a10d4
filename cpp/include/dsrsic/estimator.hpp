// The D-SR-SIC estimator (paper Algorithm 1), plan style: construct once, call estimate() many times.
// estimate() is const and thread-safe; all data-independent tables (beam weights, steering phasors,
// chirps, Doppler phasors) are built by the constructor. The algorithm is documented in
// docs/algorithm.md; equation numbers refer to the paper.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "dsrsic/errors.hpp"
#include "dsrsic/geometry.hpp"
#include "dsrsic/grid.hpp"
#include "dsrsic/options.hpp"
#include "dsrsic/result.hpp"
#include "dsrsic/types.hpp"

namespace dsrsic {

namespace detail {
struct Plan;
}

class Estimator {
 public:
  Estimator(const Ula& ula, const Sampling& sampling, const SearchGrid& grid = SearchGrid{},
            const Options& options = Options{});

  /// Extracts n_targets targets (0 <= n_targets <= M * K') from one CPI of shape (M, K); without a count
  /// (std::nullopt) the stopping rule of Options::false_alarm / max_targets decides it. NaN or Inf in x
  /// (or block sums that overflow) throw NonFiniteInput (dsrsic/errors.hpp), other bad input
  /// std::invalid_argument.
  Result estimate(const Eigen::Ref<const CMatrix>& x, std::optional<int> n_targets = std::nullopt) const;
  /// complex64 input: decimated straight into double precision, no full-size double copy.
  Result estimate(const Eigen::Ref<const CMatrixF>& x, std::optional<int> n_targets = std::nullopt) const;

  /// A batch of B CPIs, C-contiguous (B, M, K) viewed as (B*M, K) rows: one CPI per OpenMP thread
  /// (Options::n_threads), results identical to B calls of estimate(). Throws naming the first bad CPI
  /// ("X[b]: ..."); a NonFiniteInput then carries b as cpi().
  std::vector<Result> estimate_batch(const Eigen::Ref<const CMatrix>& x,
                                     std::optional<int> n_targets = std::nullopt) const;
  std::vector<Result> estimate_batch(const Eigen::Ref<const CMatrixF>& x,
                                     std::optional<int> n_targets = std::nullopt) const;

  /// One CPI in time-major layout (dsrsic::TimeMajor: the sensors of a time sample side by side, as SigMF
  /// and most SDR files store them; an outer stride above M takes the first M channels of a wider file),
  /// read in place, no transpose: results bit-identical to estimate() on the same values in (M, K) layout.
  Result estimate_time_major(const TimeMajor<cdouble>& x, std::optional<int> n_targets = std::nullopt) const;
  Result estimate_time_major(const TimeMajor<cfloat>& x, std::optional<int> n_targets = std::nullopt) const;
  /// B consecutive time-major CPIs as one (M, B*K) view (CPI b = columns [b K, (b + 1) K)); as
  /// estimate_batch.
  std::vector<Result> estimate_batch_time_major(const TimeMajor<cdouble>& x,
                                                std::optional<int> n_targets = std::nullopt) const;
  std::vector<Result> estimate_batch_time_major(const TimeMajor<cfloat>& x,
                                                std::optional<int> n_targets = std::nullopt) const;

  const Ula& ula() const;
  const Sampling& sampling() const;
  const SearchGrid& grid() const;
  const Options& options() const;
  int n_threads() const;                       ///< OpenMP threads in use (Options::n_threads, 0 resolved)
  int decimation() const;                      ///< block-sum factor D in use
  int search_decimation() const;               ///< Step-1 search-stream factor D2 in use (1 = off)
  double search_loss_db() const;               ///< worst-case matched-filter loss of the search stream [dB]
  std::vector<double> beam_angles_deg() const;  ///< Step-1 beams (one at 0 for the broadside sum)
  /// Worst-case normalised gain eta_min of those beams over the grid's theta range (Eq. 22,
  /// dsrsic/beams.hpp), in [0, 1].
  double beam_gain() const;

 private:
  std::shared_ptr<const detail::Plan> plan_;
};

/// Automatic decimation (docs/algorithm.md section 2): the largest divisor D of K whose worst-case
/// Dirichlet gain loss over the search box is <= max_loss_db.
int decimation_factor(const Ula& ula, const Sampling& sampling, const SearchGrid& grid,
                      double max_loss_db);

}  // namespace dsrsic
