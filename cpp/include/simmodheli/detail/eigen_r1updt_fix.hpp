#pragma once
// Eigen's NonLinearOptimization module with a fixed r1updt<double> (internal to the
// library; included by analysis/trim.cpp and by the test of the fix).
#include <unsupported/Eigen/NonLinearOptimization>

#include <vector>

// Eigen 3.4.0's port of MINPACK's r1updt (the QR update of HybridNonLinearSolver's
// Broyden rank-one Jacobian update) has a bug in its spike elimination: where the spike
// element w[j] is already zero it stores the identity in v_givens[j], overwriting the
// rotation computed for v in the first loop, and leaves w_givens[j] unset, an
// uninitialised JacobiRotation that r1mpyq then applies to Q and Q^T f. Which garbage it
// holds depends on the heap, so the same trim could fail with a NaN in some processes and
// not in others (seen as a NaN inflow; valgrind: "conditional jump depends on
// uninitialised value" in dogleg, from HybridNonLinearSolver::solveOneStep's vectors of
// rotations). This explicit specialization, declared before HybridNonLinearSolver is
// instantiated below, is Eigen's code with the identity stored where MINPACK's r1updt
// implies it (Moré, Garbow & Hillstrom, MINPACK, r1updt: a zero w(j) needs no rotation):
// w_givens[j], and v_givens[j] kept. tests/cpp/test_trim.cpp (TrimSolver.*) checks it. Include this header
// instead of <unsupported/Eigen/NonLinearOptimization> in every translation unit that
// instantiates HybridNonLinearSolver<..., double>.
namespace Eigen::internal {
template <>
inline void r1updt<double>(Matrix<double, Dynamic, Dynamic>& s, const Matrix<double, Dynamic, 1>& u,
                           std::vector<JacobiRotation<double>>& v_givens, std::vector<JacobiRotation<double>>& w_givens,
                           Matrix<double, Dynamic, 1>& v, Matrix<double, Dynamic, 1>& w, bool* sing) {
  using Index = DenseIndex;
  const JacobiRotation<double> identity(1.0, 0.0);
  const Index m = s.rows(), n = s.cols();
  eigen_assert(m == n && u.size() == m && v.size() == n && w.size() == n);
  JacobiRotation<double> givens;
  // Move the nontrivial part of the last column of s into w.
  w[n - 1] = s(n - 1, n - 1);
  // Rotate v into a multiple of the n-th unit vector, introducing a spike into w.
  for (Index j = n - 2; j >= 0; --j) {
    w[j] = 0.0;
    if (v[j] != 0.0) {
      givens.makeGivens(-v[n - 1], v[j]);
      v[n - 1] = givens.s() * v[j] + givens.c() * v[n - 1];
      v_givens[j] = givens;
      for (Index i = j; i < m; ++i) {
        const double temp = givens.c() * s(j, i) - givens.s() * w[i];
        w[i] = givens.s() * s(j, i) + givens.c() * w[i];
        s(j, i) = temp;
      }
    } else {
      v_givens[j] = identity;
    }
  }
  // Add the spike from the rank-one update to w.
  w += v[n - 1] * u;
  // Eliminate the spike.
  *sing = false;
  for (Index j = 0; j < n - 1; ++j) {
    if (w[j] != 0.0) {
      givens.makeGivens(-s(j, j), w[j]);
      for (Index i = j; i < m; ++i) {
        const double temp = givens.c() * s(j, i) + givens.s() * w[i];
        w[i] = -givens.s() * s(j, i) + givens.c() * w[i];
        s(j, i) = temp;
      }
      w_givens[j] = givens;
    } else {
      w_givens[j] = identity;  // Eigen 3.4.0: v_givens[j] = IdentityRotation
    }
    if (s(j, j) == 0.0) *sing = true;
  }
  // Move w back into the last column of s.
  s(n - 1, n - 1) = w[n - 1];
  if (s(n - 1, n - 1) == 0.0) *sing = true;
}
}  // namespace Eigen::internal
