// The stages of one SIC iteration on the working data R (M x K'), docs/algorithm.md section 4.
#pragma once

#include <array>
#include <complex>
#include <memory>

#include "dsrsic/result.hpp"
#include "dsrsic/types.hpp"
#include "dsrsic/detail/atom_kernel.hpp"
#include "dsrsic/detail/lm_driver.hpp"
#include "dsrsic/detail/plan.hpp"

namespace dsrsic::detail {

/// Block-sum front end: Y[m, j] = sum_{r<D} X[m, j D + r] (docs/algorithm.md section 2).
template <class T>
CMatrix decimate(const Eigen::Ref<const RowMatrix<std::complex<T>>>& x, int decimation, int n_threads);
/// The same from a time-major CPI (dsrsic::TimeMajor): one sequential read of the samples, all sensors of a
/// time sample at once, every block summed in the order of the row-major path (the same bits).
template <class T>
CMatrix decimate_time_major(const TimeMajor<std::complex<T>>& x, int decimation, int n_threads);
/// Both into an existing matrix y (resized to (M, K'); no allocation when it has that shape already).
template <class T>
void decimate_into(const Eigen::Ref<const RowMatrix<std::complex<T>>>& x, int decimation, int n_threads, CMatrix& y);
template <class T>
void decimate_time_major_into(const TimeMajor<std::complex<T>>& x, int decimation, int n_threads, CMatrix& y);

/// Parabolic interpolation of three samples f(-1) <= f(0) >= f(1) of |peak|: offset in [-0.5, 0.5].
double parabolic_offset(double fm, double f0, double fp);

/// What Step 1 reads: the time axis, the beams and the radial tables (parts of the Plan).
struct RadialView {
  const TimeAxis& axis;
  const BeamTables& beams;
  const RadialTables& tables;
};

struct RadialPeak {
  int beam = 0, i_a = 0, i_v = 0;
  double value = 0.0;     // P1 = |d_TA^H y_b|^2 / K' (Eq. 26); on the search stream |.|^2 / ||g_v||^2
  double v_interp = 0.0;  // v_r of the peak refined by parabolic interpolation of |.| over the v_r grid
  // Noise variance of one working sample, M * median(P1) / ln 2 over all map cells (P1 ~ sigma_w^2/M Exp(1)
  // for noise alone; the median ignores the few cells of the remaining targets).
  double noise_work = 0.0;
};
/// Step 1 (Eqs. 20, 23, 25, 26) over every beam, a_r and v_r of the grid.
RadialPeak radial_search(const RadialView& view, const CMatrix& r);
RadialPeak radial_search(const Plan& plan, const CMatrix& r);  ///< on the plan's parts

/// The Step-1 map B[ka](b, iv) = sum_j exp(+i k0 (v t_j + a t_j^2/2)) y_b[j] of the current residual,
/// kept up to date across SIC iterations without re-transforming the data: cancelling alpha A(u) changes
/// it by a rank-n_terms product (docs/algorithm.md section 4, "Step-1 map update"):
///   B -= alpha sum_n G_n(b) F_n(v),  G_n(b) = sum_m conj(w_b[m]) e^{-i k0 m d (s0 + w t_c)} (-i k0 m d w)^n/n!,
///   F_n(v) = sum_j (t_j - t_c)^n e^{-i psi_0(j)} chirp_a[j] e^{+i k0 v t_j}  (one FFT each),
/// exact up to the truncation of the series (first omitted term <= 1e-4 of the atom, Plan::map_terms).
class RadialMap {
 public:
  RadialMap(const RadialView& view, const CMatrix& r);
  RadialMap(const Plan& plan, const CMatrix& r);  ///< on the plan's parts
  /// The map's peak; with_noise = false leaves noise_work at 0, for noise() later.
  RadialPeak peak(bool with_noise = true) const;
  /// noise_work of the last peak() (the median of its cells; reorders them). Until the next peak() or
  /// add_atom, it may run concurrently with other work (docs/algorithm.md section 7).
  double noise() const;
  /// Applies R <- R + alpha A(u) to the map.
  void add_atom(const Params& u, std::complex<double> alpha);

 private:
  RadialView plan_;
  std::vector<Eigen::MatrixXcd> b_;        // per kept a_r: (N_b, N_v)
  mutable std::vector<double> cells_;      // the cells of the last peak(), for noise()
};

/// noise_work of RadialPeak from the map cells |B|^2 / ||g_v||^2 (reorders them).
double map_noise(const TimeAxis& axis, std::vector<double>& cells);

struct SteeringPeak {
  int i_theta = 0, i_omega = 0;
  double value = 0.0;     // P2 = |<A_SA, X_c>_F|^2 / (M K')   (Eq. 29)
  double s_interp = 0.0;  // sin(theta0) of the peak refined by parabolic interpolation over the theta grid
};
/// Step 2 (Eqs. 27-29) after compensating the common phase of (v_r, a_r); reads the time axis and the
/// steering tables.
SteeringPeak steering_search(const TimeAxis& axis, const SteeringTables& tables, const CMatrix& r, double v_r,
                             double a_r);
/// The search part of Step 2 from the compensated time sums q (M x N_omega, one column per omega_e point of
/// SteeringTables::w_search): Q[m, w] = sum_j Xc[m, j] exp(+i k0 m d w t_j).
SteeringPeak steering_peak(const TimeAxis& axis, const SteeringTables& tables, const Eigen::MatrixXcd& q);

/// Direct 4-D search (Sec. 3.3): argmax of |<A(u), R>|^2 over the full grid, atoms on the fly; reads the
/// time axis and the grid points of the steering and radial tables.
std::array<int, 4> search_4d(const TimeAxis& axis, const SteeringTables& steering, const RadialTables& radial,
                             const CMatrix& r);

/// <A(u), R>_F = sum_{m,j} R[m,j] exp(+i psi_m(t_j; u)).
std::complex<double> correlate(const Plan& plan, const CMatrix& r, const Params& u);

struct CostDerivatives {
  std::complex<double> c;     // <A(u), R>_F
  double cost = 0.0;          // J = |c|^2 / (M K')
  Eigen::Vector4d grad;       // dJ/du
  Eigen::Matrix4d hess;       // d2J/du2
  Eigen::Vector4cd dc;        // dc/du
  Eigen::Matrix4cd d2c;       // d2c/du2
};
/// Exact value, gradient and Hessian of the single-target cost (from 12 moments, one data pass) on the
/// given time axis (the working axis, or the block centres of the compressed refinement).
CostDerivatives cost_derivatives(const TimeAxis& axis, const CMatrix& r, const Params& u);

struct Refinement {
  Params u{};
  std::complex<double> c{};
  double cost = 0.0;
  RefineStatus status = RefineStatus::NotRefined;
  int iterations = 0;
};
/// Bound-constrained Levenberg-Marquardt maximisation of J from u0 (docs/algorithm.md section 4) on the
/// working data, c recomputed exactly at the final point.
/// step_tol: stopping tolerance on the scaled step (Options::refine_step_tol unless given).
Refinement refine(const Plan& plan, const CMatrix& r, const Params& u0, double step_tol = 0.0);

/// The single-target LM of refine() on any time axis (the working one or the compressed one) and box;
/// taylor_final: c after an unevaluated final step from the Taylor expansion of the last evaluation
/// instead of a correlation pass.
Refinement refine_on(const TimeAxis& axis, const CMatrix& r, const Params& u0, const Params& lo, const Params& hi,
                     const LmSettings& settings, bool taylor_final);
/// LM settings of the refinement: Options' iteration limit, step_tol (> 0) or Options::refine_step_tol.
LmSettings refine_settings(const Options& options, double step_tol);

/// Block length D_c of the compressed refinement for Options::refine_compression (docs/algorithm.md
/// section 4): 1 = off (exact LM only); a forced value as given; automatic (0): the largest divisor of K'
/// that leaves at least kMinCompressedBlocks blocks, used only when it is at least kMinCompressionBlock.
int compression_block(const TimeAxis& axis, int option);
inline constexpr int kMinCompressedBlocks = 32;  // one Doppler cell moves the phase by <= 2 pi / 32 per block
inline constexpr int kMinCompressionBlock = 8;   // below this a compressed iteration saves too little

/// Compressed refinement (docs/algorithm.md section 4) of Y = R + beta0 A(u0) from u0: the bounded LM on
/// the block-compressed, de-rotated data (atom_compress, blocks of `block` samples, one data pass that also
/// writes r <- Y when beta0 != 0), then the same LM polishing on the working data from the compressed
/// optimum (normally one moment pass); c at the final point comes from that pass (second-order Taylor
/// expansion over the last, unevaluated step of < step_tol curvature widths) instead of a correlation pass.
/// block >= 2 divides K'.
/// iterations: compressed + polishing LM iterations; status: that of the polishing.
/// polish = false (the SIC pass when backfitting refines the target again): the compressed optimum and its
/// c_c (the block-sum approximation of c, same scale) are returned without the working-data pass, unless the
/// compressed J fell below J(u0).
Refinement refine_compressed(const Plan& plan, CMatrix& r, const Params& u0, std::complex<double> beta0,
                             int block, double step_tol = 0.0, bool polish = true);

/// The compressed data of the refinement: R_c on the block centres (atom_compress), its de-rotation centre
/// and c there, c_centre = <A(centre), R + beta0 A(centre)>_F.
struct Compression {
  std::shared_ptr<const TimeAxis> axis;  // the block centres (decimation D D_c): the Plan's for its block
  CMatrix data;   // R_c, M x B
  Params centre{};
  std::complex<double> c_centre{};
};
/// One compression pass (atom_compress) of R + beta0 A(centre), writing the add-back into r when beta0 != 0;
/// sensor_sums as atom_compress's.
Compression compress(const Plan& plan, CMatrix& r, const Params& centre, std::complex<double> beta0, int block,
                     std::complex<double>* sensor_sums = nullptr);
/// refine_compressed from `start` on compressed data made around another centre (the SIC pass, whose
/// compression also gives Step 2's time sums; docs/algorithm.md section 4). The checks compare with the
/// centre: the result's J is never below J(centre), and without polishing the compressed optimum stays
/// within one Doppler cell of the centre. With start = centre this is refine_compressed above.
Refinement refine_compressed(const Plan& plan, CMatrix& r, const Compression& cmp, const Params& start,
                             double step_tol, bool polish);

/// Step 3 (Eqs. 30, 31): R <- R - alpha_work A(u); returns ||R||_F^2 after the update.
double cancel(const Plan& plan, CMatrix& r, const Params& u, std::complex<double> alpha_work);

/// ||R||_F^2, summed in a fixed order.
double energy(const CMatrix& r, int n_threads);

}  // namespace dsrsic::detail
