// Step 2 (paper Eqs. 27-29): after compensating the common phase of (v_r, a_r), search (theta0, omega_e)
// over the theta0 grid and the omega_e points of SteeringTables::w_search:
//   P2[ith, iw] = | sum_{m,j} exp(+i k0 m d (s_ith + w_iw t_j)) Xc[m, j] |^2 / (M K').
// Factorised exactly as sum_m steer[ith, m] Q[m, iw] with Q[m, iw] = sum_j Xc[m, j] exp(+i k0 m d w t_j):
// O(N_omega M K' + N_theta N_omega M) instead of O(N_theta N_omega M K').
#include <algorithm>
#include <cmath>

#include "dsrsic/detail/constants.hpp"
#include "dsrsic/detail/atom_kernel.hpp"
#include "dsrsic/detail/openmp.hpp"
#include "dsrsic/detail/small_products.hpp"
#include "dsrsic/detail/stages.hpp"

namespace dsrsic::detail {

SteeringPeak steering_search(const TimeAxis& axis, const SteeringTables& tables, const CMatrix& r, double v_r,
                             double a_r) {
  const int M = axis.n_sensors, Kw = axis.n_work;
  // only the omega_e points of SteeringTables::w_search (docs/algorithm.md section 3)
  const int Nw = static_cast<int>(tables.w_search.size());
  Eigen::MatrixXcd q(M, Nw);
  // Q[m, w] = sum_j R[m, j] E_j F_j^m,  E_j = exp(+i k0 (v t_j + a t_j^2/2)),  F_j = exp(+i k0 d w t_j)
  CVector e(Kw);
  quad_phasor(QuadPhase{axis.k0 * (v_r * axis.t0 + 0.5 * a_r * axis.t0 * axis.t0),
                        axis.k0 * axis.dt * (v_r + a_r * axis.t0), 0.5 * axis.k0 * a_r * axis.dt * axis.dt},
              Kw, e.data());
  // In pieces of (omega_e point, group of kSensorGroup sensors) inside a CPI's team (each writes its own
  // entries of Q, so the result does not depend on the thread count): the group's first phasor row is
  // seeded directly, E_j F_j^m0, and stepped by F_j inside the group.
  constexpr int kSensorGroup = 4;
  const int n_groups = (M + kSensorGroup - 1) / kSensorGroup;
  const int tw = (team_tasks()) ? team_pieces(Nw * n_groups) : 1;
  const auto piece = [&](int pk) DSRSIC_INLINE_LAMBDA {
    for (int task = piece_begin(pk, tw, Nw * n_groups); task < piece_begin(pk + 1, tw, Nw * n_groups); ++task) {
      const int kw = task / n_groups, m0 = (task % n_groups) * kSensorGroup, m1 = std::min(M, m0 + kSensorGroup);
      const double w = tables.w_grid[tables.w_search[kw]];
      if (w == 0.0) {  // no drift: Q[m] = sum_j R[m, j] E_j
        for (int m = m0; m < m1; ++m) q(m, kw) = dotu(Kw, r.row(m).data(), e.data());
        continue;
      }
      CVector f(Kw), wm(Kw);
      const double kdw = axis.k0 * axis.ula.spacing * w;
      quad_phasor(QuadPhase{kdw * axis.t0, kdw * axis.dt, 0.0}, Kw, f.data());
      if (m0 == 0) {
        wm = e;
      } else {
        quad_phasor(QuadPhase{m0 * kdw * axis.t0, m0 * kdw * axis.dt, 0.0}, Kw, wm.data());  // F_j^m0
        wm.array() *= e.array();
      }
      for (int m = m0; m < m1; ++m) {
        if (m > m0) wm.array() *= f.array();
        q(m, kw) = dotu(Kw, r.row(m).data(), wm.data());  // sum_j R[m, j] wm[j] (no conjugation)
      }
    }
  };
  DSRSIC_TEAM_PIECES(tw, piece);
  return steering_peak(axis, tables, q);
}

SteeringPeak steering_peak(const TimeAxis& axis, const SteeringTables& tables, const Eigen::MatrixXcd& q) {
  const int M = axis.n_sensors, Kw = axis.n_work, Nw = static_cast<int>(q.cols());
  // P2 = |steer Q|^2 / (M K'): per theta row, one short unconjugated dot product per omega_e point
  Eigen::MatrixXd p2(tables.steer.rows(), Nw);
  const double inv_norm = 1.0 / (static_cast<double>(M) * Kw);
  const int n_theta = static_cast<int>(p2.rows());
  const int tw_rows = team_tasks() ? team_pieces(n_theta) : 1;
  const auto rows = [&](int pk) DSRSIC_INLINE_LAMBDA {
    for (int ith = piece_begin(pk, tw_rows, n_theta); ith < piece_begin(pk + 1, tw_rows, n_theta); ++ith) {
      for (int kw = 0; kw < Nw; ++kw)
        p2(ith, kw) = std::norm(dotu(M, tables.steer.row(ith).data(), q.col(kw).data())) * inv_norm;
    }
  };
  DSRSIC_TEAM_PIECES(tw_rows, rows);
  SteeringPeak best;
  best.value = -1.0;
  int kbest = 0;
  for (int ith = 0; ith < p2.rows(); ++ith)
    for (int kw = 0; kw < Nw; ++kw)
      if (p2(ith, kw) > best.value) {
        best.i_theta = ith;
        best.i_omega = tables.w_search[kw];
        best.value = p2(ith, kw);
        kbest = kw;
      }
  double off = 0.0;
  const int ith = best.i_theta;
  if (ith > 0 && ith + 1 < p2.rows())
    off = parabolic_offset(std::sqrt(p2(ith - 1, kbest)), std::sqrt(best.value), std::sqrt(p2(ith + 1, kbest)));
  const Grid& g = tables.theta_grid;
  best.s_interp = std::sin((g.point(ith) + off * g.step()) * kPi / 180.0);
  return best;
}

std::complex<double> correlate(const Plan& plan, const CMatrix& r, const Params& u) {
  return atom_correlate(plan, r, u);
}

}  // namespace dsrsic::detail
