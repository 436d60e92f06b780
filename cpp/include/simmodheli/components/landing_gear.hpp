#pragma once
// Skid landing gear on flat terrain (docs/ground.md): four contact points, the ends of the
// two skids, each a spring-damper normal to the ground with regularised Coulomb friction.
//
// At a point r_i of the body (from the centre of mass), earth height z_i = z + (R r_i)_z
// (NED, down positive) and earth velocity v_i = R (v + w x r_i), the penetration into the
// terrain at z_g is d = z_i - z_g. The normal force (up) is
//   N = pos(k pos(d) + c d' s(d / d_b))
// with pos the C1 positive part (exactly zero for d <= 0: nothing acts above the ground;
// components/smooth.hpp), s the C1 smoothstep fading the damper in over the first
// d_b = 1 mm (no force jump at touchdown, as Hunt & Crossley's penetration-proportional
// damping, J. Appl. Mech. 42, 1975, avoids it) and the outer pos letting the skid leave the
// ground without being pulled back (the spring-damper's sticking artefact). Friction, in
// the ground plane, opposes the slip velocity v_t of the point:
//   F_t = -mu N v_t / sqrt(|v_t|^2 + v_eps^2)
// Coulomb's law regularised over the slip velocity v_eps (gear_slip_velocity), one of the
// smooth friction laws reviewed by Pennestri et al. (Nonlinear Dynamics 83, 2016): smooth
// for CVODE (its slope mu N / v_eps at rest is a stiff but linear damper that
// the BDF method handles with the exact Jacobian); the price is creep: under a tangential
// load F < mu N the point slides at v_eps F / sqrt(mu^2 N^2 - F^2) instead of sticking.
#include <Eigen/Core>
#include <array>
#include <cmath>

#include "simmodheli/autodiff.hpp"
#include "simmodheli/components/loads.hpp"
#include "simmodheli/components/rigid_body.hpp"
#include "simmodheli/components/smooth.hpp"
#include "simmodheli/model/parameters.hpp"

namespace simmodheli {

/// The penetration over which the spring rounds off and the damper fades in [m].
inline constexpr double kContactBand = 1e-3;

class LandingGear {
 public:
  static constexpr int kPoints = 4;

  explicit LandingGear(const HelicopterParameters& p)
      : k_(p.gear_stiffness), c_(p.gear_damping), mu_(p.gear_friction), v_eps_(p.gear_slip_velocity) {
    points_ = {Eigen::Vector3d(p.gear_x_front, -p.gear_y, p.gear_z), Eigen::Vector3d(p.gear_x_front, p.gear_y, p.gear_z),
               Eigen::Vector3d(p.gear_x_rear, -p.gear_y, p.gear_z), Eigen::Vector3d(p.gear_x_rear, p.gear_y, p.gear_z)};
  }
  /// The contact points from the centre of mass, body axes: front left, front right, rear
  /// left, rear right.
  const std::array<Eigen::Vector3d, kPoints>& points() const { return points_; }

  /// Contact loads at the centre of mass in body axes. Rm: body to earth rotation; pos: the
  /// NED position of the centre of mass; v, w: the inertial body velocity and rates;
  /// ground_z: the terrain's NED z (-altitude). max_penetration: the deepest point's
  /// penetration [m] (negative: the height of the lowest point above the ground).
  template <class S>
  Loads<S> evaluate(const Matrix3<S>& Rm, const Eigen::Matrix<S, 3, 1>& pos, const Eigen::Matrix<S, 3, 1>& v,
                    const Eigen::Matrix<S, 3, 1>& w, double ground_z, S* max_penetration = nullptr) const {
    using std::sqrt;
    Loads<S> out;
    double deepest = -HUGE_VAL;
    for (const Eigen::Vector3d& r : points_) {
      const Eigen::Matrix<S, 3, 1> re = Rm * r.cast<S>();
      const S d = pos.z() + re.z() - S(ground_z);
      if (value_of(d) > deepest) {
        deepest = value_of(d);
        if (max_penetration) *max_penetration = d;
      }
      if (!(value_of(d) > 0.0)) continue;  // above the ground: no force, no derivative
      const Eigen::Matrix<S, 3, 1> ve = Rm * point_velocity<S>(v, w, r);
      const S spring = S(k_) * smooth_positive<S>(d, kContactBand);
      const S damper = S(c_) * ve.z() * smoothstep<S>(d / S(kContactBand));
      const S N = smooth_positive<S>(spring + damper, 1e-3 * k_ * kContactBand);
      const S slip2 = ve.x() * ve.x() + ve.y() * ve.y() + S(v_eps_ * v_eps_);
      const S slip = sqrt(slip2);
      const S ft = S(-mu_) * N / slip;
      const Eigen::Matrix<S, 3, 1> fe(ft * ve.x(), ft * ve.y(), -N);
      out.add_force_at(Rm.transpose() * fe, r);
    }
    return out;
  }

 private:
  double k_, c_, mu_, v_eps_;
  std::array<Eigen::Vector3d, kPoints> points_;
};

}  // namespace simmodheli
