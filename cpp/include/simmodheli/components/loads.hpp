#pragma once
// Force and moment of one component, at the centre of mass, in body axes.
#include <Eigen/Core>

namespace simmodheli {

template <class S>
struct Loads {
  Eigen::Matrix<S, 3, 1> force = Eigen::Matrix<S, 3, 1>::Zero();   ///< [N]
  Eigen::Matrix<S, 3, 1> moment = Eigen::Matrix<S, 3, 1>::Zero();  ///< [N m]
  /// A force applied at point r (from the centre of mass) adds r x F to the moment.
  void add_force_at(const Eigen::Matrix<S, 3, 1>& f, const Eigen::Vector3d& r) {
    force += f;
    moment += r.cast<S>().cross(f);
  }
  /// The loads of the force f alone, applied at r: f and r x f.
  static Loads at_point(const Eigen::Matrix<S, 3, 1>& f, const Eigen::Vector3d& r) {
    Loads out;
    out.force = f;
    out.moment = r.cast<S>().cross(f);
    return out;
  }
};

/// Velocity of the air relative to a point r of the body, in body axes, given the body
/// velocity v and rate w relative to the air (v = body velocity minus wind).
template <class S>
Eigen::Matrix<S, 3, 1> point_velocity(const Eigen::Matrix<S, 3, 1>& v, const Eigen::Matrix<S, 3, 1>& w,
                                      const Eigen::Vector3d& r) {
  return v + w.cross(r.cast<S>());
}

}  // namespace simmodheli
