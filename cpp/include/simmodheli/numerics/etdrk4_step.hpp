#pragma once
// One step of Cox & Matthews' ETDRK4 (J. Comput. Phys. 176, 2002, eq. 26-29) about a linear
// part L taken at x_L, and the linear part with its step matrices: the one kernel of the
// single-run exponential integrator (ExponentialRk4Integrator, method "etdrk4") and of the
// batch simulator's ETDRK4 members (SimulatorBatch, the Gymnasium environments), as
// rk4_step.hpp is for the classical RK4. Each caller keeps its own evaluation of f (the
// integrator counts and checks it, the batch calls the model) and its own failure
// convention; the arithmetic is this one, so the two give the same numbers bit for bit.
// The matrix-vector products are matvec.hpp's (one pass for a sum of products).
#include <Eigen/Core>
#include <initializer_list>
#include <vector>

#include "simmodheli/numerics/matvec.hpp"

namespace simmodheli {

/// A step's matrices for h: exp(hL), exp(hL/2), h/2 phi_1(hL/2) and h times the weights
/// phi_1 - 3 phi_2 + 4 phi_3, 2 phi_2 - 4 phi_3, -phi_2 + 4 phi_3 (h = 0: not set).
struct Etdrk4Matrices {
  double h = 0.0;
  Eigen::MatrixXd E, E2, Q, B1, B2, B4;
  /// The matrices of h L (phi_functions: allocates).
  void set(const Eigen::MatrixXd& L, double step);
  bool all_finite() const;
};

/// The linear part L = df/dx at x_L, the scheduling quantities there (s_set: s is L's,
/// set at the first step after L was taken), and the step matrices of the last step sizes
/// (two by default: a retry halves the step; the adaptive method keeps one per rung in use).
struct Etdrk4Linear {
  Eigen::MatrixXd L;
  Eigen::VectorXd x;
  Eigen::VectorXd s;
  bool s_set = false;
  std::vector<Etdrk4Matrices> cache = std::vector<Etdrk4Matrices>(2);
  std::size_t next = 0;  // the slot a new step size takes (round robin)

  /// The cached matrices for a step within 1e-10 h of h, or null. Sample intervals
  /// (t0 + T) - t0 differ from T by a few ulps of t0: that is a relative error of 1e-10 in
  /// the step's increment, far below the method's truncation error.
  const Etdrk4Matrices* find(double h) const;
  /// The matrices for h: the cached ones, or new ones in the oldest slot (phi_functions:
  /// allocates).
  const Etdrk4Matrices& matrices_for(double h);
  /// After a new L: no matrices, no scheduling quantities.
  void clear();
};

/// The stages and remainders of etdrk4_step, sized once (no allocation per step).
struct Etdrk4Work {
  Eigen::VectorXd d, a, b, c, n2, n3, n4, stage, f, tmp;
  /// Also chooses the process's matrix-vector kernel (matvec.hpp) if not yet chosen, so that a
  /// bad SIMMODHELI_MATVEC is refused where an integrator is built, not inside a step.
  void resize(Eigen::Index n) {
    for (Eigen::VectorXd* v : {&d, &a, &b, &c, &n2, &n3, &n4, &stage, &f, &tmp}) v->resize(n);
    matvec_kernel();
  }
};

/// The term A x of a product sum (matvec.hpp): A n x n, x of length n.
inline MatvecTerm product(const Eigen::MatrixXd& a, const Eigen::VectorXd& x) {
  eigen_assert(a.rows() == x.size() && a.cols() == x.size());
  return {a.data(), x.data()};
}

/// y = c + sign * sum of the terms (c null: 0; c may be y, no term's vector may be y).
inline void product_sum(Eigen::VectorXd& y, const Eigen::VectorXd* c, double sign,
                        std::initializer_list<MatvecTerm> terms) {
  eigen_assert(!c || c->size() == y.size());
  matvec_sum(static_cast<std::size_t>(y.size()), terms.begin(), terms.size(), c ? c->data() : nullptr, sign, y.data());
}

/// out -= L (x - x_L): f(t, x) in out becomes N(t, x); tmp is work.
inline void etdrk4_subtract_linear(const Etdrk4Linear& lin, const Eigen::VectorXd& x, Eigen::VectorXd& out,
                                   Eigen::VectorXd& tmp) {
  tmp = x - lin.x;
  product_sum(out, &out, -1.0, {product(lin.L, tmp)});
}

/// out = N(t, x) = f(t, x) - L (x - x_L), with f(t, x, out) evaluating f into out; tmp is work.
template <class F>
void etdrk4_remainder(F&& f, double t, const Eigen::VectorXd& x, const Etdrk4Linear& lin, Eigen::VectorXd& out,
                      Eigen::VectorXd& tmp) {
  f(t, x, out);
  etdrk4_subtract_linear(lin, x, out, tmp);
}

/// out = N(t, x_L + dev) = f(t, x_L + dev) - L dev, the remainder at a stage given by its
/// deviation dev from x_L (the stage's state left in stage).
template <class F>
void etdrk4_stage_remainder(F&& f, double t, const Etdrk4Linear& lin, const Eigen::VectorXd& dev,
                            Eigen::VectorXd& stage, Eigen::VectorXd& out) {
  stage = lin.x + dev;
  f(t, stage, out);
  product_sum(out, &out, -1.0, {product(lin.L, dev)});
}

/// Cox & Matthews (2002), eq. (26)-(29), in the deviation d = x - x_L, given the first
/// remainder n1 = N(t, x) (the caller's: it may take L there first):
///   a = e^{hL/2} d + h/2 phi1(hL/2) N(x)          b = e^{hL/2} d + h/2 phi1(hL/2) N(a)
///   c = e^{hL/2} a + h/2 phi1(hL/2) (2 N(b) - N(x))
///   d' = e^{hL} d + h [b1 N(x) + b2 (N(a) + N(b)) + b4 N(c)].
/// The stages' deviations are a, b, c themselves (N(a) = f(x_L + a) - L a); e^{hL/2} d
/// serves a and b, and c and d' are each one pass over their matrices.
/// f as for etdrk4_remainder; if it throws, x_next is unspecified. x_next must not be x.
template <class F>
void etdrk4_step(F&& f, double t, double h, const Eigen::VectorXd& x, const Eigen::VectorXd& n1,
                 const Etdrk4Linear& lin, const Etdrk4Matrices& m, Eigen::VectorXd& x_next, Etdrk4Work& w) {
  w.d = x - lin.x;
  product_sum(w.f, nullptr, 1.0, {product(m.E2, w.d)});
  product_sum(w.a, &w.f, 1.0, {product(m.Q, n1)});
  etdrk4_stage_remainder(f, t + 0.5 * h, lin, w.a, w.stage, w.n2);
  product_sum(w.b, &w.f, 1.0, {product(m.Q, w.n2)});
  etdrk4_stage_remainder(f, t + 0.5 * h, lin, w.b, w.stage, w.n3);
  w.tmp = 2.0 * w.n3 - n1;
  product_sum(w.c, nullptr, 1.0, {product(m.E2, w.a), product(m.Q, w.tmp)});
  etdrk4_stage_remainder(f, t + h, lin, w.c, w.stage, w.n4);
  w.tmp = w.n2 + w.n3;
  product_sum(x_next, &lin.x, 1.0, {product(m.E, w.d), product(m.B1, n1), product(m.B2, w.tmp), product(m.B4, w.n4)});
}

}  // namespace simmodheli
