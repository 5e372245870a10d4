// Exact deterministic CRB (Slepian-Bangs), see dsrsic/crb.hpp for the formulas.
#include "dsrsic/crb.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <complex>
#include <limits>
#include <string>
#include <vector>

#include "dsrsic/detail/check.hpp"
#include "dsrsic/detail/interrupt.hpp"
#include "dsrsic/detail/constants.hpp"
#include "dsrsic/detail/fim.hpp"
#include "dsrsic/detail/phasor.hpp"
#include "dsrsic/reference_frame.hpp"

namespace dsrsic {

namespace {

using cd = std::complex<double>;
using detail::FimMoments;
constexpr int kParams = detail::kFimParams;
constexpr int kMaxI = detail::kFimMaxI;
constexpr int kMaxL = detail::kFimMaxL;

// Work limits of crb(), refused up front with a message instead of an allocation or a loop that can take
// the machine down: the FIM is 6P x 6P (256 targets: 12 MiB per matrix), the cross moments of every
// pair (p < q) cost M K phasor steps (2^32 in all: about ten seconds) and hold a K-vector (2^26: 1 GiB).
constexpr int kMaxTargets = 256;
constexpr long long kMaxCrossSteps = 1LL << 32;
constexpr long long kMaxCrossSnapshots = 1LL << 26;

// Powers of m and t of the monomial g_c of column c (see the header).
constexpr int kPowM[kParams] = {1, 1, 0, 0, 0, 0};
constexpr int kPowT[kParams] = {0, 1, 1, 2, 0, 0};

// Power sums sum_{k=0}^{K-1} k^l, l = 0..4 (Faulhaber, n = K - 1; exact up to a few roundings).
std::array<double, kMaxL + 1> power_sums(int count) {
  const double n = count - 1.0;
  const double s1 = n * (n + 1.0) / 2.0;
  return {double(count), s1, n * (n + 1.0) * (2.0 * n + 1.0) / 6.0, s1 * s1,
          n * (n + 1.0) * (2.0 * n + 1.0) * (3.0 * n * n + 3.0 * n - 1.0) / 30.0};
}

// beta_{p,c}: the complex factor of column c of target p (see the header).
std::array<cd, kParams> column_factors(const Ula& ula, const Target& t) {
  const double k0 = ula.wavenumber(), d = ula.spacing;
  const cd a = t.amplitude, mj(0.0, -1.0);
  return {mj * k0 * d * std::cos(t.theta0_deg * detail::kPi / 180.0) * a, mj * k0 * d * a, mj * k0 * a,
          mj * (0.5 * k0) * a, cd(1.0, 0.0), cd(0.0, 1.0)};
}

const char* param_name(Param p) {
  switch (p) {
    case Param::Theta0: return "theta0_deg";
    case Param::OmegaE: return "omega_e";
    case Param::VR: return "v_r";
    case Param::AR: return "a_r";
  }
  return "?";
}

}  // namespace

namespace detail {

// p == q: the product phasor is 1, S[i][l] = (sum_m m^i) (sum_k t_k^l).
FimMoments self_moments(int M, int K, double fs) {
  const auto sm = power_sums(M);
  const auto sk = power_sums(K);
  FimMoments S{};
  for (int i = 0; i <= kMaxI; ++i)
    for (int l = 0; l <= kMaxL; ++l) S[i][l] = sm[i] * (sk[l] / std::pow(fs, l));
  return S;
}

// p != q: conj(A_p) A_q = exp(i (psi_p - psi_q)) with psi = k0 (m d (s + w t) + v t + a t^2 / 2), i.e. for
// every m the quadratic phase c0 + c1 k + c2 k^2 in k.
FimMoments cross_moments_exact(const Ula& ula, const Sampling& smp, const Target& tp, const Target& tq) {
  const double k0 = ula.wavenumber(), d = ula.spacing, fs = smp.fs;
  const int K = smp.n_snapshots;
  const std::vector<cd> ones(K, cd(1.0, 0.0));
  const double ds = std::sin(tp.theta0_deg * kPi / 180.0) - std::sin(tq.theta0_deg * kPi / 180.0);
  const double dw = tp.omega_e - tq.omega_e, dv = tp.v_r - tq.v_r, da = tp.a_r - tq.a_r;
  FimMoments S{};
  for (int m = 0; m < ula.n_sensors; ++m) {
    detail::poll_interrupt();  // Ctrl-C (dsrsic/detail/interrupt.hpp): one poll per K phasor steps
    detail::QuadPhase ph;
    ph.c0 = k0 * m * d * ds;
    ph.c1 = k0 * (m * d * dw + dv) / fs;
    ph.c2 = 0.5 * k0 * da / (fs * fs);
    cd mom[kMaxL + 1];
    detail::moments_phasor(ones.data(), K, ph, 0.0, 1.0 / fs, kMaxL + 1, mom);
    double mi = 1.0;
    for (int i = 0; i <= kMaxI; ++i, mi *= m)
      for (int l = 0; l <= kMaxL; ++l) S[i][l] += mi * mom[l];
  }
  return S;
}

Eigen::MatrixXd assemble_fim(const Ula& ula, const std::vector<Target>& targets, double noise_power,
                             const FimMoments& self, const std::vector<std::vector<FimMoments>>& cross) {
  const int P = static_cast<int>(targets.size());
  const int n = kParams * P;
  std::vector<std::array<cd, kParams>> beta(P);
  for (int p = 0; p < P; ++p) beta[p] = column_factors(ula, targets[p]);
  const double scale = 2.0 / noise_power;
  Eigen::MatrixXd fim(n, n);
  for (int p = 0; p < P; ++p) {
    for (int q = p; q < P; ++q) {
      const FimMoments& S = (p == q) ? self : cross[p][q];
      for (int c = 0; c < kParams; ++c) {
        for (int c2 = 0; c2 < kParams; ++c2) {
          const cd s = S[kPowM[c] + kPowM[c2]][kPowT[c] + kPowT[c2]];
          const double f = scale * (std::conj(beta[p][c]) * beta[q][c2] * s).real();
          fim(kParams * p + c, kParams * q + c2) = f;
          fim(kParams * q + c2, kParams * p + c) = f;
        }
      }
    }
  }
  return fim;
}

Eigen::MatrixXd fim_covariance(const Eigen::MatrixXd& fim, const std::array<bool, 4>& known) {
  const int n = static_cast<int>(fim.rows());
  const int P = n / kParams;
  Eigen::MatrixXd cov;
  // ---- Reduced FIM: drop the known parameters and those that do not enter the model (F_ii = 0) ----
  std::vector<int> free_idx;
  std::vector<char> unidentifiable(n, 0);
  for (int p = 0; p < P; ++p) {
    for (int c = 0; c < kParams; ++c) {
      const int i = kParams * p + c;
      if (c < 4 && known[c]) continue;
      if (!(fim(i, i) > 0.0)) {
        unidentifiable[i] = 1;
        continue;
      }
      free_idx.push_back(i);
    }
  }

  cov.setZero(n, n);
  const int r = static_cast<int>(free_idx.size());
  if (r > 0) {
    Eigen::VectorXd s(r);
    for (int a = 0; a < r; ++a) s(a) = 1.0 / std::sqrt(fim(free_idx[a], free_idx[a]));
    Eigen::MatrixXd C(r, r);
    for (int a = 0; a < r; ++a)
      for (int b = 0; b < r; ++b) C(a, b) = s(a) * fim(free_idx[a], free_idx[b]) * s(b);
    C = 0.5 * (C + C.transpose()).eval();
    for (int a = 0; a < r; ++a) C(a, a) = 1.0;  // exact unit diagonal

    Eigen::MatrixXd Cinv(r, r);
    std::vector<char> bad(r, 0);
    // Fast certificate of full rank without the eigendecomposition: lambda_max <= trace(C) = r and
    // lambda_min >= 1 / trace(C^-1), so 1 / trace(C^-1) > kCrbRankTol * r implies the eigenvalue test below.
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(C);
    bool full_rank = false;
    if (ldlt.info() == Eigen::Success && ldlt.isPositive()) {
      Cinv = ldlt.solve(Eigen::MatrixXd::Identity(r, r));
      const double tr = Cinv.trace();
      full_rank = std::isfinite(tr) && tr > 0 && 1.0 / tr > kCrbRankTol * r &&
                  (Cinv.diagonal().array() > 0.0).all();
    }
    if (!full_rank) {  // else Cinv is the LDLT inverse above (what the eigenvalue test would select too)
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(C);
      const Eigen::VectorXd& lam = es.eigenvalues();  // ascending
      const double thresh = kCrbRankTol * lam(r - 1);
      if (lam(0) > thresh) {
        Cinv = ldlt.solve(Eigen::MatrixXd::Identity(r, r));
      } else {
        const Eigen::MatrixXd& V = es.eigenvectors();
        Eigen::VectorXd inv_lam(r);
        for (int a = 0; a < r; ++a) inv_lam(a) = lam(a) > thresh ? 1.0 / lam(a) : 0.0;
        Cinv = V * inv_lam.asDiagonal() * V.transpose();
        for (int a = 0; a < r; ++a) {
          double null_part = 0.0;
          for (int e = 0; e < r; ++e)
            if (!(lam(e) > thresh)) null_part += V(a, e) * V(a, e);
          bad[a] = null_part > kCrbNullTol;
        }
      }
    }
    for (int a = 0; a < r; ++a) {
      if (!(Cinv(a, a) > 0.0) || !std::isfinite(Cinv(a, a))) bad[a] = 1;  // numerically singular
      if (bad[a]) unidentifiable[free_idx[a]] = 1;
    }
    for (int a = 0; a < r; ++a) {
      if (bad[a]) continue;
      for (int b = 0; b < r; ++b) {
        if (bad[b]) continue;
        cov(free_idx[a], free_idx[b]) = s(a) * Cinv(a, b) * s(b);
      }
    }
  }
  const double inf = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i)
    if (unidentifiable[i]) cov(i, i) = inf;

  return cov;
}

}  // namespace detail

void CrbOptions::validate() const {
  DSRSIC_CHECK(std::isfinite(noise_power) && noise_power > 0,
               "noise_power: expected a finite value > 0, got ", noise_power);
  bool seen[4] = {false, false, false, false};
  for (std::size_t i = 0; i < known.size(); ++i) {
    const int v = static_cast<int>(known[i]);
    DSRSIC_CHECK(v >= 0 && v < 4, "known[", i, "]: not a Param value (", v, ")");
    DSRSIC_CHECK(!seen[v], "known: duplicate entry ", param_name(known[i]));
    seen[v] = true;
  }
}

CrbResult crb(const Ula& ula, const Sampling& sampling, const std::vector<Target>& targets,
              const CrbOptions& options) {
  options.validate();
  DSRSIC_CHECK(!targets.empty(), "targets: expected at least one target, got none");
  for (std::size_t p = 0; p < targets.size(); ++p) {
    const std::string name = "targets[" + std::to_string(p) + "]";
    targets[p].validate(name.c_str());
  }
  // Ula / Sampling validate in their constructors; re-check the fields (they are public and mutable).
  DSRSIC_CHECK(ula.n_sensors >= 1 && std::isfinite(ula.spacing) && ula.spacing > 0 &&
                   std::isfinite(ula.wavelength) && ula.wavelength > 0,
               "ula: invalid array (n_sensors >= 1, spacing > 0, wavelength > 0 required)");
  DSRSIC_CHECK(sampling.n_snapshots >= 1 && std::isfinite(sampling.fs) && sampling.fs > 0,
               "sampling: invalid sampling (fs > 0, n_snapshots >= 1 required)");
  check_reference(ula, options.reference_epoch, options.reference_element);
  DSRSIC_CHECK(std::isfinite(2.0 / options.noise_power),
               "noise_power: the Fisher information 2 / noise_power overflows, expected noise_power >= 1.2e-308, got ",
               options.noise_power);
  DSRSIC_CHECK(targets.size() <= static_cast<std::size_t>(kMaxTargets), "targets: expected at most ", kMaxTargets,
               " targets (the FIM is 6P x 6P), got ", targets.size());
  for (std::size_t p = 0; p < targets.size(); ++p) {
    const std::string name = "targets[" + std::to_string(p) + "]";
    check_phase_finite(ula, sampling, targets[p], name.c_str());
  }

  const int P = static_cast<int>(targets.size());
  if (P > 1) {
    const long long pairs = static_cast<long long>(P) * (P - 1) / 2;
    const long long steps = pairs * ula.n_sensors;  // <= 32640 * (2^31 - 1): fits 64 bits
    DSRSIC_CHECK(sampling.n_snapshots <= kMaxCrossSnapshots && steps <= kMaxCrossSteps / sampling.n_snapshots,
                 "crb: the cross-target moments of ", P, " targets need P (P-1)/2 * n_sensors * n_snapshots = ",
                 pairs, " * ", ula.n_sensors, " * ", sampling.n_snapshots,
                 " phasor steps (limit 2^32, n_snapshots <= 2^26); use fewer sensors, snapshots or targets");
  }
  const bool moved = options.reference_epoch != 0.0 || options.reference_element != 0.0;
  std::vector<Eigen::Matrix<double, 6, 6>> G;
  if (moved) {  // throws if a target has no real theta at the reference epoch
    for (int p = 0; p < P; ++p) {
      try {
        to_reference(ula, targets[p], options.reference_epoch, options.reference_element);
      } catch (const std::invalid_argument& e) {
        DSRSIC_CHECK(false, "targets[", p, "]: ", e.what());
      }
      G.push_back(detail::reference_jacobian(ula, targets[p], options.reference_epoch,
                                             options.reference_element));
    }
  }

  // ---- Full FIM (paper convention) ------------------------------------------------------------------
  const FimMoments self = detail::self_moments(ula.n_sensors, sampling.n_snapshots, sampling.fs);
  std::vector<std::vector<FimMoments>> cross(P, std::vector<FimMoments>(P));
  for (int p = 0; p < P; ++p)
    for (int q = p + 1; q < P; ++q)
      cross[p][q] = detail::cross_moments_exact(ula, sampling, targets[p], targets[q]);

  CrbResult res;
  res.reference_epoch = options.reference_epoch;
  res.reference_element = options.reference_element;
  res.fim = detail::assemble_fim(ula, targets, options.noise_power, self, cross);
  DSRSIC_CHECK(res.fim.allFinite(),
               "crb: the Fisher information overflows double precision (noise_power = ", options.noise_power,
               ", n_sensors = ", ula.n_sensors, ", n_snapshots = ", sampling.n_snapshots, ", wavenumber = ",
               ula.wavenumber(), " [rad/m]); expected a smaller |amplitude|^2 / noise_power, array or CPI");
  std::array<bool, 4> known{false, false, false, false};
  for (Param k : options.known) known[static_cast<int>(k)] = true;
  res.covariance = detail::fim_covariance(res.fim, known);
  // ---- Reported frame: C_c = G C G^T (dsrsic/reference_frame.hpp) ---------------------------------
  if (moved) res.covariance = detail::transform_covariance(res.covariance, G);

  // ---- Standard deviations in API units ------------------------------------------------------------
  res.targets.resize(P);
  for (int p = 0; p < P; ++p) {
    const auto sd = [&](int c) { return std::sqrt(res.covariance(kParams * p + c, kParams * p + c)); };
    res.targets[p].theta0_deg = sd(0) * detail::kRadToDeg;
    res.targets[p].omega_e = sd(1);
    res.targets[p].v_r = sd(2);
    res.targets[p].a_r = sd(3);
  }
  return res;
}

}  // namespace dsrsic
