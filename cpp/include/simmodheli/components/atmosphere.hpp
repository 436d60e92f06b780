#pragma once
// International Standard Atmosphere, troposphere (ISO 2533): density from altitude.
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "simmodheli/autodiff.hpp"

namespace simmodheli {

struct Atmosphere {
  double sea_level_density = 1.225;                       ///< rho_0 [kg/m^3]
  double sea_level_temperature = 288.15;                  ///< T_0 [K]
  static constexpr double kLapseRate = 0.0065;            ///< [K/m]
  static constexpr double kGasConstant = 287.05287;       ///< dry air [J/(kg K)]
  static constexpr double kTropopause = 11000.0;          ///< [m]
  static constexpr double kStandardGravityISA = 9.80665;  ///< g0 of ISO 2533 [m/s^2]

  /// Density at geometric altitude h [m] (h = -z in the NED earth frame), 0 <= h... the
  /// troposphere model is valid from -1000 m to 11 km; outside, std::invalid_argument.
  template <class S>
  S density(const S& altitude) const {
    const double h = value_of(altitude);
    if (!(h >= -1000.0 && h <= kTropopause)) {
      std::ostringstream os;
      os << "Atmosphere: altitude = " << h << " m is outside the ISA troposphere model (-1000 m to 11000 m)";
      throw std::invalid_argument(os.str());
    }
    using std::pow;
    const S ratio = S(1.0) - S(kLapseRate / sea_level_temperature) * altitude;
    // rho = rho0 (T/T0)^(g0/(R L) - 1): ISA defines its layers with standard gravity g0,
    // whatever gravity the simulation uses.
    const double exponent = kStandardGravityISA / (kGasConstant * kLapseRate) - 1.0;
    return S(sea_level_density) * pow(ratio, exponent);
  }
};

}  // namespace simmodheli
