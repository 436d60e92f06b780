#pragma once
// The exact (AD) Jacobian of a Helicopter against central differences of its checked
// derivatives, column by column: EXPECT_NEAR(ad, fd, tolerance (1 + |fd|)) with the entry
// named. Shared by the option tests (drivetrain, ground, servos).
#include <gtest/gtest.h>

#include <simmodheli/model/helicopter.hpp>

#include <cmath>
#include <string>

namespace simmodheli::testing {

/// The difference step of state or input `name`: 1e-6, the rotor speed 1e-4 (its scale is
/// ~100 rad/s).
inline double difference_step(const std::string& name) { return name == "omega" ? 1e-4 : 1e-6; }

inline void expect_jacobian_matches_central_differences(const Helicopter& h, const Eigen::VectorXd& x,
                                                        const Eigen::VectorXd& u, double tolerance) {
  const int n = h.n_states(), m = h.n_inputs();
  Eigen::MatrixXd A(n, n), B(n, m);
  h.jacobian(x, u, A, B);
  for (int j = 0; j < n + m; ++j) {
    const std::string& wrt = j < n ? h.state_names()[j] : h.input_names()[j - n];
    const double step = difference_step(wrt);
    Eigen::VectorXd xp = x, xm = x, up = u, um = u, fp(n), fm(n);
    if (j < n) {
      xp[j] += step;
      xm[j] -= step;
    } else {
      up[j - n] += step;
      um[j - n] -= step;
    }
    h.derivatives(xp, up, fp);
    h.derivatives(xm, um, fm);
    const Eigen::VectorXd fd = (fp - fm) / (2 * step);
    const Eigen::VectorXd ad = j < n ? Eigen::VectorXd(A.col(j)) : Eigen::VectorXd(B.col(j - n));
    for (int i = 0; i < n; ++i)
      EXPECT_NEAR(ad[i], fd[i], tolerance * (1.0 + std::abs(fd[i]))) << "d " << h.state_names()[i] << " / d " << wrt;
  }
}

}  // namespace simmodheli::testing
