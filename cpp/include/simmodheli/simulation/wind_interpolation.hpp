#pragma once
// How a run's wind samples are seen between the samples: held, or interpolated by a
// continuous (linear) or smooth (cubic Hermite, C1; natural cubic spline, C2) function of
// time through them. The samples are those of the exact discretisation of the turbulence
// (components/dryden.hpp), so their statistics do not depend on the interpolation; a
// smooth interpolant band-limits the wind to the sample rate, as the spectrum of the
// samples is anyway (docs/integrators.md: why the spline is the closed loop's default).
#include <Eigen/Core>
#include <string>

namespace simmodheli {

/// How the model sees the wind between the samples of a run (ClosedLoopInputs::wind).
enum class WindInterpolation {
  /// Held over each sample (zero-order hold), wind (3, n_samples): a step in the air
  /// velocity at every sample, which excites the rotor and bar modes (and costs the
  /// integrator a transient per sample).
  Hold,
  /// Linear between samples, wind (3, n_samples + 1), the last at the end time: the wind is
  /// continuous in time, with a kink (a step in its rate) at every sample.
  Linear,
  /// Cubic Hermite (Catmull-Rom) through the samples, wind (3, n_samples + 1): slopes by
  /// central differences (one-sided at the ends); continuous with a continuous rate (C1).
  Hermite,
  /// Natural cubic spline through the samples, wind (3, n_samples + 1): continuous with
  /// continuous rate and acceleration (C2); of all twice-differentiable interpolants the
  /// one of least integrated squared acceleration (Holladay's theorem).
  Spline,
};

/// "hold", "linear", "hermite", "spline".
std::string to_string(WindInterpolation w);

/// The samples a run of n_samples samples needs: n_samples held, n_samples + 1 otherwise.
inline Eigen::Index wind_samples_needed(WindInterpolation w, Eigen::Index n_samples) {
  return w == WindInterpolation::Hold ? n_samples : n_samples + 1;
}

/// The interpolant's piece over each sample [k T, (k + 1) T] as its Taylor coefficients at
/// k T: (12, n_samples), rows 0-2 the wind, 3-5 its rate, 6-8 its acceleration, 9-11 its
/// jerk (NED; [m/s], [m/s^2], [m/s^3], [m/s^4]), for Simulator::set_wind. `samples` is
/// (3, wind_samples_needed(w, n_samples)). Throws std::invalid_argument for a bad shape or
/// sample time.
Eigen::MatrixXd wind_pieces(const Eigen::Ref<const Eigen::MatrixXd>& samples, double sample_time, WindInterpolation w);

}  // namespace simmodheli
