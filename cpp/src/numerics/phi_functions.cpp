#include "simmodheli/numerics/phi_functions.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "simmodheli/numerics/matvec.hpp"

namespace simmodheli {

namespace {

// Parlett & Reinsch's balancing by powers of two (as LAPACK's dgebal without permutations):
// D^-1 M D with row and column norms of each index brought within a factor of two. The
// similarity is exact in floating point, and phi_k(D^-1 M D) = D^-1 phi_k(M) D. It cuts the
// 1-norm of the rotor's equations (stiffnesses ~ Omega^2 beside unit couplings) and with it
// the squarings.
Eigen::VectorXd balance(Eigen::MatrixXd& A) {
  const Eigen::Index n = A.rows();
  Eigen::VectorXd d = Eigen::VectorXd::Ones(n);
  for (int sweep = 0; sweep < 100; ++sweep) {
    bool changed = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double c = A.col(i).cwiseAbs().sum() - std::abs(A(i, i));
      const double r = A.row(i).cwiseAbs().sum() - std::abs(A(i, i));
      if (c == 0.0 || r == 0.0) continue;
      double f = 1.0, cc = c, rr = r;
      const double s = c + r;
      while (cc < rr / 2.0) {
        cc *= 2.0;
        rr /= 2.0;
        f *= 2.0;
      }
      while (cc >= rr * 2.0) {
        cc /= 2.0;
        rr *= 2.0;
        f /= 2.0;
      }
      if (cc + rr < 0.95 * s) {
        changed = true;
        d[i] *= f;
        A.col(i) *= f;
        A.row(i) /= f;
      }
    }
    if (!changed) break;
  }
  return d;
}

// C = A B by the integrators' matrix-vector kernel (matvec.hpp), a column at a time: for
// the helicopter's 22 x 22 about three times fewer instructions than Eigen's product in a
// build for plain x86-64.
void multiply(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, Eigen::MatrixXd& C) {
  C.resize(A.rows(), B.cols());
  matmul(static_cast<std::size_t>(A.rows()), static_cast<std::size_t>(B.cols()), A.data(), B.data(), C.data());
}

constexpr double kTheta = 0.5;  // ||X||_1 after scaling
constexpr int kTerms = 14;      // Taylor terms: 0.5^14 / 17! < 1e-18

}  // namespace

PhiFunctions phi_functions(const Eigen::MatrixXd& M) {
  const Eigen::Index n = M.rows();
  if (M.cols() != n) {
    std::ostringstream os;
    os << "phi_functions: the matrix must be square, got " << M.rows() << " x " << M.cols();
    throw std::invalid_argument(os.str());
  }
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i)
      if (!std::isfinite(M(i, j))) {
        std::ostringstream os;
        os << "phi_functions: M(" << i << ", " << j << ") = " << M(i, j) << " is not finite";
        throw std::invalid_argument(os.str());
      }
  Eigen::MatrixXd A = M;
  const Eigen::VectorXd d = balance(A);
  const double norm = n ? A.cwiseAbs().colwise().sum().maxCoeff() : 0.0;
  int s = 1;
  if (norm > kTheta) s = std::max(1, static_cast<int>(std::ceil(std::log2(norm / kTheta))));
  const Eigen::MatrixXd X = std::ldexp(1.0, -s) * A;
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);

  // phi_3(X) = sum_j X^j / (j + 3)! by Horner, then phi_{k-1} = X phi_k + I / (k-1)!.
  auto inv_factorial = [](int k) {
    double f = 1.0;
    for (int i = 2; i <= k; ++i) f *= i;
    return 1.0 / f;
  };
  Eigen::MatrixXd p3 = inv_factorial(kTerms - 1 + 3) * I, next(n, n);
  for (int j = kTerms - 2; j >= 0; --j) {
    multiply(X, p3, next);
    next.diagonal().array() += inv_factorial(j + 3);
    p3.swap(next);
  }
  Eigen::MatrixXd p2, p1, p0;
  multiply(X, p3, p2);
  p2.diagonal().array() += 0.5;
  multiply(X, p2, p1);
  p1.diagonal().array() += 1.0;
  multiply(X, p1, p0);
  p0.diagonal().array() += 1.0;

  PhiFunctions out;
  Eigen::MatrixXd q0(n, n), q1(n, n), q2(n, n), q3(n, n);
  for (int k = 0; k < s; ++k) {
    if (k == s - 1) {  // p* are the functions at A / 2
      out.half_phi0 = p0;
      out.half_phi1 = p1;
    }
    multiply(p0, p3, q3);
    q3 += 0.5 * p1 + p2 + p3;
    q3 *= 0.125;
    multiply(p0, p2, q2);
    q2 += p1 + p2;
    q2 *= 0.25;
    multiply(p0, p1, q1);
    q1 += p1;
    q1 *= 0.5;
    multiply(p0, p0, q0);
    p0.swap(q0);
    p1.swap(q1);
    p2.swap(q2);
    p3.swap(q3);
  }
  // Undo the balancing: phi(M) = D phi(A) D^-1.
  const Eigen::VectorXd dinv = d.cwiseInverse();
  auto unbalance = [&](Eigen::MatrixXd& P) { P = d.asDiagonal() * P * dinv.asDiagonal(); };
  out.phi0 = std::move(p0);
  out.phi1 = std::move(p1);
  out.phi2 = std::move(p2);
  out.phi3 = std::move(p3);
  for (Eigen::MatrixXd* P : {&out.phi0, &out.phi1, &out.phi2, &out.phi3, &out.half_phi0, &out.half_phi1}) unbalance(*P);
  return out;
}

}  // namespace simmodheli
