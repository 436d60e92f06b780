#pragma once
// The 6-DoF rigid body of eq. (1) of Cunha & Silvestre (2003):
//   v' = -w x v + (f + f_g(lambda)) / m
//   w' = -I^-1 (w x I w) + I^-1 n
//   p' = R(lambda) v,   lambda' = Q(lambda) w
// Body frame {CM}: x forward, y starboard, z down. Earth frame {U}: north-east-down.
// Z-Y-X Euler angles lambda = (phi, theta, psi). State order: u v w p q r phi theta psi x y z.
// The functions are templated on the scalar type so that Eigen's AutoDiffScalar gives
// exact Jacobians.
#include <Eigen/Core>
#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "simmodheli/autodiff.hpp"
#include "simmodheli/numerics/integrator.hpp"

namespace simmodheli {

/// Standard gravity [m/s^2].
inline constexpr double kStandardGravity = 9.80665;
/// |cos(theta)| below this is refused: Q(lambda) is singular at theta = +-90 deg.
/// 1e-3 corresponds to |theta| > 89.94 deg.
inline constexpr double kEulerSingularityCosine = 1e-3;

namespace rb {
/// Indices of the rigid-body states in the state vector.
enum Index : int { U = 0, V, W, P, Q, R, PHI, THETA, PSI, X, Y, Z, kSize };
inline const std::array<const char*, kSize>& state_names() {
  static const std::array<const char*, kSize> names = {"u",   "v",     "w",   "p", "q", "r",
                                                       "phi", "theta", "psi", "x", "y", "z"};
  return names;
}
}  // namespace rb

template <class Scalar>
using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
template <class Scalar>
using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;

/// The cosines and sines of the Euler angles lambda = (phi, theta, psi), taken once for
/// R(lambda) and Q(lambda).
template <class Scalar>
struct EulerTrig {
  Scalar cf, sf, ct, st, cp, sp;
  EulerTrig() = default;
  EulerTrig(const Scalar& phi, const Scalar& theta, const Scalar& psi) : EulerTrig(phi, theta) {
    using std::cos;
    using std::sin;
    cp = cos(psi);
    sp = sin(psi);
  }
  /// Without psi (Q(lambda) does not depend on it): cos psi = 1, sin psi = 0.
  EulerTrig(const Scalar& phi, const Scalar& theta) {
    using std::cos;
    using std::sin;
    cf = cos(phi), sf = sin(phi), ct = cos(theta), st = sin(theta), cp = Scalar(1), sp = Scalar(0);
  }
  /// R(lambda): rotates body-frame vectors into the earth frame (Z-Y-X: R = Rz(psi) Ry(theta) Rx(phi)).
  Matrix3<Scalar> rotation_body_to_earth() const {
    Matrix3<Scalar> Rm;
    Rm << ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp,  //
        ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp,    //
        -st, sf * ct, cf * ct;
    return Rm;
  }
  /// Q(lambda): body rates (p, q, r) -> Euler angle rates. Throws std::invalid_argument
  /// near theta = +-90 deg, where it is singular.
  Matrix3<Scalar> euler_rate_matrix() const {
    check_singularity();
    const Scalar tt = st / ct;
    Matrix3<Scalar> Qm;
    Qm << Scalar(1), sf * tt, cf * tt,  //
        Scalar(0), cf, -sf,             //
        Scalar(0), sf / ct, cf / ct;
    return Qm;
  }
  /// Q(lambda) w, the Euler angle rates of the body rates w, without forming Q (the rigid
  /// body's, every evaluation); the same std::invalid_argument near theta = +-90 deg.
  Vector3<Scalar> euler_rates(const Vector3<Scalar>& w) const {
    check_singularity();
    const Scalar tt = st / ct;
    return Vector3<Scalar>(w[0] + sf * tt * w[1] + cf * tt * w[2], cf * w[1] - sf * w[2],
                           sf / ct * w[1] + cf / ct * w[2]);
  }

 private:
  void check_singularity() const {
    const double ct_value = value_of(ct);
    if (!(std::abs(ct_value) >= kEulerSingularityCosine)) {
      std::ostringstream os;
      os << "Euler angle singularity: theta = " << std::acos(std::min(1.0, std::abs(ct_value))) * 180.0 / M_PI
         << " deg in magnitude (|cos theta| = " << std::abs(ct_value) << " < " << kEulerSingularityCosine
         << "); Z-Y-X Euler angles cannot represent this attitude";
      throw std::invalid_argument(os.str());
    }
  }
};

/// R(lambda) (EulerTrig::rotation_body_to_earth).
template <class Scalar>
Matrix3<Scalar> rotation_body_to_earth(const Scalar& phi, const Scalar& theta, const Scalar& psi) {
  return EulerTrig<Scalar>(phi, theta, psi).rotation_body_to_earth();
}

/// Q(lambda) (EulerTrig::euler_rate_matrix); std::invalid_argument near theta = +-90 deg.
template <class Scalar>
Matrix3<Scalar> euler_rate_matrix(const Scalar& phi, const Scalar& theta) {
  return EulerTrig<Scalar>(phi, theta).euler_rate_matrix();
}

/// Mass properties of the rigid body: mass, full inertia tensor about the centre of mass
/// in body axes (Ixz product included), gravity. The model is stateless; build it once.
class RigidBody {
 public:
  /// Throws std::invalid_argument for a non-positive or non-finite mass, a non-symmetric
  /// or non-positive-definite inertia tensor, or a bad gravity.
  RigidBody(double mass, const Eigen::Matrix3d& inertia, double gravity = kStandardGravity);
  /// Convenience: principal moments and the x-z product (I = [[Ixx,0,-Ixz],[0,Iyy,0],[-Ixz,0,Izz]]).
  static RigidBody from_moments(double mass, double Ixx, double Iyy, double Izz, double Ixz = 0.0,
                                double gravity = kStandardGravity);

  double mass() const { return mass_; }
  double gravity() const { return gravity_; }
  const Eigen::Matrix3d& inertia() const { return inertia_; }
  const Eigen::Matrix3d& inertia_inverse() const { return inertia_inv_; }

  /// Eq. (1). x: the 12 rigid-body states; force, moment: the sum of eq. (2) at the
  /// centre of mass in body axes, gravity excluded (added here as f_g). Writes 12 derivatives.
  /// trig: the Euler angles' cosines and sines if the caller has them (null: taken here).
  template <class Scalar, class DerivedX, class DerivedOut>
  void derivatives(const Eigen::MatrixBase<DerivedX>& x, const Vector3<Scalar>& force, const Vector3<Scalar>& moment,
                   Eigen::MatrixBase<DerivedOut>& xdot, const EulerTrig<Scalar>* trig = nullptr) const;

  /// Kinetic energy 1/2 m |v|^2 + 1/2 w.I w.
  double kinetic_energy(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// Angular momentum about the centre of mass, expressed in the earth frame.
  Eigen::Vector3d angular_momentum_earth(const Eigen::Ref<const Eigen::VectorXd>& x) const;

 private:
  double mass_;
  double gravity_;
  Eigen::Matrix3d inertia_;
  Eigen::Matrix3d inertia_inv_;
};

template <class Scalar, class DerivedX, class DerivedOut>
void RigidBody::derivatives(const Eigen::MatrixBase<DerivedX>& x, const Vector3<Scalar>& force,
                            const Vector3<Scalar>& moment, Eigen::MatrixBase<DerivedOut>& xdot,
                            const EulerTrig<Scalar>* trig) const {
  const Vector3<Scalar> v(x[rb::U], x[rb::V], x[rb::W]);
  const Vector3<Scalar> w(x[rb::P], x[rb::Q], x[rb::R]);
  const Scalar& phi = x[rb::PHI];
  const Scalar& theta = x[rb::THETA];
  const Scalar& psi = x[rb::PSI];

  const EulerTrig<Scalar> own = trig ? *trig : EulerTrig<Scalar>(phi, theta, psi);
  const Vector3<Scalar> lambdadot = own.euler_rates(w);
  const Matrix3<Scalar> Rm = own.rotation_body_to_earth();
  // f_g = R^T (0, 0, m g): the third row of R, since R^T e3 = (R row 3)^T.
  const Vector3<Scalar> fg = Rm.row(2).transpose() * Scalar(mass_ * gravity_);

  const Matrix3<Scalar> I = inertia_.template cast<Scalar>();
  const Matrix3<Scalar> Iinv = inertia_inv_.template cast<Scalar>();
  const Vector3<Scalar> vdot = -w.cross(v) + (force + fg) / Scalar(mass_);
  const Vector3<Scalar> wdot = Iinv * (moment - w.cross(I * w));
  const Vector3<Scalar> pdot = Rm * v;
  xdot.template segment<3>(rb::U) = vdot;
  xdot.template segment<3>(rb::P) = wdot;
  xdot.template segment<3>(rb::PHI) = lambdadot;
  xdot.template segment<3>(rb::X) = pdot;
}

/// The rigid body under constant body-axes force and moment (gravity added by eq. 1),
/// as an ODE with the exact Jacobian (automatic differentiation). Used for checks and
/// demonstrations of the integrator on the rigid body alone.
class RigidBodyOde final : public OdeSystem {
 public:
  RigidBodyOde(RigidBody body, const Eigen::Vector3d& force, const Eigen::Vector3d& moment)
      : body_(std::move(body)), force_(force), moment_(moment) {}
  int size() const override { return rb::kSize; }
  void rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> xdot) override;
  bool has_jacobian() const override { return true; }
  void jacobian(double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> jac) override;
  const RigidBody& body() const { return body_; }

 private:
  RigidBody body_;
  Eigen::Vector3d force_, moment_;
};

}  // namespace simmodheli
