// Direct textbook references for the baselines' gtests: steering vectors by std::polar per element, the
// sample covariance and the spectra as plain loops, MUSIC by the signal-subspace projector form
// Q = (||a||^2 - ||E_s^H a||^2) / M (the library uses the noise subspace), CBF as the mean of |a^H x_k|^2 / M
// over the snapshots (the library uses a^H R a).
#pragma once

#include <Eigen/Eigenvalues>
#include <cmath>
#include <vector>

#include "dsrsic/types.hpp"
#include "reference/direct.hpp"

namespace dsrsic_test {

inline dsrsic::CVector steering(int M, double k0, double d, double theta_deg) {
  dsrsic::CVector a(M);
  for (int m = 0; m < M; ++m) a[m] = std::polar(1.0, -k0 * m * d * std::sin(theta_deg * kDeg));
  return a;
}

/// Selected snapshots: k = 0, D, 2D, ... < K / sub_cpi.
inline std::vector<int> selected(int K, int sub_cpi, int D) {
  std::vector<int> ks;
  for (int k = 0; k < K / sub_cpi; k += D) ks.push_back(k);
  return ks;
}

inline Eigen::MatrixXcd covariance(const dsrsic::CMatrix& X, int sub_cpi, int D) {
  const auto ks = selected(static_cast<int>(X.cols()), sub_cpi, D);
  const Eigen::Index M = X.rows();
  Eigen::MatrixXcd R = Eigen::MatrixXcd::Zero(M, M);
  for (int k : ks)
    for (Eigen::Index i = 0; i < M; ++i)
      for (Eigen::Index j = 0; j < M; ++j) R(i, j) += X(i, k) * std::conj(X(j, k));
  return R / static_cast<double>(ks.size());
}

inline double music_direct(const Eigen::MatrixXcd& R, int P, double k0, double d, double theta_deg) {
  const int M = static_cast<int>(R.rows());
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> es(R);
  const Eigen::MatrixXcd Es = es.eigenvectors().rightCols(P);
  const dsrsic::CVector a = steering(M, k0, d, theta_deg);
  const double q = (a.squaredNorm() - (Es.adjoint() * a).squaredNorm()) / M;
  return 1.0 / q;
}

inline double cbf_direct(const dsrsic::CMatrix& X, int sub_cpi, int D, double k0, double d, double theta_deg) {
  const int M = static_cast<int>(X.rows());
  const auto ks = selected(static_cast<int>(X.cols()), sub_cpi, D);
  const dsrsic::CVector a = steering(M, k0, d, theta_deg);
  double s = 0.0;
  for (int k : ks) {
    cd b = 0.0;
    for (int m = 0; m < M; ++m) b += std::conj(a[m]) * X(m, k);
    s += std::norm(b);
  }
  return s / ks.size() / M;
}

}  // namespace dsrsic_test
