#pragma once
// Horizontal tailplane: a lifting surface normal to body z, with stall
// (lifting_surface.hpp), in a fraction of the main rotor downwash (along the shaft).
#include <Eigen/Core>

#include "simmodheli/components/lifting_surface.hpp"
#include "simmodheli/components/loads.hpp"
#include "simmodheli/components/shaft_tilt.hpp"
#include "simmodheli/parameters/helicopter_parameters.hpp"

namespace simmodheli {

class Tailplane {
 public:
  explicit Tailplane(const HelicopterParameters& p)
      : p_(p),
        pos_(p.tp_x, p.tp_y, p.tp_z),
        wash_axis_(shaft_axis(p.mr_shaft_tilt_lon, p.mr_shaft_tilt_lat)),
        tilted_(p.mr_shaft_tilt_lon != 0.0 || p.mr_shaft_tilt_lat != 0.0) {}

  template <class S>
  Loads<S> evaluate(const Eigen::Matrix<S, 3, 1>& v, const Eigen::Matrix<S, 3, 1>& w, const S& downwash,
                    const S& rho) const {
    Eigen::Matrix<S, 3, 1> a = -point_velocity<S>(v, w, pos_);
    if (tilted_)
      a += wash_axis_.cast<S>() * (S(p_.tp_wash_fraction) * downwash);
    else
      a.z() += S(p_.tp_wash_fraction) * downwash;
    // Air moving down relative to the surface pushes it down (+z); a nose-up incidence
    // turns a horizontal flow into lift (-z).
    const S fz = rho * surface_normal_force<S>(a.z(), a.x(), 0.5 * p_.tp_area, -p_.tp_incidence, p_.tp_lift_slope,
                                               p_.tp_stall_angle);
    return Loads<S>::at_point(Eigen::Matrix<S, 3, 1>(S(0.0), S(0.0), fz), pos_);
  }

 private:
  HelicopterParameters p_;
  Eigen::Vector3d pos_, wash_axis_;
  bool tilted_;
};

}  // namespace simmodheli
