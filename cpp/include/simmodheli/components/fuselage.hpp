#pragma once
// Fuselage: quadratic drag of three equivalent flat-plate areas S_x, S_y, S_z (drag
// coefficient included), in the main rotor downwash along the shaft (body z for an untilted
// shaft, shaft_tilt.hpp) (Padfield 2007, sec. 3.2.4; Gavrilets, Handbook of UAVs 2015,
// sec. 15.3): F_i = 1/2 rho S_i a_i |a_i|,
// a the air velocity relative to the fuselage's centre of pressure.
#include <Eigen/Core>

#include "simmodheli/components/loads.hpp"
#include "simmodheli/components/shaft_tilt.hpp"
#include "simmodheli/parameters/helicopter_parameters.hpp"

namespace simmodheli {

class Fuselage {
 public:
  explicit Fuselage(const HelicopterParameters& p)
      : area_(p.fus_area_x, p.fus_area_y, p.fus_area_z),
        pos_(p.fus_x, p.fus_y, p.fus_z),
        wash_axis_(shaft_axis(p.mr_shaft_tilt_lon, p.mr_shaft_tilt_lat)),
        tilted_(p.mr_shaft_tilt_lon != 0.0 || p.mr_shaft_tilt_lat != 0.0) {}

  template <class S>
  Loads<S> evaluate(const Eigen::Matrix<S, 3, 1>& v, const Eigen::Matrix<S, 3, 1>& w, const S& downwash,
                    const S& rho) const {
    using std::abs;
    Eigen::Matrix<S, 3, 1> a = -point_velocity<S>(v, w, pos_);
    if (tilted_)
      a += wash_axis_.cast<S>() * downwash;
    else
      a.z() += downwash;
    Eigen::Matrix<S, 3, 1> f;
    for (int i = 0; i < 3; ++i) f[i] = S(0.5 * area_[i]) * rho * a[i] * abs(a[i]);
    return Loads<S>::at_point(f, pos_);
  }

 private:
  Eigen::Vector3d area_, pos_, wash_axis_;
  bool tilted_;
};

}  // namespace simmodheli
