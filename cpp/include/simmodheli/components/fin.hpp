#pragma once
// Vertical fin: a lifting surface normal to body y, with stall (lifting_surface.hpp); a
// fraction epsilon of its area sits in the tail rotor wash (Gavrilets 2015, eq. 15.27).
#include <Eigen/Core>

#include "simmodheli/components/lifting_surface.hpp"
#include "simmodheli/components/loads.hpp"
#include "simmodheli/parameters/helicopter_parameters.hpp"

namespace simmodheli {

class Fin {
 public:
  explicit Fin(const HelicopterParameters& p) : p_(p), pos_(p.fin_x, p.fin_y, p.fin_z) {}

  /// tr_wash: tail rotor induced velocity [m/s]; tr_axis: its thrust axis (the wash flows
  /// the other way).
  template <class S>
  Loads<S> evaluate(const Eigen::Matrix<S, 3, 1>& v, const Eigen::Matrix<S, 3, 1>& w, const S& tr_wash,
                    const Eigen::Vector3d& tr_axis, const S& rho) const {
    const Eigen::Matrix<S, 3, 1> a = -point_velocity<S>(v, w, pos_);
    const Eigen::Matrix<S, 3, 1> aw = a - tr_axis.cast<S>() * tr_wash;
    const double eps = p_.fin_tr_wash_fraction;
    auto side = [&](const Eigen::Matrix<S, 3, 1>& air, double area) -> S {
      return rho * surface_normal_force<S>(air.y(), air.x(), 0.5 * area, p_.fin_incidence, p_.fin_lift_slope,
                                           p_.fin_stall_angle);
    };
    const S fy = side(a, (1.0 - eps) * p_.fin_area) + side(aw, eps * p_.fin_area);
    return Loads<S>::at_point(Eigen::Matrix<S, 3, 1>(S(0.0), fy, S(0.0)), pos_);
  }

 private:
  HelicopterParameters p_;
  Eigen::Vector3d pos_;
};

}  // namespace simmodheli
