#pragma once
// The states and inputs of the SimulatorBatch tests' members (test_simulator_batch.cpp,
// test_simulator_batch_etdrk4.cpp).
#include <simmodheli/model/helicopter.hpp>

#include <Eigen/Core>
#include <cmath>

namespace simmodheli::test {

/// Level at 30 m with the body speed u forward, everything else zero.
inline Eigen::VectorXd start(const Helicopter& h, double u) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(h.n_states());
  x[rb::Z] = -30.0;
  x[rb::U] = u;
  return x;
}

/// Inputs that change at every sample, differently for each member.
inline Eigen::Vector4d input(int member, int k) {
  return Eigen::Vector4d(0.08 + 0.01 * std::sin(0.3 * k + member), 0.01 * std::cos(0.7 * k), -0.01 + 0.002 * member,
                         0.06 + 0.005 * std::sin(0.1 * k));
}

}  // namespace simmodheli::test
