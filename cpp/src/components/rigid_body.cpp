#include "simmodheli/components/rigid_body.hpp"

#include <Eigen/Eigenvalues>

namespace simmodheli {

namespace {
[[noreturn]] void bad(const char* name, double value, const char* rule) {
  std::ostringstream os;
  os.precision(10);
  os << "RigidBody: " << name << " = " << value << " is invalid: " << rule;
  throw std::invalid_argument(os.str());
}
}  // namespace

RigidBody::RigidBody(double mass, const Eigen::Matrix3d& inertia, double gravity)
    : mass_(mass), gravity_(gravity), inertia_(inertia) {
  if (!std::isfinite(mass) || !(mass > 0.0)) bad("mass", mass, "must be positive and finite");
  if (!std::isfinite(gravity) || gravity < 0.0) bad("gravity", gravity, "must be finite and >= 0");
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      if (!std::isfinite(inertia(i, j))) {
        std::ostringstream os;
        os << "inertia(" << i << "," << j << ")";
        bad(os.str().c_str(), inertia(i, j), "must be finite");
      }
      if (std::abs(inertia(i, j) - inertia(j, i)) > 1e-12 * inertia.cwiseAbs().maxCoeff()) {
        std::ostringstream os;
        os << "inertia(" << i << "," << j << ")";
        bad(os.str().c_str(), inertia(i, j), "the inertia tensor must be symmetric");
      }
    }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(inertia);
  const Eigen::Vector3d ev = es.eigenvalues();
  if (!(ev.minCoeff() > 0.0))
    bad("smallest eigenvalue of the inertia tensor", ev.minCoeff(), "must be positive (positive definite tensor)");
  // Principal moments of a real body satisfy the triangle inequality.
  if (ev[0] + ev[1] < ev[2] * (1.0 - 1e-12))
    bad("largest principal moment of inertia", ev[2],
        "violates the triangle inequality I1 + I2 >= I3 of a physical body");
  inertia_inv_ = inertia.inverse();
}

RigidBody RigidBody::from_moments(double mass, double Ixx, double Iyy, double Izz, double Ixz, double gravity) {
  Eigen::Matrix3d I;
  I << Ixx, 0.0, -Ixz, 0.0, Iyy, 0.0, -Ixz, 0.0, Izz;
  return RigidBody(mass, I, gravity);
}

double RigidBody::kinetic_energy(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  const Eigen::Vector3d v = x.segment<3>(rb::U), w = x.segment<3>(rb::P);
  return 0.5 * mass_ * v.squaredNorm() + 0.5 * w.dot(inertia_ * w);
}

Eigen::Vector3d RigidBody::angular_momentum_earth(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  const Eigen::Vector3d w = x.segment<3>(rb::P);
  return rotation_body_to_earth<double>(x[rb::PHI], x[rb::THETA], x[rb::PSI]) * (inertia_ * w);
}

void RigidBodyOde::rhs(double, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> xdot) {
  body_.derivatives<double>(x, force_, moment_, xdot);
}

void RigidBodyOde::jacobian(double, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> jac) {
  using AD = AutoDiff<rb::kSize>;
  const Eigen::Matrix<AD, rb::kSize, 1> xa = seed_autodiff<rb::kSize>(x);
  Eigen::Matrix<AD, rb::kSize, 1> da;
  body_.derivatives<AD>(xa, force_.cast<AD>(), moment_.cast<AD>(), da);
  for (int i = 0; i < rb::kSize; ++i) jac.row(i) = da[i].derivatives().transpose();
}

}  // namespace simmodheli
