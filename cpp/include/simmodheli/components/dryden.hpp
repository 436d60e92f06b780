#pragma once
// Dryden turbulence (MIL-F-8785C; MIL-HDBK-1797's low-altitude model): each component of
// the gust velocity is unit white noise through a forming filter,
//
//   H_u(s) = 1 / (1 + tau_u s),   H_v(s) = (1 + sqrt(3) tau_v s) / (1 + tau_v s)^2   (w alike),
//
// tau = L / V (Taylor's frozen field: the airframe flies through it at the airspeed V),
// scaled so that each component's standard deviation is sigma. The filters are discretised
// exactly at the sample time T (the state transition exp(A T), the noise covariance by Van
// Loan's method), so that the samples have the Dryden statistics at any rate, and started
// from their stationary distribution. The turbulence is along the body-level axes of the
// mean flight (u along the track), given in earth axes (NED) plus a steady mean wind.
//
// Between the samples: the forming filters have relative degree 1, so the gusts are
// continuous but not differentiable (like an Ornstein-Uhlenbeck process); the straight line
// between two exact samples is, to within O(T / tau), the process's expectation given them.
//
// Reproducible: the standard normals come from NormalRandom (a seed gives the same stream
// on every platform), or from the caller (filter(), e.g. numpy's generator in Python).
#include <Eigen/Core>
#include <array>
#include <cstdint>

namespace simmodheli {

/// A reproducible stream of standard normal numbers: xoshiro256** (Blackman and Vigna,
/// 2018) seeded through splitmix64, normals by Marsaglia's polar method. The same seed
/// gives the same numbers on every platform with IEEE doubles. Small and copyable; one per
/// run (a batch gives each case its own seed).
class NormalRandom {
 public:
  explicit NormalRandom(std::uint64_t seed = 0);
  /// The next standard normal number.
  double operator()();
  /// The next uniform number in [0, 1) (53 random bits).
  double uniform();
  /// The next 64 random bits.
  std::uint64_t next_u64();

 private:
  std::array<std::uint64_t, 4> s_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

/// The turbulence's intensities and scales; see DrydenTurbulence.
struct DrydenParameters {
  double airspeed = 1.0;                                   ///< [m/s] > 0: the frozen field needs motion through the air
  Eigen::Vector3d sigma = Eigen::Vector3d(1.0, 1.0, 0.7);  ///< standard deviations (u, v, w) [m/s] >= 0
  Eigen::Vector3d length = Eigen::Vector3d(200.0, 200.0, 50.0);  ///< scale lengths (u, v, w) [m] > 0
  Eigen::Vector3d mean_ned = Eigen::Vector3d::Zero();            ///< steady wind (north, east, down) [m/s]
  double track = 0.0;  ///< direction of the mean flight from north [rad]: u along it, v to its right

  /// MIL-HDBK-1797's low-altitude scales and intensities at `altitude` [m] (3 m to 1000 ft)
  /// for the wind `wind_20ft` [m/s] at 20 ft (light turbulence: 15 knots): L_w = h,
  /// L_u = L_v = h / (0.177 + 0.000823 h)^1.2, sigma_w = 0.1 W20,
  /// sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4 (h in ft in the formulas).
  static DrydenParameters low_altitude(double airspeed, double altitude = 10.0, double wind_20ft = 5.0,
                                       double track = 0.0, const Eigen::Vector3d& mean_ned = Eigen::Vector3d::Zero());
  /// Throws std::invalid_argument naming the offending field and value.
  void validate() const;
};

/// Dryden turbulence sampled at a fixed rate. Stateless apart from its discretisation:
/// every call to sample() or filter() is an independent realisation.
class DrydenTurbulence {
 public:
  /// Filter states: 1 (u) + 2 (v) + 2 (w); the standard normals needed per sample.
  static constexpr int kStates = 5;

  DrydenTurbulence(const DrydenParameters& params, double sample_time);

  /// The wind (NED) [m/s] at t_k = k T, k = 0..n-1, shape (3, n): the mean plus the
  /// turbulence, from its stationary distribution. Draws 5 n normals from rng.
  Eigen::MatrixXd sample(Eigen::Index n, NormalRandom& rng) const;
  Eigen::MatrixXd sample(Eigen::Index n, std::uint64_t seed) const;

  /// The same from given standard normals: `initial` (5) draws the stationary initial
  /// state, column k of `innovations` (5, n - 1) the step from sample k to k + 1. Rows:
  /// u, then v's two states, then w's. Returns (3, n).
  Eigen::MatrixXd filter(const Eigen::Ref<const Eigen::VectorXd>& initial,
                         const Eigen::Ref<const Eigen::MatrixXd>& innovations) const;

  const DrydenParameters& parameters() const { return p_; }
  double sample_time() const { return T_; }
  /// The exact discretisation of one axis (0 u, 1 v, 2 w): x_{k+1} = F x_k + L n_k with n_k
  /// standard normal, gust = sigma C x; x_0 = P0 n (P0 the Cholesky factor of the
  /// stationary covariance). 1x1 blocks for u, 2x2 for v and w.
  struct Axis {
    int order = 1;
    Eigen::Matrix2d F = Eigen::Matrix2d::Zero(), L = Eigen::Matrix2d::Zero(), P0 = Eigen::Matrix2d::Zero();
    Eigen::RowVector2d C = Eigen::RowVector2d::Zero();
  };
  const Axis& axis(int i) const { return axes_[static_cast<std::size_t>(i)]; }

 private:
  DrydenParameters p_;
  double T_;
  std::array<Axis, 3> axes_;
};

}  // namespace simmodheli
