// Matrix/vector aliases used at the public boundary. One CPI is (n_sensors x n_snapshots), row-major, so
// that a C-contiguous NumPy array of shape (M, K) maps onto it without a copy (SPEC section 1).
#pragma once

#include <Eigen/Core>
#include <complex>

namespace dsrsic {

using cdouble = std::complex<double>;
using cfloat = std::complex<float>;

template <class T>
using RowMatrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

using CMatrix = RowMatrix<cdouble>;   ///< (M, K) complex128 CPI
using CMatrixF = RowMatrix<cfloat>;   ///< (M, K) complex64 CPI

/// A time-major CPI (the interleaving of SigMF and most SDR files: the M sensors of one time sample next to
/// each other), seen as an (M, K) column-major matrix whose outer stride is the number of channels per time
/// sample in the file (>= M: the first M of them): sample k of sensor m at data()[k * outerStride() + m].
template <class T>
using TimeMajor = Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor>, 0,
                             Eigen::OuterStride<>>;
using CVector = Eigen::VectorXcd;
using RVector = Eigen::VectorXd;

}  // namespace dsrsic
