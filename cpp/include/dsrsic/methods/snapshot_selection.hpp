// Which snapshots a baseline reads: uniform decimation (paper Sec. 4.1, Exps. 6-7: "uniformly decimate the
// fast-time snapshots, reducing K while keeping T_CPI fixed") and, for the covariance methods, the sub-CPI
// of Exps. 2/4 (the first K/sub_cpi snapshots).
//
// Working snapshot k (0 <= k < K') is full-rate snapshot k * D at t_k = k D / fs, with K' = ceil(K / D)
// (decimation) or the first floor(K / sub_cpi) full-rate snapshots decimated by D (sub-CPI).
#pragma once

#include <cstddef>

namespace dsrsic {

/// Fixed memory budget of every baseline [bytes]: a covariance, coefficient vector or work array that
/// would need more is refused (std::invalid_argument with the size) before anything is allocated.
constexpr double kMethodMemoryBudgetBytes = 1024.0 * 1024.0 * 1024.0;  // 1 GiB

struct SnapshotSelection {
  int sub_cpi = 1;     ///< 1 = full CPI; s > 1 = the first floor(K / s) snapshots (paper: 10), in [1, K]
  int decimation = 1;  ///< keep every D-th snapshot (1 = all), in [1, K]
};

/// Number of full-rate snapshots spanned (floor(K / sub_cpi)) and working snapshots read
/// (ceil(span / decimation)); throws std::invalid_argument naming sub_cpi / decimation when out of range.
int selected_span(int n_snapshots, const SnapshotSelection& sel);
int selected_count(int n_snapshots, const SnapshotSelection& sel);

/// Throws std::invalid_argument if `bytes` exceeds kMethodMemoryBudgetBytes; `what` names the array.
void check_memory(double bytes, const char* what);

}  // namespace dsrsic
