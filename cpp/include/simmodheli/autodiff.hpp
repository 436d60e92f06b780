#pragma once
// Scalar-type helpers so the model's templated algorithms run on double and on
// Eigen's forward-mode AutoDiffScalar (exact Jacobians, no finite differences).
#include <Eigen/Core>
#include <cmath>
#include <unsupported/Eigen/AutoDiff>

namespace simmodheli {

/// Forward-mode scalar with N derivative directions (Eigen::Dynamic allowed).
template <int N>
using AutoDiff = Eigen::AutoDiffScalar<Eigen::Matrix<double, N, 1>>;

/// The plain value of a scalar (the scalar itself for double).
inline double value_of(double x) { return x; }
template <class D>
double value_of(const Eigen::AutoDiffScalar<D>& x) {
  return value_of(x.value());
}

/// atan2 for double and AD scalars. Eigen 3.4's AutoDiffScalar atan2 returns a dynamic-size
/// derivative (a heap allocation); this keeps the derivative type of the arguments. For x > 0
/// (the right half-plane, where the lifting surfaces take their incidence) it is atan(y / x):
/// the same angle within an ulp (the quotient's rounding, which atan does not amplify), for
/// 40 % of atan2's instructions (glibc 2.36: 50-70 against 125-150); on the y axis (x = +-0,
/// y != 0, a surface in a wash normal to it) +-pi/2, as atan2; elsewhere std::atan2.
inline double atan2_ad(double y, double x) {
  if (x > 0.0) return std::atan(y / x);
  if (x == 0.0 && y != 0.0) return std::copysign(M_PI_2, y);
  return std::atan2(y, x);
}
template <class D>
Eigen::AutoDiffScalar<D> atan2_ad(const Eigen::AutoDiffScalar<D>& y, const Eigen::AutoDiffScalar<D>& x) {
  const double yv = value_of(y), xv = value_of(x), r2 = xv * xv + yv * yv;
  Eigen::AutoDiffScalar<D> out(atan2_ad(yv, xv));
  out.derivatives() = (y.derivatives() * xv - x.derivatives() * yv) / r2;
  return out;
}

/// Seeds x (size N) as the independent variables of an AutoDiff vector.
template <int N, class Derived>
Eigen::Matrix<AutoDiff<N>, N, 1> seed_autodiff(const Eigen::MatrixBase<Derived>& x) {
  Eigen::Matrix<AutoDiff<N>, N, 1> out;
  const int n = static_cast<int>(x.size());
  if constexpr (N == Eigen::Dynamic) out.resize(n);
  for (int i = 0; i < n; ++i) {
    out[i].value() = x[i];
    out[i].derivatives() = Eigen::Matrix<double, N, 1>::Unit(n, i);
  }
  return out;
}

}  // namespace simmodheli
