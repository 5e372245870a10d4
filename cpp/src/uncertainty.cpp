// Per-target CRB of the final estimates (dsrsic/detail/uncertainty.hpp, docs/algorithm.md section 8).
#include "dsrsic/detail/uncertainty.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "dsrsic/detail/constants.hpp"
#include "dsrsic/detail/multiversion.hpp"
#include "dsrsic/detail/openmp.hpp"
#include "dsrsic/detail/phasor.hpp"
#include "dsrsic/reference_frame.hpp"

namespace dsrsic::detail {

namespace {

using cd = std::complex<double>;
constexpr int kMaxTerms = kCentredPowers - kFimMaxL;  // N <= 6: U[r] needs r < N + kFimMaxL <= 10
constexpr double kSeriesTol = 1e-6;   // first omitted term of the drift series, relative

// U[r] = sum_j tau_pow(r, j) e_j for r < NP (tau_pow column-major: column j holds the kCentredPowers powers
// of sample j); e interleaved (re, im). The samples are summed in four interleaved partial sums (j mod 4),
// combined as (s0 + s1) + (s2 + s3): one multiply-add chain per power would bound the loop by its latency.
// Each U[r] is the same sum for every NP.
template <int NP>
DSRSIC_ALWAYS_INLINE void tau_moments_n(const double* tau_pow, int Kp, const double* e, double* ur, double* ui) {
  constexpr int kWays = 4;
  double sr[kWays][NP] = {}, si[kWays][NP] = {};
  const auto add = [&](int w, int j) DSRSIC_INLINE_LAMBDA {
    const double* t = tau_pow + static_cast<std::ptrdiff_t>(j) * kCentredPowers;
    const double er = e[2 * j], ei = e[2 * j + 1];
    for (int r = 0; r < NP; ++r) {
      sr[w][r] += t[r] * er;
      si[w][r] += t[r] * ei;
    }
  };
  int j = 0;
  for (; j + kWays <= Kp; j += kWays)
    for (int w = 0; w < kWays; ++w) add(w, j + w);
  for (int w = 0; j < Kp; ++j, ++w) add(w, j);
  for (int r = 0; r < NP; ++r) {
    ur[r] = (sr[0][r] + sr[1][r]) + (sr[2][r] + sr[3][r]);
    ui[r] = (si[0][r] + si[1][r]) + (si[2][r] + si[3][r]);
  }
}

// The first n (1 <= n <= kCentredPowers) of the U[r]: only the powers a FIM needs (N + kFimMaxL for N
// series terms, kFimMaxL + 1 per sensor in the direct sum), not all kCentredPowers.
DSRSIC_TARGET_CLONES void tau_moments(const double* tau_pow, int Kp, const double* e, int n, double* ur, double* ui) {
  static_assert(kCentredPowers == 10, "tau_moments dispatches n = 1 .. 10");
  switch (n) {
    case 1: return tau_moments_n<1>(tau_pow, Kp, e, ur, ui);
    case 2: return tau_moments_n<2>(tau_pow, Kp, e, ur, ui);
    case 3: return tau_moments_n<3>(tau_pow, Kp, e, ur, ui);
    case 4: return tau_moments_n<4>(tau_pow, Kp, e, ur, ui);
    case 5: return tau_moments_n<5>(tau_pow, Kp, e, ur, ui);
    case 6: return tau_moments_n<6>(tau_pow, Kp, e, ur, ui);
    case 7: return tau_moments_n<7>(tau_pow, Kp, e, ur, ui);
    case 8: return tau_moments_n<8>(tau_pow, Kp, e, ur, ui);
    case 9: return tau_moments_n<9>(tau_pow, Kp, e, ur, ui);
    default: return tau_moments_n<10>(tau_pow, Kp, e, ur, ui);
  }
}

}  // namespace

FimMoments cross_moments_working(const Plan& plan, const Target& tp,
                                 const Target& tq) {
  const Ula& ula = plan.ula;
  const int M = plan.n_sensors, Kp = plan.n_work, D = plan.decimation;
  const double k0 = plan.k0, d = ula.spacing, tc = plan.t_centre;
  const double ds = std::sin(tp.theta0_deg * kPi / 180.0) - std::sin(tq.theta0_deg * kPi / 180.0);
  const double dw = tp.omega_e - tq.omega_e, dv = tp.v_r - tq.v_r, da = tp.a_r - tq.a_r;
  const double f_pq = (dv + da * tc + 0.5 * (M - 1) * d * dw) / ula.wavelength;
  const double gain = D * dirichlet_gain(f_pq, D, plan.sampling.fs);
  // Common time phase k0 (dv t_j + da t_j^2 / 2) with t_j = t0 + j dt, as a quadratic in j.
  const double t0 = plan.t0, dt = plan.dt;
  QuadPhase ph;
  ph.c0 = k0 * (dv * t0 + 0.5 * da * t0 * t0);
  ph.c1 = k0 * (dv + da * t0) * dt;
  ph.c2 = 0.5 * k0 * da * dt * dt;
  // U[r] = sum_j tau_j^r e_j for the phasor e_j of `q` (one pass over the time powers and the phasor).
  Eigen::Matrix<cd, Eigen::Dynamic, 1> e(Kp);
  const auto moments = [&](const QuadPhase& q, int n, cd* U) {
    quad_phasor(q, Kp, e.data());
    double ur[kCentredPowers], ui[kCentredPowers];
    tau_moments(plan.tau_pow.data(), Kp, reinterpret_cast<const double*>(e.data()), n, ur, ui);
    for (int r = 0; r < n; ++r) U[r] = cd(ur[r], ui[r]);
  };

  const double tau_max = std::max(tc - t0, t0 + dt * (Kp - 1) - tc);
  const double x = k0 * d * (M - 1) * std::abs(dw) * tau_max;
  int N = 1;
  double term = x;  // x^N / N!
  while (term > kSeriesTol && N < kMaxTerms) {
    ++N;
    term *= x / N;
  }
  FimMoments S{};
  double tcpow[kFimMaxL + 1];
  tcpow[0] = 1.0;
  for (int l = 1; l <= kFimMaxL; ++l) tcpow[l] = tcpow[l - 1] * tc;
  const auto from_tau = [&](const cd* U, int n, cd* w) {  // w[l] = sum_j tau^n t^l e_j, t = tau + t_c
    for (int l = 0; l <= kFimMaxL; ++l) {
      cd acc = 0.0;
      double binom = 1.0;  // C(l, r)
      for (int r = 0; r <= l; ++r) {
        acc += binom * tcpow[l - r] * U[n + r];
        binom = binom * (l - r) / (r + 1);
      }
      w[l] = acc;
    }
  };
  if (term <= kSeriesTol) {
    cd U[kCentredPowers];
    moments(ph, N + kFimMaxL, U);
    cd Z[kFimMaxI + kMaxTerms];
    for (cd& z : Z) z = 0.0;
    for (int m = 0; m < M; ++m) {
      const cd em = std::polar(1.0, k0 * m * d * (ds + dw * tc));
      double mi = 1.0;
      for (int i = 0; i < kFimMaxI + N; ++i, mi *= m) Z[i] += mi * em;
    }
    cd coef = 1.0;  // (i k0 d dw)^n / n!
    for (int n = 0; n < N; ++n) {
      cd w[kFimMaxL + 1];
      from_tau(U, n, w);
      for (int l = 0; l <= kFimMaxL; ++l)
        for (int i = 0; i <= kFimMaxI; ++i) S[i][l] += coef * Z[i + n] * w[l];
      coef *= cd(0.0, k0 * d * dw) / double(n + 1);
    }
  } else {  // fast drift difference: direct sum over the sensors on the working samples
    for (int m = 0; m < M; ++m) {
      QuadPhase pm = ph;
      pm.c0 += k0 * m * d * (ds + dw * t0);
      pm.c1 += k0 * m * d * dw * dt;
      cd U[kFimMaxL + 1], w[kFimMaxL + 1];
      moments(pm, kFimMaxL + 1, U);
      from_tau(U, 0, w);
      double mi = 1.0;
      for (int i = 0; i <= kFimMaxI; ++i, mi *= m)
        for (int l = 0; l <= kFimMaxL; ++l) S[i][l] += mi * w[l];
    }
  }
  for (auto& row : S)
    for (cd& v : row) v *= gain;
  return S;
}

void attach_uncertainty(const Plan& plan, const std::vector<Target>& paper, Result& out) {
  const int P = static_cast<int>(paper.size());
  if (P == 0) return;
  const SearchGrid& g = plan.grid;
  const double width[4] = {g.theta0_deg.hi - g.theta0_deg.lo, g.omega_e.hi - g.omega_e.lo,
                           g.v_r.hi - g.v_r.lo, g.a_r.hi - g.a_r.lo};
  std::array<bool, 4> known{};
  for (int c = 0; c < 4; ++c) known[c] = !(width[c] > 0.0);  // pinned by a one-point grid

  const FimMoments self = self_moments(plan.n_sensors, plan.n_snapshots, plan.sampling.fs);
  std::vector<std::vector<FimMoments>> cross(P, std::vector<FimMoments>(P));
  if (P > 1) {
    std::vector<std::array<int, 2>> pairs;  // p < q
    for (int p = 0; p < P; ++p)
      for (int q = p + 1; q < P; ++q) pairs.push_back({p, q});
    const int n_pairs = static_cast<int>(pairs.size());
    // in pieces of pairs (each writes its own entry: the result does not depend on the thread count)
    const int tw = (team_tasks()) ? team_pieces_any(n_pairs) : 1;  // compute on the estimates only
    const auto piece = [&](int pk) DSRSIC_INLINE_LAMBDA {
      for (int k = piece_begin(pk, tw, n_pairs); k < piece_begin(pk + 1, tw, n_pairs); ++k) {
        const int p = pairs[k][0], q = pairs[k][1];
        cross[p][q] = cross_moments_working(plan, paper[p], paper[q]);
      }
    };
    DSRSIC_TEAM_PIECES(tw, piece);
  }
  // Unit noise power; the bound scales with sigma^2 (std with sigma).
  const Eigen::MatrixXd fim = assemble_fim(plan.ula, paper, 1.0, self, cross);
  Eigen::MatrixXd cov = fim_covariance(fim, known);
  const double t_ref = plan.options.reference_epoch, m_ref = plan.options.reference_element;
  if (t_ref != 0.0 || m_ref != 0.0) {
    std::vector<Eigen::Matrix<double, 6, 6>> G(P);
    for (int p = 0; p < P; ++p) {
      // The estimator clamps sin(theta) at the reference to [-1, 1]; the Jacobian is then infinite in theta.
      G[p] = reference_jacobian(plan.ula, paper[p], t_ref, m_ref);
    }
    cov = transform_covariance(cov, G);
  }
  const double sigma = std::sqrt(std::max(0.0, out.noise_power));
  for (int p = 0; p < P; ++p) {
    double sd[4];
    for (int c = 0; c < 4; ++c) {
      const double v = cov(kFimParams * p + c, kFimParams * p + c);
      sd[c] = std::isfinite(v) ? std::sqrt(std::max(0.0, v)) * sigma
                               : std::numeric_limits<double>::infinity();
    }
    sd[0] *= kRadToDeg;
    TargetEstimate& est = out.targets[p];
    est.crb = TargetBound{sd[0], sd[1], sd[2], sd[3]};
    for (int c = 0; c < 4; ++c) est.unobservable[c] = width[c] > 0.0 && !(sd[c] < width[c]);
  }
}

}  // namespace dsrsic::detail
