// Exact k-th smallest of a set of doubles by sample-bracketed selection (Floyd & Rivest 1975), for the map
// median of the Step-1 noise estimate (docs/algorithm.md section 5: sigma_w^2 / M = median(P1) / ln 2 over
// all map cells), evaluated once per Step-1 peak.
//
// A regular sample of kSample values brackets rank k between two sample order statistics lo <= hi chosen
// 3 standard deviations of the sample rank either side of k's expected position; one branch-free pass
// counts the values below lo and gathers those in [lo, hi]; if rank k falls among the gathered values
// (the normal case) std::nth_element on them finishes, otherwise std::nth_element runs on the whole set.
// The result is therefore always exactly the value std::nth_element would place at position k; only the
// time depends on the data: ~3 x faster than std::nth_element on a 6000-cell noise map.
#pragma once

#include <cstddef>
#include <vector>

namespace dsrsic::detail {

/// The k-th smallest (0-based) element of `values` (finite or infinite, not NaN); 0 <= k < values.size().
/// The vector is used as work space (reordered). Throws std::invalid_argument for k out of range.
double kth_smallest(std::vector<double>& values, std::size_t k);

}  // namespace dsrsic::detail
