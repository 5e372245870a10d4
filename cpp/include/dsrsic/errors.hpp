// Exceptions that carry more than a message: the library's other argument errors are plain
// std::invalid_argument (Python: ValueError) naming the argument and the expected shape or range.
#pragma once

#include <stdexcept>
#include <string>

namespace dsrsic {

/// The input X holds NaN or Inf, or finite values so large that their block sums overflow double
/// precision. Thrown by Estimator::estimate / estimate_batch (and the time-major forms) before any
/// estimation, instead of estimates computed from poisoned sums. Python: dsrsic_cpp.NonFiniteInputError
/// (python/dsrsic_cpp/_errors.py), a ValueError with the same message and the attributes cpi, sensor,
/// sample (None where -1 here).
class NonFiniteInput : public std::invalid_argument {
 public:
  /// what: the message ("X: contains NaN or Inf at (m, k)", prefixed "X[b]: " in a batch); cpi: the CPI's
  /// index b in a batch (-1 for one CPI); sensor, sample: the first non-finite value found, in sensor then
  /// sample order (-1, -1 when every value is finite and the block sums overflowed).
  NonFiniteInput(const std::string& what, int cpi, long long sensor, long long sample)
      : std::invalid_argument(what), cpi_(cpi), sensor_(sensor), sample_(sample) {}

  /// CPI index b within the batch (0-based); -1 for a single estimate.
  int cpi() const noexcept { return cpi_; }
  /// Sensor m of the first NaN/Inf value; -1 when the block sums overflowed from finite values.
  long long sensor() const noexcept { return sensor_; }
  /// Sample k (0-based, within the CPI) of that value; -1 in the overflow case.
  long long sample() const noexcept { return sample_; }

 private:
  int cpi_;
  long long sensor_, sample_;
};

}  // namespace dsrsic
