// D-SR-SIC estimator (paper Algorithm 1): front end, then for each target Step 1 (or the direct 4-D
// search), Step 2, optional refinement, LS amplitude and cancellation. docs/algorithm.md.
#include "dsrsic/estimator.hpp"

#include <array>
#include <cmath>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>

#include "dsrsic/detail/constants.hpp"
#include "dsrsic/detail/check.hpp"
#include "dsrsic/detail/interrupt.hpp"
#include "dsrsic/detail/joint_refine.hpp"
#include "dsrsic/detail/openmp.hpp"
#include "dsrsic/detail/plan.hpp"
#include "dsrsic/detail/scaling.hpp"
#include "dsrsic/detail/stages.hpp"
#include "dsrsic/detail/uncertainty.hpp"
#include "dsrsic/detail/work_cost.hpp"
#include "dsrsic/errors.hpp"
#include "dsrsic/reference_frame.hpp"

namespace dsrsic {

namespace {

// X: an (M, K) view of the CPI, row-major (Eigen::Ref<const RowMatrix<...>>) or time-major (TimeMajor<...>).
template <class View>
void check_input(const detail::Plan& plan, const View& x, std::optional<int> n_targets) {
  DSRSIC_CHECK(x.rows() == plan.n_sensors && x.cols() == plan.n_snapshots, "X: expected shape (",
               plan.n_sensors, ", ", plan.n_snapshots, ") (sensors x snapshots), got (", x.rows(), ", ",
               x.cols(), ")");
  if (n_targets) detail::check_identifiable(plan, *n_targets);
  detail::check_estimate_work(plan, n_targets);  // absurd work sizes, refused up front (detail/work_cost.hpp)
}

// A NonFiniteInput (dsrsic/errors.hpp: the position, for the callers of a batch) with DSRSIC_CHECK's
// " [file:line]" suffix.
[[noreturn]] void throw_non_finite(const std::string& what, long long m, long long k, int line) {
  std::ostringstream os;
  os << what << " [" << detail::base_name(__FILE__) << ":" << line << "]";
  throw NonFiniteInput(os.str(), -1, m, k);
}

// NaN/Inf would silently poison every correlation. Any non-finite input makes its block sum non-finite,
// so the (small) working data is checked (by normalise_scale); only on failure is the input scanned for the
// exact position.
template <class View>
void check_finite(bool finite, const View& x) {
  if (finite) return;
  for (Eigen::Index m = 0; m < x.rows(); ++m)
    for (Eigen::Index k = 0; k < x.cols(); ++k) {
      const auto v = x(m, k);
      if (!(std::isfinite(v.real()) && std::isfinite(v.imag())))
        throw_non_finite("X: contains NaN or Inf at (" + std::to_string(m) + ", " + std::to_string(k) + ")", m, k,
                         __LINE__);
    }
  throw_non_finite("X: contains NaN or Inf (block sums overflow: values too large)", -1, -1, __LINE__);
}

// The paper-convention target of the working estimate u (full-rate amplitude).
Target paper_target(const detail::Plan& plan, const detail::Params& u, std::complex<double> alpha_work) {
  Target t;
  t.theta0_deg = std::asin(std::min(1.0, std::max(-1.0, u[0]))) * 180.0 / detail::kPi;
  t.omega_e = u[1];
  t.v_r = u[2];
  t.a_r = u[3];
  t.amplitude = plan.full_rate_amplitude(alpha_work, u);
  return t;
}

// Reports the estimate at Options::reference_epoch / reference_element (dsrsic/reference_frame.hpp); the
// direction cosine at the reference is clamped to [-1, 1] (an algorithmic outcome never throws).
void finish_target(const detail::Plan& plan, const detail::Params& u, std::complex<double> alpha_work,
                   TargetEstimate& est) {
  const Target t = paper_target(plan, u, alpha_work);
  est.theta0_deg = t.theta0_deg;
  est.omega_e = t.omega_e;
  est.v_r = t.v_r;
  est.a_r = t.a_r;
  est.amplitude = t.amplitude;
  const double t_ref = plan.options.reference_epoch, m_ref = plan.options.reference_element;
  if (t_ref == 0.0 && m_ref == 0.0) return;
  const detail::ReferenceShift sh =
      detail::reference_shift(plan.ula, std::min(1.0, std::max(-1.0, u[0])), u[1], u[2], u[3], t_ref, m_ref);
  est.theta0_deg = std::asin(std::min(1.0, std::max(-1.0, sh.sin_theta))) * 180.0 / detail::kPi;
  est.v_r = sh.v_r;
  est.amplitude = t.amplitude * sh.phase;
}

// RELAX-style backfitting (docs/algorithm.md section 4): Options::backfit_cycles cycles, each re-refining
// every target with all the others cancelled.
void backfit(const detail::Plan& plan, CMatrix& r, std::vector<detail::Params>& params,
             std::vector<std::complex<double>>& alphas, Result& out) {
  const int n = static_cast<int>(params.size());
  const int cycles = plan.options.refine && n > 1 ? plan.options.backfit_cycles : 0;
  const double norm = static_cast<double>(plan.n_sensors) * plan.n_work, D = plan.decimation;
  out.backfit_cycles += cycles;
  const int block = detail::compression_block(plan, plan.options.refine_compression);
  for (int cycle = 0; cycle < cycles; ++cycle) {
    for (int p = 0; p < n; ++p) {
      detail::poll_interrupt();
      detail::Refinement rf;
      const detail::Params old_u = params[p];
      const std::complex<double> old_alpha = alphas[p];
      if (block > 1) {
        // target p is added back by the compression pass of the refinement
        rf = detail::refine_compressed(plan, r, old_u, old_alpha, block);
      } else {
        detail::cancel(plan, r, old_u, -old_alpha);  // add target p back
        rf = detail::refine(plan, r, old_u);
      }
      params[p] = rf.u;
      alphas[p] = rf.c / norm;
      TargetEstimate& est = out.targets[p];
      est.peak = rf.cost;
      est.refine_status = rf.status;
      est.refine_iterations += rf.iterations;
      out.residual_energy = detail::cancel(plan, r, params[p], alphas[p]) / D;
      finish_target(plan, params[p], alphas[p], est);
    }
  }
}

// Joint refinement (docs/algorithm.md section 4) of the clusters of Options::joint_refine, after backfit.
void joint(const detail::Plan& plan, CMatrix& r, std::vector<detail::Params>& params,
           std::vector<std::complex<double>>& alphas, Result& out) {
  if (!plan.options.refine) return;
  const double norm = static_cast<double>(plan.n_sensors) * plan.n_work;
  out.joint_targets = 0;  // counts the clusters of this (the last) joint pass
  out.joint_clusters = 0;
  for (const std::vector<int>& members : detail::joint_clusters(plan, params)) {
    const detail::JointRefinement jr = detail::joint_refine(plan, r, params, alphas, members);
    out.joint_iterations += jr.iterations;
    if (jr.status == RefineStatus::NotRefined) continue;
    out.joint_targets += static_cast<int>(members.size());
    ++out.joint_clusters;
    if (out.joint_status != RefineStatus::MaxIterationsReached) out.joint_status = jr.status;
    out.residual_energy = jr.residual / plan.decimation;
    for (int p : members) {
      out.targets[p].peak = std::norm(alphas[p]) * norm;  // J(u_p) of the final residual + target p
      finish_target(plan, params[p], alphas[p], out.targets[p]);
    }
  }
}

// Backfitting, then the joint refinement.
void refit(const detail::Plan& plan, CMatrix& r, std::vector<detail::Params>& params,
           std::vector<std::complex<double>>& alphas, Result& out) {
  backfit(plan, r, params, alphas, out);
  joint(plan, r, params, alphas, out);
}

// Refinement tolerance of the SIC pass when backfitting refines every target again afterwards.
constexpr double kSicStepTol = 1e-2;

// The estimates of one CPI while the SIC runs: the Result under construction and the working-domain
// parameters and amplitudes of the targets found so far.
struct Sic {
  Result out;
  std::vector<detail::Params> params;
  std::vector<std::complex<double>> alphas;
};

// Stopping-rule statistic of a Step-1 peak (docs/algorithm.md section 5): the peak over the map's noise.
double detection_statistic(const detail::Plan& plan, const detail::RadialPeak& rp) {
  return rp.noise_work > 0 ? rp.value * plan.n_sensors / rp.noise_work : (rp.value > 0 ? HUGE_VAL : 0.0);
}

// Step 1 of the current residual: the kept map (updated by series) or a new map by Eq. 26. with_noise =
// false: a kept map's peak without its noise estimate (RadialMap::noise() gives it later).
detail::RadialPeak step1(const detail::Plan& plan, const CMatrix& r, const std::optional<detail::RadialMap>& map,
                         Result& out, bool with_noise = true) {
  out.search_decimation = plan.stream.factor;
  return map ? map->peak(with_noise) : detail::radial_search(plan, r);
}

// One SIC iteration after Step 1 (rp; nullptr for the Direct-4D search, which needs none): the coarse peak
// (Step 2 from rp, or the 4-D search), the refinement with stopping tolerance `tol` (0: the option's),
// the LS amplitude and the cancellation of Eqs. 30-31. Appends the target to `sic`. refit_later: the
// backfitting will refine this target again (then the compressed refinement stops at its compressed optimum).
void extract(const detail::Plan& plan, CMatrix& r, const detail::RadialPeak* rp, double tol, bool refit_later,
             TargetEstimate est, Sic& sic) {
  Result& out = sic.out;
  std::array<int, 4> index{};
  detail::Params start{};
  const int block = detail::compression_block(plan, plan.options.refine_compression);
  std::optional<detail::Compression> shared;  // the compression pass shared by Step 2 and the refinement
  if (plan.options.search == Search::Direct4D) {
    index = detail::search_4d(plan, plan, plan, r);
    start = plan.grid_params(index);
    out.searched_grid = {static_cast<int>(plan.s_grid.size()), static_cast<int>(plan.w_grid.size()),
                         static_cast<int>(plan.v_grid.size()), static_cast<int>(plan.a_grid.size())};
  } else {
    // With one omega_e point and the compressed refinement, one compression pass around the Step-1 cell
    // (s0 = 0, omega_e, v_r, a_r on the grid) gives both Step 2's time sums (its sensor sums) and the SIC
    // refinement's compressed data (docs/algorithm.md section 4, "Compressed refinement").
    detail::SteeringPeak sp;
    if (plan.options.refine && block > 1 && plan.w_search.size() == 1) {
      const detail::Params centre{0.0, plan.w_grid[plan.w_search[0]], plan.v_grid[rp->i_v], plan.a_grid[rp->i_a]};
      Eigen::MatrixXcd q(plan.n_sensors, 1);
      shared.emplace(detail::compress(plan, r, centre, 0.0, block, q.data()));
      sp = detail::steering_peak(plan, plan, q);
    } else {
      sp = detail::steering_search(plan, plan, r, plan.v_grid[rp->i_v], plan.a_grid[rp->i_a]);
    }
    index = {sp.i_theta, sp.i_omega, rp->i_v, rp->i_a};
    est.beam_theta_deg = plan.beam_deg[rp->beam];
    start = plan.grid_params(index);
    start[0] = sp.s_interp;  // refinement starts from the interpolated peak
    start[2] = rp->v_interp;
    out.searched_grid = {static_cast<int>(plan.s_grid.size()), static_cast<int>(plan.w_search.size()),
                         static_cast<int>(plan.v_grid.size()), static_cast<int>(plan.a_search.size())};
  }
  est.grid_index = index;
  detail::Params u = plan.grid_params(index);
  std::complex<double> c;
  if (plan.options.refine) {
    // the compressed refinement skips its polishing pass when backfitting refines this target again
    const bool polish = !(refit_later && plan.options.backfit_cycles > 0);
    const detail::Refinement rf = shared      ? detail::refine_compressed(plan, r, *shared, start, tol, polish)
                                  : block > 1 ? detail::refine_compressed(plan, r, start, 0.0, block, tol, polish)
                                              : detail::refine(plan, r, start, tol);
    u = rf.u;
    c = rf.c;
    est.refine_status = rf.status;
    est.refine_iterations = rf.iterations;
  } else {
    c = detail::correlate(plan, r, u);
  }
  const double norm = static_cast<double>(plan.n_sensors) * plan.n_work;
  const std::complex<double> alpha_work = c / norm;
  est.peak = std::norm(c) / norm;
  est.residual_energy = detail::cancel(plan, r, u, alpha_work) / plan.decimation;
  out.residual_energy = est.residual_energy;
  finish_target(plan, u, alpha_work, est);
  out.targets.push_back(est);
  sic.params.push_back(u);
  sic.alphas.push_back(alpha_work);
}

// SIC tolerance: when backfitting follows, every target is refined again with all the others cancelled,
// so the SIC pass only needs a cancellation good enough for the next detection (a 1e-2 curvature-width
// error leaves ~1e-4 of the target) and stops at a looser tolerance.
double sic_tolerance(const detail::Plan& plan, bool refit_later) {
  return refit_later && plan.options.backfit_cycles > 0 ? std::max(plan.options.refine_step_tol, kSicStepTol)
                                                        : 0.0;
}

// Fixed count: n SIC iterations, then the backfitting and the joint refinement. The Direct-4D search needs
// no Step-1 map (no detection statistic is reported).
void run_fixed(const detail::Plan& plan, CMatrix& r, int n, Sic& sic) {
  Result& out = sic.out;
  const bool direct = plan.options.search == Search::Direct4D;
  std::optional<detail::RadialMap> map;  // kept across iterations (series update) when the plan allows it
  if (!direct && plan.map_terms > 0 && n > 0) map.emplace(plan, r);
  const double tol = sic_tolerance(plan, n > 1);
  for (int p = 0; p < n; ++p) {
    detail::poll_interrupt();
    TargetEstimate est;
    if (direct) {
      extract(plan, r, nullptr, tol, n > 1, est, sic);
      continue;
    }
    // A fixed count does not stop on the statistic: with a kept map, the median of its cells (the noise
    // estimate) is a task that a team member runs beside Step 2 and the refinement (docs/algorithm.md
    // section 7).
    detail::RadialPeak rp = step1(plan, r, map, out, !map);
    {
      detail::ChildTasks noise_task;  // waits for the task at the end of the scope, also when extract throws
      if (map) {
#pragma omp task default(shared) if (detail::team_tasks())
        rp.noise_work = map->noise();
      }
      extract(plan, r, &rp, tol, n > 1, est, sic);
    }
    sic.out.targets.back().detection_statistic = detection_statistic(plan, rp);
    if (map && p + 1 < n) {
      map->add_atom(sic.params.back(), -sic.alphas.back());
      ++out.map_updates;
    }
  }
  refit(plan, r, sic.params, sic.alphas, out);
}

// Automatic count (docs/algorithm.md section 5): extract while the Step-1 peak of the residual exceeds the
// threshold, at most `cap` targets; from the second target on, every target found so far is re-fitted
// (RELAX) before the residual is tested for the next one, so that the imperfect cancellation of a biased
// estimate is not mistaken for a new target.
void run_automatic(const detail::Plan& plan, CMatrix& r, int cap, Sic& sic) {
  Result& out = sic.out;
  std::optional<detail::RadialMap> map;
  if (plan.map_terms > 0 && cap > 0) map.emplace(plan, r);
  const bool refits = plan.options.refine &&
                      (plan.options.backfit_cycles > 0 || plan.options.joint_refine != JointRefine::Off);
  const double tol = sic_tolerance(plan, true);
  for (int p = 0; p < cap; ++p) {
    detail::poll_interrupt();
    TargetEstimate est;
    const detail::RadialPeak rp = step1(plan, r, map, out);
    est.detection_statistic = detection_statistic(plan, rp);
    if (!(est.detection_statistic >= out.threshold)) break;
    // from the second target on, the refit below refines every target again (the first one too)
    extract(plan, r, &rp, tol, refits && p >= 1, est, sic);
    const bool more = p + 1 < cap;
    if (refits && sic.params.size() > 1) {
      refit(plan, r, sic.params, sic.alphas, out);
      if (map && more) map.emplace(plan, r);  // several atoms changed: the map is rebuilt from the residual
    } else if (map && more) {
      map->add_atom(sic.params.back(), -sic.alphas.back());
      ++out.map_updates;
    }
  }
}

// One CPI on its normalised working data r, of energy ||r||^2 = energy.
Result run(const detail::Plan& plan, CMatrix& r, double energy, std::optional<int> n_requested) {
  const long long capacity = static_cast<long long>(plan.n_sensors) * plan.n_work;
  Sic sic;
  Result& out = sic.out;
  out.profile = plan.options.profile;
  out.decimation = plan.decimation;
  out.input_energy = energy / plan.decimation;
  out.residual_energy = out.input_energy;
  const long long n_cells = static_cast<long long>(plan.beam_conj.rows()) *
                            static_cast<long long>(plan.a_search.size()) * static_cast<long long>(plan.v_grid.size());
  out.threshold = std::log(static_cast<double>(n_cells)) - std::log(plan.options.false_alarm);  // no overflow
  out.automatic_count = !n_requested;
  if (n_requested)
    run_fixed(plan, r, *n_requested, sic);
  else
    run_automatic(plan, r, static_cast<int>(std::min<long long>(plan.options.max_targets, capacity)), sic);
  const int n_targets = static_cast<int>(sic.params.size());
  const double dof = static_cast<double>(capacity) - 6.0 * n_targets;
  out.noise_power = dof > 0 ? out.residual_energy / dof : 0.0;  // ||R||^2 / (D (M K' - 6 P))
  out.reference_epoch = plan.options.reference_epoch;
  out.reference_element = plan.options.reference_element;
  if (plan.options.uncertainty && n_targets > 0) {
    std::vector<Target> paper;
    paper.reserve(sic.params.size());
    for (std::size_t p = 0; p < sic.params.size(); ++p)
      paper.push_back(paper_target(plan, sic.params[p], sic.alphas[p]));
    detail::attach_uncertainty(plan, paper, out);
  }
  out.status = plan.options.refine ? RefineStatus::Converged : RefineStatus::NotRefined;
  for (const TargetEstimate& est : out.targets)
    if (est.refine_status == RefineStatus::MaxIterationsReached) out.status = est.refine_status;
  return out;
}

// The working data (M x K') of the calling thread, kept from CPI to CPI: a fresh block per CPI (256 KB for
// Table 1) is, depending on the state of glibc's heap, mapped or trimmed and faulted in again every time
// (64 page faults, +28 % on a Table-1 CPI on the 2026-12-22 VM; benchmarks/README.md). A block above
// kKeptBytes is released after its CPI. A call made while the thread's block is in use (an estimate from a
// Python signal handler that an interrupt poll ran on this thread) gets a block of its own.
class WorkingData {
 public:
  WorkingData() : nested_(busy()) { busy() = true; }
  ~WorkingData() {
    if (nested_) return;
    busy() = false;
    if (static_cast<std::size_t>(kept().size()) * sizeof(std::complex<double>) > kKeptBytes) kept().resize(0, 0);
  }
  WorkingData(const WorkingData&) = delete;
  WorkingData& operator=(const WorkingData&) = delete;
  CMatrix& get() { return nested_ ? own_ : kept(); }

 private:
  static constexpr std::size_t kKeptBytes = std::size_t{16} << 20;  // e.g. M = 64, K' = 16384
  static CMatrix& kept() {
    thread_local CMatrix m;
    return m;
  }
  static bool& busy() {
    thread_local bool b = false;
    return b;
  }
  bool nested_;
  CMatrix own_;
};

// One CPI from an (M, K) view (row-major or time-major, of complex<T>): the front end is the only stage
// that reads X, and both layouts give it the same working data bit for bit.
template <class T, class View>
Result estimate_one(const detail::Plan& plan, const View& x, std::optional<int> n_targets) {
  check_input(plan, x, n_targets);
  WorkingData work;
  CMatrix& y = work.get();
  if constexpr (std::is_same_v<View, TimeMajor<std::complex<T>>>)
    detail::decimate_time_major_into<T>(x, plan.decimation, plan.n_threads, y);
  else
    detail::decimate_into<T>(x, plan.decimation, plan.n_threads, y);
  const detail::Normalised scale = detail::normalise_scale(y, plan.decimation);  // exact 2^-e (detail/scaling.hpp)
  check_finite(scale.finite, x);
  Result out = run(plan, y, scale.energy, n_targets);
  detail::unscale(out, scale.e);
  return out;
}

// B CPIs, one per OpenMP thread; cpi(b) is CPI b's (M, K) view, of complex<T>.
template <class T, class Cpi>
std::vector<Result> estimate_many(const detail::Plan& plan, int batch, const Cpi& cpi, std::optional<int> n_targets) {
  if (n_targets) detail::check_identifiable(plan, *n_targets);  // named once, not as an error of X[0]
  detail::check_estimate_work(plan, n_targets);
  std::vector<Result> out(batch);
  std::vector<std::string> errors(batch);
  std::vector<std::optional<std::array<long long, 2>>> non_finite(batch);  // (sensor, sample) of a NonFiniteInput
  detail::RegionInterrupt stop;
  // One CPI per thread; inside, every stage runs single-threaded (nested regions are inactive), and the
  // results are identical to one-by-one calls because no stage depends on the thread count. Never more
  // threads than CPIs: a batch of one CPI runs on the calling thread alone (an idle member would spin).
  const int threads = std::max(1, std::min(plan.n_threads, batch));
  (void)threads;  // used by the pragma only (a serial build ignores it)
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (int b = 0; b < batch; ++b) {
    if (stop.poll()) continue;
    try {
      out[b] = estimate_one<T>(plan, cpi(b), n_targets);
    } catch (const detail::Interrupted&) {
      (void)stop.poll();  // the flag is up: every thread skips its remaining CPIs
    } catch (const NonFiniteInput& e) {
      errors[b] = e.what();
      non_finite[b] = std::array<long long, 2>{e.sensor(), e.sample()};
    } catch (const std::exception& e) {
      errors[b] = e.what();
    }
  }
  stop.rethrow();
  for (int b = 0; b < batch; ++b) {
    if (errors[b].empty()) continue;
    const std::string what = "X[" + std::to_string(b) + "]: " + errors[b];
    if (non_finite[b]) throw NonFiniteInput(what, b, (*non_finite[b])[0], (*non_finite[b])[1]);
    throw std::invalid_argument(what);
  }
  return out;
}

// (B*M, K) rows: CPI b is rows [b M, (b + 1) M).
template <class T>
std::vector<Result> estimate_many(const detail::Plan& plan, const Eigen::Ref<const RowMatrix<std::complex<T>>>& x,
                                  std::optional<int> n_targets) {
  const Eigen::Index M = plan.n_sensors;
  DSRSIC_CHECK(x.rows() % M == 0 && x.cols() == plan.n_snapshots,
               "X: expected a batch of shape (B, ", M, ", ", plan.n_snapshots, ") stored as (B*", M, ", ",
               plan.n_snapshots, "), got (", x.rows(), ", ", x.cols(), ")");
  using Rows = Eigen::Ref<const RowMatrix<std::complex<T>>>;
  return estimate_many<T>(plan, static_cast<int>(x.rows() / M),
                          [&](int b) { return Rows(x.middleRows(b * M, M)); }, n_targets);
}

// Time-major (M, B*K): CPI b is columns [b K, (b + 1) K) (consecutive CPIs of a recording).
template <class T>
std::vector<Result> estimate_many(const detail::Plan& plan, const TimeMajor<std::complex<T>>& x,
                                  std::optional<int> n_targets) {
  const Eigen::Index K = plan.n_snapshots;
  DSRSIC_CHECK(x.rows() == plan.n_sensors && x.cols() % K == 0,
               "X: expected a time-major batch of B consecutive CPIs, (", plan.n_sensors, ", B*", K,
               ") (sensors x snapshots), got (", x.rows(), ", ", x.cols(), ")");
  using Cols = TimeMajor<std::complex<T>>;
  return estimate_many<T>(plan, static_cast<int>(x.cols() / K),
                          [&](int b) { return Cols(x.middleCols(b * K, K)); }, n_targets);
}

}  // namespace

namespace {
// One CPI runs in a team (detail::run_team) whose stages share their chunks as tasks; the Direct-4D search
// keeps its own parallel region (it would run on one thread inside a team).
int team_size(const detail::Plan& plan) { return plan.options.search == Search::Direct4D ? 1 : plan.n_threads; }

const Options& checked_reference(const Ula& ula, const Sampling& sampling, const SearchGrid& grid,
                                 const Options& options) {
  check_reference(ula, options.reference_epoch, options.reference_element);
  options.validate();  // the search check below reads the decimation
  const int D = options.decimation > 0 ? options.decimation
                                       : decimation_factor(ula, sampling, grid, options.max_decimation_loss_db);
  detail::check_search_work(ula, sampling, grid, options, D);  // before the plan's tables are built
  return options;
}
}  // namespace

Estimator::Estimator(const Ula& ula, const Sampling& sampling, const SearchGrid& grid,
                     const Options& options)
    : plan_(std::make_shared<const detail::Plan>(ula, sampling, grid,
                                                 checked_reference(ula, sampling, grid, options))) {
  const int block = options.refine_compression, kw = plan_->n_work;
  if (block > 1)
    DSRSIC_CHECK(kw % block == 0 && kw / block >= 4, "refine_compression: a forced block length must divide the ",
                 "working length K' = ", kw, " and leave K' / D_c >= 4 blocks, got ", block);
}

Result Estimator::estimate(const Eigen::Ref<const CMatrix>& x, std::optional<int> n_targets) const {
  return detail::run_team(team_size(*plan_), [&] { return estimate_one<double>(*plan_, x, n_targets); });
}

Result Estimator::estimate(const Eigen::Ref<const CMatrixF>& x, std::optional<int> n_targets) const {
  return detail::run_team(team_size(*plan_), [&] { return estimate_one<float>(*plan_, x, n_targets); });
}

std::vector<Result> Estimator::estimate_batch(const Eigen::Ref<const CMatrix>& x,
                                              std::optional<int> n_targets) const {
  return estimate_many<double>(*plan_, x, n_targets);
}

std::vector<Result> Estimator::estimate_batch(const Eigen::Ref<const CMatrixF>& x,
                                              std::optional<int> n_targets) const {
  return estimate_many<float>(*plan_, x, n_targets);
}

Result Estimator::estimate_time_major(const TimeMajor<cdouble>& x, std::optional<int> n_targets) const {
  return detail::run_team(team_size(*plan_), [&] { return estimate_one<double>(*plan_, x, n_targets); });
}

Result Estimator::estimate_time_major(const TimeMajor<cfloat>& x, std::optional<int> n_targets) const {
  return detail::run_team(team_size(*plan_), [&] { return estimate_one<float>(*plan_, x, n_targets); });
}

std::vector<Result> Estimator::estimate_batch_time_major(const TimeMajor<cdouble>& x,
                                                         std::optional<int> n_targets) const {
  return estimate_many<double>(*plan_, x, n_targets);
}

std::vector<Result> Estimator::estimate_batch_time_major(const TimeMajor<cfloat>& x,
                                                         std::optional<int> n_targets) const {
  return estimate_many<float>(*plan_, x, n_targets);
}

const Ula& Estimator::ula() const { return plan_->ula; }
const Sampling& Estimator::sampling() const { return plan_->sampling; }
const SearchGrid& Estimator::grid() const { return plan_->grid; }
const Options& Estimator::options() const { return plan_->options; }
int Estimator::n_threads() const { return plan_->n_threads; }
int Estimator::decimation() const { return plan_->decimation; }
int Estimator::search_decimation() const { return plan_->stream.factor; }
double Estimator::search_loss_db() const { return plan_->stream.loss_db; }
std::vector<double> Estimator::beam_angles_deg() const { return plan_->beam_deg; }
double Estimator::beam_gain() const { return plan_->beam_gain; }

}  // namespace dsrsic
