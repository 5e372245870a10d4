#include "dsrsic/methods/joint_dictionary.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "dsrsic/detail/check.hpp"
#include "dsrsic/detail/constants.hpp"
#include "dsrsic/detail/fft.hpp"
#include "dsrsic/detail/openmp.hpp"
#include "dsrsic/detail/phasor.hpp"
#include "dsrsic/methods/snapshot_selection.hpp"
#include "method_checks.hpp"

namespace dsrsic {

namespace {

constexpr int kBlock = 256;  // time samples per forward() work item
// Below this many complex multiply-adds per call the operators run serially: a parallel region costs more
// than it saves (and, with libgomp's spinning barriers on a loaded machine, far more). Each output is
// computed by the same operations either way, so the result does not depend on it.
constexpr double kParallelWork = 2.0e6;

// Threads of one dictionary operator (adjoint / forward): n_pairs (theta0, omega_e) pairs of K samples with
// M sensors and Na x Nv time atoms each; serial below kParallelWork.
struct OperatorThreads {
  int n_threads;
  bool parallel;
};
OperatorThreads operator_threads(int n_pairs, int K, int M, int Na, int Nv, int n_threads) {
  return {detail::resolve_threads(n_threads),
          static_cast<double>(n_pairs) * K * (M + 2.0 * Na * Nv) >= kParallelWork};
}

CVector phasor(const detail::QuadPhase& p, int n) {
  CVector out(n);
  detail::quad_phasor(p, n, out.data());
  return out;
}

}  // namespace

JointDictionary::JointDictionary(const Ula& ula, const Sampling& sampling, const SearchGrid& grid, int decimation,
                                 int work_vectors, bool use_fft)
    : ula_(ula), sampling_(sampling), grid_(grid), decimation_(decimation) {
  const int K = sampling_.n_snapshots;
  DSRSIC_CHECK(decimation_ >= 1 && decimation_ <= K, "decimation: expected an integer in [1, ", K,
               "] (keep every D-th snapshot), got ", decimation_);
  n_samples_ = (K + decimation_ - 1) / decimation_;
  dt_ = decimation_ / sampling_.fs;
  // Doppler band of the grid [Hz] vs the working rate fs / D.
  const double T = K / sampling_.fs;
  const double lam = ula_.wavelength;
  const double band_v = (grid_.v_r.hi - grid_.v_r.lo) / lam;
  const double band_a = T * (std::max(grid_.a_r.hi, 0.0) - std::min(grid_.a_r.lo, 0.0)) / lam;
  const double band_w = (ula_.n_sensors - 1) * ula_.spacing *
                        (std::max(grid_.omega_e.hi, 0.0) - std::min(grid_.omega_e.lo, 0.0)) / lam;
  const double band = band_v + band_a + band_w;
  const double rate = sampling_.fs / decimation_;
  DSRSIC_CHECK(band < rate, "decimation: D = ", decimation_, " leaves a working rate fs/D = ", rate,
               " Hz, not above the Doppler band of the grid ", band, " Hz (v_r ", band_v, " + a_r ", band_a,
               " + omega_e ", band_w, " Hz): atoms would alias; hint: D < ", sampling_.fs / band);
  const double n_atoms = static_cast<double>(grid_.theta0_deg.n) * grid_.omega_e.n * grid_.v_r.n * grid_.a_r.n;
  // FFT along time when v_r maps onto the bins of an L-point DFT: k0 dv dt L = 2 pi, i.e. L = lambda / (dv dt)
  // an integer (to 1e-12), and the FFT is cheaper than the running powers (L log2 L < 2 N_v K').
  if (use_fft && grid_.v_r.n > 1) {
    const double Lr = lam / (grid_.v_r.step() * dt_);
    const double L = std::round(Lr);
    if (L >= 2.0 && std::abs(Lr - L) <= 1e-12 * Lr && L * std::log2(L) < 2.0 * grid_.v_r.n * n_samples_ &&
        L <= detail::kMaxFftLength)
      fft_len_ = static_cast<int>(L);
  }
  const double work = std::max(work_vectors, 1);
  const double n_pa = static_cast<double>(grid_.theta0_deg.n) * grid_.omega_e.n * grid_.a_r.n;
  check_memory(16.0 * (work * n_atoms + work * ula_.n_sensors * static_cast<double>(n_samples_) +
                       (grid_.a_r.n + 1.0) * n_samples_ + n_pa * fft_len_),
               "joint dictionary work arrays (coefficients, data vectors and FFT spectra, complex128)");
  n_atoms_ = static_cast<long long>(n_atoms);
  const double k0 = ula_.wavenumber();
  zc_ = phasor({0.0, k0 * grid_.v_r.step() * dt_, 0.0}, n_samples_);
  for (int ia = 0; ia < grid_.a_r.n; ++ia) {
    const double a = grid_.a_r.point(ia);
    dechirp_.push_back(phasor({0.0, k0 * grid_.v_r.lo * dt_, 0.5 * k0 * a * dt_ * dt_}, n_samples_));
  }
}

std::array<int, 4> JointDictionary::index(long long j) const {
  DSRSIC_CHECK(j >= 0 && j < n_atoms_, "j: expected an atom index in [0, ", n_atoms_, "), got ", j);
  const int iv = static_cast<int>(j % grid_.v_r.n);
  long long rest = j / grid_.v_r.n;
  const int ia = static_cast<int>(rest % grid_.a_r.n);
  rest /= grid_.a_r.n;
  const int iw = static_cast<int>(rest % grid_.omega_e.n);
  const int it = static_cast<int>(rest / grid_.omega_e.n);
  return {it, iw, iv, ia};
}

std::array<double, 4> JointDictionary::parameters(long long j) const {
  const auto i = index(j);
  return {grid_.theta0_deg.point(i[0]), grid_.omega_e.point(i[1]), grid_.v_r.point(i[2]), grid_.a_r.point(i[3])};
}

CMatrix JointDictionary::working_data(const Eigen::Ref<const CMatrix>& X) const {
  detail::check_cpi(X, ula_, sampling_);
  CMatrix y(ula_.n_sensors, n_samples_);
  for (int m = 0; m < ula_.n_sensors; ++m)
    for (int k = 0; k < n_samples_; ++k) y(m, k) = X(m, static_cast<Eigen::Index>(k) * decimation_);
  return y;
}

void JointDictionary::adjoint(const CMatrix& y, CVector& c, int n_threads) const {
  const int M = ula_.n_sensors, K = n_samples_;
  DSRSIC_CHECK(y.rows() == M && y.cols() == K, "y: expected (", M, ", ", K, "), got (", y.rows(), ", ", y.cols(),
               ")");
  c.resize(n_atoms_);
  const int Nw = grid_.omega_e.n, Na = grid_.a_r.n, Nv = grid_.v_r.n;
  const int n_pairs = grid_.theta0_deg.n * Nw;
  const double kd = ula_.wavenumber() * ula_.spacing;
  const OperatorThreads ot = operator_threads(n_pairs, K, M, Na, Nv, n_threads);
  (void)ot;  // used by the pragma only (a serial build ignores it)
  std::optional<detail::FftPlan<double>> plan;  // immutable, shared by the threads (each has its scratch)
  if (fft_len_ > 0) plan.emplace(fft_len_);
#ifdef _OPENMP
#pragma omp parallel num_threads(ot.n_threads) if (ot.parallel)
#endif
  {
    Eigen::ArrayXcd r(K), b(K), pw(K);
    const int L = fft_len_;
    std::vector<cdouble> fold(L), spec(L);
#ifdef _OPENMP
#pragma omp for schedule(static)
#endif
    for (int pair = 0; pair < n_pairs; ++pair) {
      const int it = pair / Nw, iw = pair % Nw;
      const double u = std::sin(grid_.theta0_deg.point(it) * detail::kPi / 180.0);
      detail::quad_phasor({kd * u, kd * grid_.omega_e.point(iw) * dt_, 0.0}, K, r.data());
      b = y.row(M - 1).transpose().array();
      for (int m = M - 2; m >= 0; --m) b = b * r + y.row(m).transpose().array();
      for (int ia = 0; ia < Na; ++ia) {
        pw = b * dechirp_[ia].array();
        const long long base = (static_cast<long long>(pair) * Na + ia) * Nv;
        if (L > 0) {  // c(i_v) = sum_n G[n] exp(+2 pi i i_v n / L), G = g folded modulo L
          std::fill(fold.begin(), fold.end(), cdouble(0.0, 0.0));
          for (int k = 0; k < K; ++k) fold[k % L] += pw[k];
          plan->inverse(fold.data(), spec.data());  // unscaled: spec[v] = sum_n fold[n] exp(+2 pi i v n / L)
          for (int iv = 0; iv < Nv; ++iv) c[base + iv] = spec[iv];
          continue;
        }
        for (int iv = 0; iv < Nv; ++iv) {
          cdouble s(0.0, 0.0);
          for (int k = 0; k < K; ++k) s += pw[k];
          c[base + iv] = s;
          if (iv + 1 < Nv) pw *= zc_.array();
        }
      }
    }
  }
}

void JointDictionary::forward(const CVector& c, CMatrix& y, int n_threads) const {
  const int M = ula_.n_sensors, K = n_samples_;
  DSRSIC_CHECK(c.size() == n_atoms_, "c: expected ", n_atoms_, " coefficients, got ", c.size());
  y.setZero(M, K);
  const int Nw = grid_.omega_e.n, Na = grid_.a_r.n, Nv = grid_.v_r.n;
  const int n_pairs = grid_.theta0_deg.n * Nw;
  std::vector<char> active(n_pairs, 0);
  const long long per_pair = static_cast<long long>(Na) * Nv;
  for (int pair = 0; pair < n_pairs; ++pair)
    for (long long j = pair * per_pair; j < (pair + 1) * per_pair; ++j)
      if (c[j] != cdouble(0.0, 0.0)) {
        active[pair] = 1;
        break;
      }
  const double kd = ula_.wavenumber() * ula_.spacing;
  const int n_blocks = (K + kBlock - 1) / kBlock;
  // FFT path: H_(pair, a)[n] = sum_iv c_iv exp(-2 pi i i_v n / L), then acc[k] = H[k mod L].
  const int Lf = fft_len_;
  std::vector<std::vector<cdouble>> spectra(Lf > 0 ? static_cast<size_t>(n_pairs) * Na : 0);
  if (Lf > 0) {
    const detail::FftPlan<double> plan(Lf);  // immutable, shared by the threads (each has its scratch)
#ifdef _OPENMP
#pragma omp parallel num_threads(detail::resolve_threads(n_threads)) if (static_cast<double>(n_pairs) * Na * Lf >= 1e5)
#endif
    {
      std::vector<cdouble> in(Lf);
#ifdef _OPENMP
#pragma omp for schedule(static)
#endif
      for (int q = 0; q < n_pairs * Na; ++q) {
        if (!active[q / Na]) continue;
        std::fill(in.begin(), in.end(), cdouble(0.0, 0.0));
        for (int iv = 0; iv < Nv; ++iv) in[iv] = c[static_cast<long long>(q) * Nv + iv];
        spectra[q].resize(static_cast<std::size_t>(Lf));
        plan.forward(in.data(), spectra[q].data());
      }
    }
  }
  const OperatorThreads ot = operator_threads(n_pairs, K, M, Na, Nv, n_threads);
  (void)ot;  // used by the pragma only (a serial build ignores it)
#ifdef _OPENMP
#pragma omp parallel num_threads(ot.n_threads) if (ot.parallel)
#endif
  {
    Eigen::ArrayXcd r(kBlock), s(kBlock), w(kBlock), acc(kBlock), zb(kBlock);
#ifdef _OPENMP
#pragma omp for schedule(static)
#endif
    for (int blk = 0; blk < n_blocks; ++blk) {
      const int k0 = blk * kBlock;
      const int L = std::min(kBlock, K - k0);
      zb.head(L) = zc_.segment(k0, L).array().conjugate();
      for (int pair = 0; pair < n_pairs; ++pair) {
        if (!active[pair]) continue;
        const int it = pair / Nw, iw = pair % Nw;
        const double u = std::sin(grid_.theta0_deg.point(it) * detail::kPi / 180.0);
        const double c1 = kd * grid_.omega_e.point(iw) * dt_;
        detail::quad_phasor({kd * u + c1 * k0, c1, 0.0}, L, r.data());
        w.head(L).setZero();
        for (int ia = 0; ia < Na; ++ia) {
          const long long base = (static_cast<long long>(pair) * Na + ia) * Nv;
          if (Lf > 0) {
            const std::vector<cdouble>& H = spectra[static_cast<size_t>(pair) * Na + ia];
            for (int kk = 0; kk < L; ++kk) acc[kk] = H[(k0 + kk) % Lf];
          } else {
            acc.head(L).setConstant(c[base + Nv - 1]);
            for (int iv = Nv - 2; iv >= 0; --iv) acc.head(L) = acc.head(L) * zb.head(L) + c[base + iv];
          }
          w.head(L) += acc.head(L) * dechirp_[ia].segment(k0, L).array().conjugate();
        }
        s.head(L).setConstant(cdouble(1.0, 0.0));
        for (int m = 0; m < M; ++m) {
          y.row(m).segment(k0, L).array() += (w.head(L) * s.head(L)).transpose();
          if (m + 1 < M) s.head(L) *= r.head(L).conjugate();
        }
      }
    }
  }
}

CMatrix JointDictionary::atom(long long j) const {
  const auto p = parameters(j);
  const double k0 = ula_.wavenumber(), d = ula_.spacing;
  const double u = std::sin(p[0] * detail::kPi / 180.0);
  CMatrix A(ula_.n_sensors, n_samples_);
  for (int m = 0; m < ula_.n_sensors; ++m) {
    const detail::QuadPhase ph{-k0 * m * d * u, -k0 * (m * d * p[1] + p[2]) * dt_, -0.5 * k0 * p[3] * dt_ * dt_};
    detail::quad_phasor(ph, n_samples_, A.row(m).data());
  }
  return A;
}

}  // namespace dsrsic
