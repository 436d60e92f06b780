#include "simmodheli/components/dryden.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "simmodheli/errors.hpp"
#include "simmodheli/numerics/phi_functions.hpp"

namespace simmodheli {

namespace {

std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

inline std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

constexpr double kFt = 0.3048;

[[noreturn]] void bad(const char* what, double v, const char* rule) {
  std::ostringstream os;
  os << "DrydenParameters." << what << " = " << v << " is invalid: " << rule;
  throw std::invalid_argument(os.str());
}

/// The stationary covariance: P with A P + P A^T + Qc = 0 (2x2 at most), by the Kronecker form.
Eigen::MatrixXd stationary_covariance(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Qc) {
  const Eigen::Index n = A.rows();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd K(n * n, n * n);  // vec(A P + P A^T) = (I (x) A + A (x) I) vec(P)
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) K.block(i * n, j * n, n, n) = I(i, j) * A + A(i, j) * I;
  const Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(Qc.data(), n * n);
  const Eigen::VectorXd p = K.partialPivLu().solve(-q);
  Eigen::MatrixXd P = Eigen::Map<const Eigen::MatrixXd>(p.data(), n, n);
  return 0.5 * (P + P.transpose());
}

/// L with L L^T = S for a symmetric positive semi-definite S of order 1 or 2 (Cholesky, or
/// the symmetric square root when rounding makes S barely indefinite: for 2 x 2, with the
/// determinant d clamped at 0, sqrt(S) = (S + sqrt(d) I) / sqrt(trace S + 2 sqrt(d)),
/// exact for a positive semi-definite S by Cayley-Hamilton).
Eigen::MatrixXd sqrt_psd(const Eigen::MatrixXd& S) {
  eigen_assert(S.rows() == S.cols() && S.rows() <= 2);
  Eigen::LLT<Eigen::MatrixXd> llt(S);
  if (llt.info() == Eigen::Success) return llt.matrixL();
  if (S.rows() == 1) return Eigen::MatrixXd::Constant(1, 1, std::sqrt(std::max(S(0, 0), 0.0)));
  const double rd = std::sqrt(std::max(S.determinant(), 0.0)), t = S.trace() + 2.0 * rd;
  if (!(t > 0.0)) return Eigen::MatrixXd::Zero(S.rows(), S.cols());
  return (S + rd * Eigen::MatrixXd::Identity(S.rows(), S.cols())) / std::sqrt(t);
}

/// The forming filter of one axis in controllable form, for unit-intensity white noise.
DrydenTurbulence::Axis discretise(double L, double V, int order, double T) {
  const double tau = L / V;
  Eigen::MatrixXd A(order, order), B(order, 1), C(1, order);
  if (order == 1) {  // 1 / (1 + tau s)
    A << -1.0 / tau;
    B << 1.0 / tau;
    C << 1.0;
  } else {  // (1 + sqrt(3) tau s) / (1 + tau s)^2
    A << 0.0, 1.0, -1.0 / (tau * tau), -2.0 / tau;
    B << 0.0, 1.0 / (tau * tau);
    C << 1.0, std::sqrt(3.0) * tau;
  }
  const Eigen::MatrixXd Qc = B * B.transpose();
  // Van Loan: exp([[-A, Qc], [0, A^T]] T) = [[., F^-1 Qd], [0, F^T]].
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(2 * order, 2 * order);
  M.topLeftCorner(order, order) = -A * T;
  M.topRightCorner(order, order) = Qc * T;
  M.bottomRightCorner(order, order) = A.transpose() * T;
  const Eigen::MatrixXd E = phi_functions(M).phi0;  // numerics/phi_functions.hpp: exp(M)
  const Eigen::MatrixXd F = E.bottomRightCorner(order, order).transpose();
  Eigen::MatrixXd Qd = F * E.topRightCorner(order, order);
  Qd = 0.5 * (Qd + Qd.transpose());
  const Eigen::MatrixXd P = stationary_covariance(A, Qc);
  const double var = (C * P * C.transpose())(0, 0);
  DrydenTurbulence::Axis ax;
  ax.order = order;
  ax.F.topLeftCorner(order, order) = F;
  ax.L.topLeftCorner(order, order) = sqrt_psd(Qd);
  ax.P0.topLeftCorner(order, order) = sqrt_psd(P);
  ax.C.head(order) = C / std::sqrt(var);  // unit stationary output variance
  return ax;
}

}  // namespace

NormalRandom::NormalRandom(std::uint64_t seed) {
  for (auto& w : s_) w = splitmix64(seed);
}

std::uint64_t NormalRandom::next_u64() {
  const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

double NormalRandom::uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }

double NormalRandom::operator()() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u, v, s;
  do {  // Marsaglia's polar method: a point uniform in the unit disc
    u = 2.0 * uniform() - 1.0;
    v = 2.0 * uniform() - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  const double m = std::sqrt(-2.0 * std::log(s) / s);
  spare_ = v * m;
  has_spare_ = true;
  return u * m;
}

DrydenParameters DrydenParameters::low_altitude(double airspeed, double altitude, double wind_20ft, double track,
                                                const Eigen::Vector3d& mean_ned) {
  if (!(altitude >= 3.0 && altitude <= 1000.0 * kFt)) {
    std::ostringstream os;
    os << "DrydenParameters::low_altitude: altitude = " << altitude << " m must be within 3.." << 1000.0 * kFt
       << " m (the model is defined below 1000 ft)";
    throw std::invalid_argument(os.str());
  }
  if (!(wind_20ft >= 0.0) || !std::isfinite(wind_20ft)) {
    std::ostringstream os;
    os << "DrydenParameters::low_altitude: wind_20ft = " << wind_20ft << " must be finite and >= 0";
    throw std::invalid_argument(os.str());
  }
  const double h = altitude / kFt;
  const double d = 0.177 + 0.000823 * h;
  const double Lu = h / std::pow(d, 1.2) * kFt;
  const double sw = 0.1 * wind_20ft;
  const double su = sw / std::pow(d, 0.4);
  DrydenParameters p;
  p.airspeed = airspeed;
  p.sigma = Eigen::Vector3d(su, su, sw);
  p.length = Eigen::Vector3d(Lu, Lu, altitude);
  p.mean_ned = mean_ned;
  p.track = track;
  p.validate();
  return p;
}

void DrydenParameters::validate() const {
  if (!(airspeed > 0.0) || !std::isfinite(airspeed))
    bad("airspeed", airspeed, "must be positive and finite (the frozen-turbulence model needs motion through the air)");
  static const char* sig[] = {"sigma[0] (u)", "sigma[1] (v)", "sigma[2] (w)"};
  static const char* len[] = {"length[0] (u)", "length[1] (v)", "length[2] (w)"};
  static const char* mean[] = {"mean_ned[0]", "mean_ned[1]", "mean_ned[2]"};
  for (int i = 0; i < 3; ++i) {
    if (!(sigma[i] >= 0.0) || !std::isfinite(sigma[i])) bad(sig[i], sigma[i], "must be finite and >= 0");
    if (!(length[i] > 0.0) || !std::isfinite(length[i])) bad(len[i], length[i], "must be positive and finite");
    if (!std::isfinite(mean_ned[i])) bad(mean[i], mean_ned[i], "must be finite");
  }
  if (!std::isfinite(track)) bad("track", track, "must be finite");
}

DrydenTurbulence::DrydenTurbulence(const DrydenParameters& params, double sample_time) : p_(params), T_(sample_time) {
  p_.validate();
  if (!(sample_time > 0.0) || !std::isfinite(sample_time)) {
    std::ostringstream os;
    os << "DrydenTurbulence: sample_time = " << sample_time << " must be positive and finite";
    throw std::invalid_argument(os.str());
  }
  for (int i = 0; i < 3; ++i)
    axes_[static_cast<std::size_t>(i)] = discretise(p_.length[i], p_.airspeed, i == 0 ? 1 : 2, T_);
}

Eigen::MatrixXd DrydenTurbulence::sample(Eigen::Index n, NormalRandom& rng) const {
  if (n < 0) throw std::invalid_argument("DrydenTurbulence::sample: n = " + std::to_string(n) + " must be >= 0");
  Eigen::VectorXd initial(kStates);
  for (int i = 0; i < kStates; ++i) initial[i] = rng();
  Eigen::MatrixXd innovations(kStates, std::max<Eigen::Index>(n - 1, 0));
  for (Eigen::Index k = 0; k < innovations.cols(); ++k)
    for (int i = 0; i < kStates; ++i) innovations(i, k) = rng();
  if (n == 0) return Eigen::MatrixXd(3, 0);
  return filter(initial, innovations);
}

Eigen::MatrixXd DrydenTurbulence::sample(Eigen::Index n, std::uint64_t seed) const {
  NormalRandom rng(seed);
  return sample(n, rng);
}

Eigen::MatrixXd DrydenTurbulence::filter(const Eigen::Ref<const Eigen::VectorXd>& initial,
                                         const Eigen::Ref<const Eigen::MatrixXd>& innovations) const {
  check_size("DrydenTurbulence::filter: initial normals", kStates, initial.size());
  check_size("DrydenTurbulence::filter: rows of the innovations", kStates, innovations.rows());
  if (!initial.allFinite() || !innovations.allFinite())
    throw std::invalid_argument("DrydenTurbulence::filter: the normals are not all finite");
  const Eigen::Index n = innovations.cols() + 1;
  Eigen::MatrixXd body(3, n);
  int row = 0;  // first row of this axis in the normals
  for (int a = 0; a < 3; ++a) {
    const Axis& ax = axes_[static_cast<std::size_t>(a)];
    const int m = ax.order;
    const double s = p_.sigma[a];
    Eigen::Vector2d x = Eigen::Vector2d::Zero(), nk = Eigen::Vector2d::Zero();
    nk.head(m) = initial.segment(row, m);
    x = ax.P0 * nk;
    body(a, 0) = s * ax.C.dot(x);
    for (Eigen::Index k = 1; k < n; ++k) {
      nk.head(m) = innovations.col(k - 1).segment(row, m);
      x = ax.F * x + ax.L * nk;
      body(a, k) = s * ax.C.dot(x);
    }
    row += m;
  }
  const double c = std::cos(p_.track), sn = std::sin(p_.track);
  Eigen::MatrixXd ned(3, n);
  ned.row(0) = c * body.row(0) - sn * body.row(1);
  ned.row(1) = sn * body.row(0) + c * body.row(1);
  ned.row(2) = body.row(2);
  ned.colwise() += p_.mean_ned;
  return ned;
}

}  // namespace simmodheli
