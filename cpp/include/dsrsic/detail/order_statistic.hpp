// Exact k-th smallest of a set of doubles by sample-bracketed selection (Floyd & Rivest 1975), for the map
// median of the Step-1 noise estimate (docs/algorithm.md section 5: sigma_w^2 / M = median(P1) / ln 2 over
// all map cells), evaluated once per Step-1 peak.
//
// A regular sample of kSample values brackets rank k between two sample order statistics lo <= hi chosen
// 3 standard deviations of the sample rank either side of k's expected position; one branch-free pass
// counts the values below lo and gathers those in [lo, hi] (with AVX2 where the CPU has it, see
// SelectKernel: ~2.6 instead of ~8.3 us for 6099 values). If rank k falls among the gathered values (the
// normal case), a histogram of them over 256 equal bins of [lo, hi] finds the bin holding it, a second
// branch-free pass moves that bin's values to the front, and std::nth_element finishes on those few
// (std::nth_element on all gathered values when they are few, or when hi - lo or its reciprocal is not
// finite); otherwise std::nth_element runs on the whole set. The result is therefore always exactly the
// value std::nth_element would place at position k; only the time depends on the data. On a 6099-cell
// noise map inside a CPI (fresh data, so its branches mispredict): ~25 us for std::nth_element after the
// scalar gather, ~15 us with the histogram, ~8 us with the AVX2 gather too, ~65 us for std::nth_element on
// the whole set.
#pragma once

#include <cstddef>
#include <vector>

namespace dsrsic::detail {

/// Which code runs the gather pass: Automatic takes the AVX2 version where the build has run-time dispatch
/// (DSRSIC_X86_DISPATCH) and the CPU has AVX2; Portable always the plain loop (the tests compare both).
enum class SelectKernel { Automatic, Portable };

/// The k-th smallest (0-based) element of `values` (finite or infinite, not NaN); 0 <= k < values.size().
/// The vector is used as work space (reordered). Throws std::invalid_argument for k out of range.
double kth_smallest(std::vector<double>& values, std::size_t k, SelectKernel kernel = SelectKernel::Automatic);

}  // namespace dsrsic::detail
