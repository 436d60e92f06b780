#pragma once
// Exact Jacobians against central differences, for every C++ test that checks one.
// central_differences(f, z, rows, steps): column j is (f(z + h_j e_j) - f(z - h_j e_j)) / 2 h_j.
// expect_jacobian_matches_central_differences(h, x, u, tolerance): the exact (AD) Jacobian
// of a Helicopter, A = df/dx and B = df/du at (x, u), against central differences of its
// checked derivatives: EXPECT_NEAR(ad, fd, tolerance (1 + |fd|)) with the entry named
// "d <state> / d <state or input>". Shared by the model tests (options, drivetrain,
// ground, servos) and the rigid body's.
#include <gtest/gtest.h>

#include <simmodheli/model/helicopter.hpp>

#include <cmath>
#include <string>
#include <vector>

namespace simmodheli::testing {

/// The difference step of state or input `name`: 1e-6, the rotor speed 1e-4 (its scale is
/// ~100 rad/s).
inline double difference_step(const std::string& name) { return name == "omega" ? 1e-4 : 1e-6; }

/// f(z, out) writes the `rows` values of the function at z.
template <class F>
Eigen::MatrixXd central_differences(F&& f, const Eigen::VectorXd& z, int rows, const Eigen::VectorXd& steps) {
  Eigen::MatrixXd J(rows, z.size());
  Eigen::VectorXd fp(rows), fm(rows);
  for (Eigen::Index j = 0; j < z.size(); ++j) {
    Eigen::VectorXd zp = z, zm = z;
    zp[j] += steps[j];
    zm[j] -= steps[j];
    f(zp, fp);
    f(zm, fm);
    J.col(j) = (fp - fm) / (2 * steps[j]);
  }
  return J;
}

inline void expect_jacobian_matches_central_differences(const Helicopter& h, const Eigen::VectorXd& x,
                                                        const Eigen::VectorXd& u, double tolerance) {
  const int n = h.n_states(), m = h.n_inputs();
  ASSERT_EQ(x.size(), n);
  ASSERT_EQ(u.size(), m);
  Eigen::MatrixXd A(n, n), B(n, m);
  h.jacobian(x, u, A, B);
  std::vector<std::string> wrt = h.state_names();
  wrt.insert(wrt.end(), h.input_names().begin(), h.input_names().end());
  Eigen::VectorXd z(n + m), steps(n + m);
  z << x, u;
  for (int j = 0; j < n + m; ++j) steps[j] = difference_step(wrt[j]);
  const Eigen::MatrixXd fd = central_differences(
      [&](const Eigen::VectorXd& zz, Eigen::VectorXd& f) { h.derivatives(zz.head(n), zz.tail(m), f); }, z, n, steps);
  for (int j = 0; j < n + m; ++j) {
    for (int i = 0; i < n; ++i) {
      const double ad = j < n ? A(i, j) : B(i, j - n);
      EXPECT_NEAR(ad, fd(i, j), tolerance * (1.0 + std::abs(fd(i, j))))
          << "d " << h.state_names()[i] << " / d " << wrt[j];
    }
  }
}

}  // namespace simmodheli::testing
