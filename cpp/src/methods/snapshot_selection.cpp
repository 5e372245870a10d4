#include "dsrsic/methods/snapshot_selection.hpp"

#include <cmath>

#include "dsrsic/detail/check.hpp"

namespace dsrsic {

int selected_span(int n_snapshots, const SnapshotSelection& sel) {
  DSRSIC_CHECK(sel.sub_cpi >= 1 && sel.sub_cpi <= n_snapshots, "sub_cpi: expected an integer in [1, ",
               n_snapshots, "] (1 = full CPI, s = the first K/s snapshots), got ", sel.sub_cpi);
  const int span = n_snapshots / sel.sub_cpi;
  DSRSIC_CHECK(sel.decimation >= 1 && sel.decimation <= span, "decimation: expected an integer in [1, ", span,
               "] (keep every D-th of the ", span, " selected snapshots), got ", sel.decimation);
  return span;
}

int selected_count(int n_snapshots, const SnapshotSelection& sel) {
  const int span = selected_span(n_snapshots, sel);
  return (span + sel.decimation - 1) / sel.decimation;
}

void check_memory(double bytes, const char* what) {
  DSRSIC_CHECK(bytes <= kMethodMemoryBudgetBytes, what, ": would need ", bytes / (1024.0 * 1024.0),
               " MiB, over the memory budget of ", kMethodMemoryBudgetBytes / (1024.0 * 1024.0),
               " MiB; hint: a smaller grid, a larger decimation or fewer sensors");
}

}  // namespace dsrsic
