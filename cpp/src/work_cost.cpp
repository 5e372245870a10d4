// Cost model of one estimate() call and the up-front refusal of absurd work sizes; see
// dsrsic/detail/work_cost.hpp.
#include "dsrsic/detail/work_cost.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "dsrsic/detail/check.hpp"
#include "dsrsic/detail/plan.hpp"

namespace dsrsic::detail {

namespace {

double passes(const Plan& plan) { return static_cast<double>(plan.n_sensors) * plan.n_work; }

double search_cost(const Plan& plan) {
  const double U = passes(plan);
  const double nt = static_cast<double>(plan.s_grid.size()), nv = static_cast<double>(plan.v_grid.size());
  if (plan.options.search == Search::Direct4D)
    return nt * static_cast<double>(plan.w_grid.size()) * nv * static_cast<double>(plan.a_grid.size()) * U;
  const double nb = static_cast<double>(plan.beam_conj.rows()), na = static_cast<double>(plan.a_search.size());
  return U * (nb * na + nt * static_cast<double>(plan.w_search.size())) + nb * na * nv;
}

double refine_cost(const Plan& plan) {
  return plan.options.refine ? kLmPassesPerIteration * plan.options.max_refine_iterations * passes(plan) : 0.0;
}

// Backfitting and joint refinement of n targets, summed over the target counts in [2, n] when `over_counts`
// (the refits of the automatic count: sum p = n (n + 1) / 2 - 1, sum p^2 = n (n + 1) (2 n + 1) / 6 - 1).
double refit_cost(const Plan& plan, double n, bool over_counts = false) {
  if (!plan.options.refine || n < 2) return 0.0;
  const double U = passes(plan);
  const double s1 = over_counts ? n * (n + 1) / 2 - 1 : n, s2 = over_counts ? n * (n + 1) * (2 * n + 1) / 6 - 1 : n * n;
  double c = plan.options.backfit_cycles * s1 * refine_cost(plan);
  const double it = plan.options.max_joint_iterations;
  if (plan.options.joint_refine == JointRefine::On) c += it * 16.0 * s2 * U;
  if (plan.options.joint_refine == JointRefine::Auto) c += it * 64.0 * s1 * U;
  return c;
}

long long identifiable_count(const Plan& plan) { return static_cast<long long>(plan.n_sensors) * plan.n_work / 3; }

}  // namespace

double estimate_cost(const Plan& plan, std::optional<int> n_targets) {
  const double per_target = search_cost(plan) + refine_cost(plan) + passes(plan);
  if (n_targets) return *n_targets * per_target + refit_cost(plan, *n_targets);
  const double cap = static_cast<double>(std::min<long long>(plan.options.max_targets, identifiable_count(plan)));
  return cap * per_target + refit_cost(plan, cap, true);
}

void check_identifiable(const Plan& plan, int n_targets) {
  const long long most = identifiable_count(plan);
  DSRSIC_CHECK(n_targets >= 0 && n_targets <= most, "n_targets: expected an integer in [0, ", most,
               "] or None (automatic), got ", n_targets, ": each target has 6 real unknowns (theta0, omega_e, ",
               "v_r, a_r, complex amplitude) and the working data holds 2 M K' = 2 * ", plan.n_sensors, " * ",
               plan.n_work, " real values, so more than M K' / 3 targets are unidentifiable");
}

void check_estimate_work(const Plan& plan, std::optional<int> n_targets) {
  const double cost = estimate_cost(plan, n_targets);
  if (cost <= kMaxWorkOps) return;
  const Options& o = plan.options;
  std::ostringstream os;
  os.precision(3);
  os << "the estimated cost of this call, " << cost << " complex multiply-adds (about " << cost / 1e9
     << " s on one core at 1e9 per second; docs/algorithm.md, 'Work limits'), exceeds the limit " << kMaxWorkOps
     << ": M K' = " << plan.n_sensors << " * " << plan.n_work << ", "
     << (n_targets ? "n_targets = " + std::to_string(*n_targets) : "max_targets = " + std::to_string(o.max_targets))
     << ", backfit_cycles = " << o.backfit_cycles << ", max_refine_iterations = " << o.max_refine_iterations
     << ", max_joint_iterations = " << o.max_joint_iterations << ", grid " << plan.s_grid.size() << " x "
     << plan.w_grid.size() << " x " << plan.v_grid.size() << " x " << plan.a_grid.size()
     << (o.search == Search::Direct4D ? " (direct 4-D search)" : "")
     << "; reduce the count, the cycles, the iteration limits or the grid";
  DSRSIC_CHECK(false, os.str());
}

void check_search_work(const Ula& ula, const Sampling& sampling, const SearchGrid& grid, const Options& options,
                       int decimation) {
  if (options.search != Search::Direct4D) return;
  const double points = static_cast<double>(grid.theta0_deg.n) * grid.omega_e.n * grid.v_r.n * grid.a_r.n;
  const double cost = points * ula.n_sensors * (static_cast<double>(sampling.n_snapshots) / decimation);
  std::ostringstream os;
  os.precision(3);
  os << "grid: the direct 4-D search of one target evaluates " << points << " grid points x M K' = "
     << ula.n_sensors << " * " << sampling.n_snapshots / decimation << ", an estimated " << cost
     << " complex multiply-adds (about " << cost / 1e9 << " s on one core at 1e9 per second), more than the limit "
     << kMaxWorkOps << "; use a coarser grid or search=\"decomposed\"";
  DSRSIC_CHECK(cost <= kMaxWorkOps, os.str());
}

}  // namespace dsrsic::detail
