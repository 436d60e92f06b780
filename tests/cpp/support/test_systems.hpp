#pragma once
// Small ODE systems shared by the integrator tests (CVODE, ARKODE, the fixed-step RK4):
// the failure paths every integrator must take the same way, a lightly damped oscillator
// and a stiff linear system.
#include <simmodheli/errors.hpp>
#include <simmodheli/numerics/integrator.hpp>

#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>
#include <memory>
#include <stdexcept>

namespace simmodheli::test {

/// x' = -x whose right-hand side throws RecoverableError (`message`) on its first
/// `failures_left` calls after t = 0.3, counting them down: a retried step must succeed.
inline std::shared_ptr<FunctionOdeSystem> flaky_decay(int& failures_left, const char* message = "try again") {
  return std::make_shared<FunctionOdeSystem>(
      1,
      [&failures_left, message](double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> d) {
        if (t > 0.3 && failures_left > 0) {
          --failures_left;
          throw RecoverableError(message);
        }
        d = -x;
      });
}

/// x' = -x, undefined (a NaN derivative) below x = 0.55 after t = 0.5: the solution
/// leaves the domain at t = ln(1 / 0.55) = 0.598, and every retry fails.
inline std::shared_ptr<FunctionOdeSystem> decay_undefined_below_055() {
  return std::make_shared<FunctionOdeSystem>(
      1, [](double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> d) {
        d[0] = t > 0.5 && x[0] < 0.55 ? std::nan("") : -x[0];
      });
}

/// x' = -x whose right-hand side throws std::runtime_error("rotor exploded") after t = 0.5:
/// a fatal failure, to be rethrown as the solver's SolverError with it nested.
inline std::shared_ptr<FunctionOdeSystem> decay_exploding_after_05() {
  return std::make_shared<FunctionOdeSystem>(
      1, [](double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> d) {
        if (t > 0.5) throw std::runtime_error("rotor exploded");
        d = -x;
      });
}

/// A lightly damped oscillator with the rotor's stiffness scale: x'' + 2 zeta w x' + w^2 x = 0.
inline Eigen::MatrixXd oscillator(double w, double zeta) {
  Eigen::MatrixXd A(2, 2);
  A << 0.0, 1.0, -w * w, -2.0 * zeta * w;
  return A;
}

/// x' = A x with eigenvalues -1 and -322 rad/s, in non-modal coordinates.
inline Eigen::Matrix2d stiff_matrix() {
  Eigen::Matrix2d V;
  V << 1.0, 0.3, -0.4, 1.0;
  Eigen::Matrix2d L = Eigen::Vector2d(-1.0, -322.0).asDiagonal();
  return V * L * V.inverse();
}

}  // namespace simmodheli::test
