#pragma once
// Shaft tilt: the orientation of the main rotor's hub (shaft) axes and of the tail rotor's
// axis in body axes. A tilt is a fixed rotation: the rotors compute everything in their own
// axes, as for an untilted shaft, and their loads are rotated back (Padfield, Helicopter
// Flight Dynamics, 2nd ed. 2007, sec. 3.2: the hub axes of a tilted shaft).
//
// Main rotor: forward tilt (mr_shaft_tilt_lon > 0: the top of the shaft leans forward, the
// thrust of an untilted disc points forward of body -z) and lateral tilt (mr_shaft_tilt_lat
// > 0: the top leans to starboard). Hub to body R = Ry(-lon) Rx(lat): the hub z axis (down
// the shaft) is R (0, 0, 1) = (-sin lon cos lat, -sin lat, cos lon cos lat); the hub x axis,
// the azimuth reference (psi = 0 over the tail), stays in the body's plane of symmetry.
// Both are physical angles, the same for either sense of rotation: a clockwise rotor is the
// mirror image of an anticlockwise one in its own hub axes (main_rotor.hpp).
//
// Tail rotor: cant about the body x axis (tr_cant > 0 tilts the thrust upwards, as on the
// UH-60's tail rotor), the thrust axis (0, s cos c, -sin c) for the thrust side s = +1
// (starboard, anticlockwise main rotor) or -1.
#include <Eigen/Core>
#include <cmath>

namespace simmodheli {

/// Hub (shaft) axes to body axes, R = Ry(-tilt_lon) Rx(tilt_lat).
inline Eigen::Matrix3d hub_to_body(double tilt_lon, double tilt_lat) {
  const double cl = std::cos(tilt_lon), sl = std::sin(tilt_lon), ca = std::cos(tilt_lat), sa = std::sin(tilt_lat);
  Eigen::Matrix3d ry, rx;
  ry << cl, 0.0, -sl, 0.0, 1.0, 0.0, sl, 0.0, cl;  // Ry(-lon)
  rx << 1.0, 0.0, 0.0, 0.0, ca, -sa, 0.0, sa, ca;  // Rx(lat)
  return ry * rx;
}

/// The main rotor shaft's downward axis (hub z) in body axes: the direction of its thrust's
/// reaction and of its downwash.
inline Eigen::Vector3d shaft_axis(double tilt_lon, double tilt_lat) { return hub_to_body(tilt_lon, tilt_lat).col(2); }

/// The tail rotor's thrust axis in body axes for the thrust side s = +-1 and the cant angle.
inline Eigen::Vector3d tail_rotor_axis(double side, double cant) {
  return Eigen::Vector3d(0.0, side * std::cos(cant), -std::sin(cant));
}

}  // namespace simmodheli
