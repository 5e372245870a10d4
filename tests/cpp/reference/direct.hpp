// Direct (slow, obviously correct) C++ references for the GoogleTest suite: every phase is evaluated
// from its closed form with std::polar / std::exp, every sum is a plain loop. Nothing here uses the
// library's phasor recurrences, so a test comparing against these functions is an independent check.
//
// Conventions are those of SPEC.md / docs/algorithm.md:
//   psi_m(t; u) = k0 (m d (s0 + omega_e t) + v_r t + a_r t^2 / 2),   A[m, k] = exp(-i psi_m(t_k; u)).
#pragma once

#include <cmath>
#include <complex>
#include <cstdint>
#include <random>
#include <vector>

#include "dsrsic/types.hpp"

namespace dsrsic_test {

using cd = std::complex<double>;
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

/// exp(i psi_j) with psi_j = c0 + c1 j + c2 j^2 evaluated directly.
inline cd quad_exp(double c0, double c1, double c2, int j) {
  const double jd = static_cast<double>(j);
  return std::polar(1.0, c0 + c1 * jd + c2 * jd * jd);
}

/// Conjugate atom phase psi_m(t) of SPEC Eq. 17 (s0 = sin theta0).
inline double psi(double k0, double d, int m, double s0, double w, double v, double a, double t) {
  return k0 * (m * d * (s0 + w * t) + v * t + 0.5 * a * t * t);
}

/// Full atom A[m, j] = exp(-i psi_m(times[j])) on an arbitrary time axis.
inline dsrsic::CMatrix atom(int M, double k0, double d, const std::vector<double>& times, double s0,
                            double w, double v, double a) {
  dsrsic::CMatrix A(M, static_cast<Eigen::Index>(times.size()));
  for (int m = 0; m < M; ++m)
    for (std::size_t j = 0; j < times.size(); ++j)
      A(m, static_cast<Eigen::Index>(j)) = std::polar(1.0, -psi(k0, d, m, s0, w, v, a, times[j]));
  return A;
}

/// c(u) = sum_{m,j} R[m, j] exp(+i psi_m(times[j]; u))   (docs/algorithm.md section 4).
inline cd correlate(const dsrsic::CMatrix& R, double k0, double d, const std::vector<double>& times,
                    double s0, double w, double v, double a) {
  cd c = 0.0;
  for (Eigen::Index m = 0; m < R.rows(); ++m)
    for (Eigen::Index j = 0; j < R.cols(); ++j)
      c += R(m, j) * std::polar(1.0, psi(k0, d, static_cast<int>(m), s0, w, v, a,
                                         times[static_cast<std::size_t>(j)]));
  return c;
}

/// Block sums Y[m, j] = sum_{r<D} X[m, j D + r] by a plain loop.
template <class Mat>
dsrsic::CMatrix block_sum(const Mat& X, int D) {
  const Eigen::Index M = X.rows(), Kw = X.cols() / D;
  dsrsic::CMatrix Y(M, Kw);
  for (Eigen::Index m = 0; m < M; ++m)
    for (Eigen::Index j = 0; j < Kw; ++j) {
      cd s = 0.0;
      for (int r = 0; r < D; ++r) {
        const auto x = X(m, j * D + r);
        s += cd(static_cast<double>(x.real()), static_cast<double>(x.imag()));
      }
      Y(m, j) = s;
    }
  return Y;
}

/// Working time axis t_j = (j D + (D - 1)/2) / fs, j < K / D.
inline std::vector<double> work_times(double fs, int K, int D) {
  std::vector<double> t(static_cast<std::size_t>(K / D));
  for (std::size_t j = 0; j < t.size(); ++j) t[j] = (static_cast<double>(j) * D + 0.5 * (D - 1)) / fs;
  return t;
}

/// Full-rate time axis t_k = k / fs.
inline std::vector<double> full_times(double fs, int K) { return work_times(fs, K, 1); }

/// Dirichlet gain G_D(f) = sin(pi f D / fs) / (D sin(pi f / fs)), G_1 = G_D(0) = 1.
inline double dirichlet(double f, int D, double fs) {
  const double x = kPi * f / fs;
  if (D == 1 || x == 0.0) return 1.0;
  return std::sin(D * x) / (D * std::sin(x));
}

/// i.i.d. circular complex Gaussian matrix of variance `power` per entry.
inline dsrsic::CMatrix gaussian(int rows, int cols, double power, std::uint64_t seed) {
  std::mt19937_64 gen(seed);
  std::normal_distribution<double> n(0.0, std::sqrt(0.5 * power));
  dsrsic::CMatrix X(rows, cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) X(r, c) = cd(n(gen), n(gen));
  return X;
}

/// ||X||_F^2 by a plain loop.
inline double energy(const dsrsic::CMatrix& X) {
  double e = 0.0;
  for (Eigen::Index m = 0; m < X.rows(); ++m)
    for (Eigen::Index j = 0; j < X.cols(); ++j) e += std::norm(X(m, j));
  return e;
}

/// Wraps an angle difference to (-180, 180] deg.
inline double wrap_deg(double x) { return std::remainder(x, 360.0); }

}  // namespace dsrsic_test
