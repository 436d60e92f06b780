#include "simmodheli/batch/env_step.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "simmodheli/errors.hpp"

namespace simmodheli {

namespace {
constexpr double kPi = 3.141592653589793;
constexpr double kTwoPi = 2.0 * kPi;
}  // namespace

double env_wrap_angle(double a) {
  // numpy's npy_remainder(x, b) for b > 0: fmod, moved into [0, b) when it has x's sign.
  const double x = a + kPi;
  double mod = std::fmod(x, kTwoPi);
  if (mod != 0.0) {
    if (mod < 0.0) mod += kTwoPi;
  } else {
    mod = 0.0;  // +0, the sign of 2 pi
  }
  return mod - kPi;
}

EnvEvaluation env_evaluate(const Eigen::Ref<const EnvRows>& body, const Eigen::Ref<const EnvRows>& cos,
                           const Eigen::Ref<const EnvRows>& sin, const Eigen::Ref<const EnvRows>& reference,
                           const Eigen::Ref<const EnvRows>& prev_action, const EnvRows* rate,
                           const EnvRewardTerms& terms) {
  const Eigen::Index m = body.cols();
  check_size("env_evaluate: rows of body", 12, body.rows());
  check_size("env_evaluate: rows of cos", 3, cos.rows());
  check_size("env_evaluate: rows of sin", 3, sin.rows());
  check_size("env_evaluate: columns of cos (members)", m, cos.cols());
  check_size("env_evaluate: columns of sin (members)", m, sin.cols());
  check_size("env_evaluate: rows of reference (members)", m, reference.rows());
  check_size("env_evaluate: columns of reference", 7, reference.cols());
  check_size("env_evaluate: rows of prev_action (members)", m, prev_action.rows());
  check_size("env_evaluate: columns of prev_action", 4, prev_action.cols());
  if (rate) {
    check_size("env_evaluate: rows of rate (members)", m, rate->rows());
    check_size("env_evaluate: columns of rate", 4, rate->cols());
  }
  EnvEvaluation out;
  out.obs.resize(kEnvObservations, m);
  if (rate) {
    out.cost.resize(m);
    out.rate_cost.resize(m);
    out.terminated.resize(m);
  }
  const bool band = !std::isnan(terms.altitude_band), distance = !std::isnan(terms.max_distance_sq);
  auto& obs = out.obs;
  for (Eigen::Index i = 0; i < m; ++i) {
    const double u = body(0, i), v = body(1, i), w = body(2, i), psi = body(8, i);
    const double cph = cos(0, i), cth = cos(1, i), cps = cos(2, i);
    const double sph = sin(0, i), sth = sin(1, i), sps = sin(2, i);
    for (int r = 0; r < 8; ++r) obs(r, i) = body(r, i);
    obs(8, i) = env_wrap_angle(psi);
    // The body velocity in the heading frame, R_y(theta) R_x(phi) v_b.
    const double vz1 = sph * v + cph * w;
    const double vh_x = cth * u + sth * vz1;
    const double vh_y = cph * v - sph * w;
    const double vh_z = cth * vz1 - sth * u;
    // The NED position error, then the errors in the heading frame, R_z(psi)^T.
    const double ex = reference(i, 0) - body(9, i), ey = reference(i, 1) - body(10, i),
                 ez = reference(i, 2) - body(11, i);
    const double rvx = reference(i, 3), rvy = reference(i, 4), rvz = reference(i, 5);
    obs(9, i) = cps * ex + sps * ey;
    obs(10, i) = cps * ey - sps * ex;
    obs(11, i) = ez;
    obs(12, i) = (cps * rvx + sps * rvy) - vh_x;
    obs(13, i) = (cps * rvy - sps * rvx) - vh_y;
    obs(14, i) = rvz - vh_z;
    obs(15, i) = env_wrap_angle(reference(i, 6) - psi);
    for (int j = 0; j < 4; ++j) obs(16 + j, i) = prev_action(i, j);
    if (!rate) continue;
    double e2[7];
    for (int j = 0; j < 7; ++j) e2[j] = obs(9 + j, i) * obs(9 + j, i);
    const double p = body(3, i), q = body(4, i), r = body(5, i);
    double c = terms.position * ((e2[0] + e2[1]) + e2[2]);
    c += terms.velocity * ((e2[3] + e2[4]) + e2[5]);
    c += terms.heading * e2[6];
    c += terms.rate * ((p * p + q * q) + r * r);
    out.cost[i] = c;
    const auto a = rate->row(i);
    out.rate_cost[i] = (a[0] * a[0] + a[1] * a[1]) + (a[2] * a[2] + a[3] * a[3]);
    // The tilt of the rotor shaft from the vertical: cos(tilt) = cos(phi) cos(theta).
    bool end = (cph * cth) < terms.cos_tilt;
    if (band && std::abs(ez) > terms.altitude_band) end = true;
    if (distance && (ex * ex + ey * ey) > terms.max_distance_sq) end = true;
    out.terminated[i] = end || !std::isfinite(c);
  }
  return out;
}

int EnvGusts::dim() const {
  int dim = 0;
  for (const EnvGustAxis& a : axes) {
    if (a.axis < 0 || a.axis > 2 || a.order < 1 || a.order > 2 || a.offset != dim)
      throw std::invalid_argument("EnvGusts: axis " + std::to_string(a.axis) + " (order " + std::to_string(a.order) +
                                  ", offset " + std::to_string(a.offset) + ") must be 0, 1 or 2 of order 1 or 2 at " +
                                  "offset " + std::to_string(dim));
    dim += a.order;
  }
  return dim;
}

void EnvGusts::step(const Eigen::Ref<const EnvRows>& X, const Eigen::Ref<const EnvRows>& W, EnvRows& wind,
                    EnvRows& X_next) const {
  const Eigen::Index m = X.rows();
  check_size("EnvGusts::step: columns of X (filter states)", dim(), X.cols());
  check_size("EnvGusts::step: rows of W (members)", m, W.rows());
  check_size("EnvGusts::step: columns of W (filter states)", X.cols(), W.cols());
  wind.resize(m, 3);
  X_next.resize(m, X.cols());
  for (Eigen::Index i = 0; i < m; ++i) {
    double body[3] = {0.0, 0.0, 0.0};
    for (const EnvGustAxis& a : axes) {
      const int k = a.offset, n = a.order;
      double acc = a.C[0] * X(i, k);
      for (int j = 1; j < n; ++j) acc = acc + a.C[j] * X(i, k + j);
      body[a.axis] = acc;
      for (int r = 0; r < n; ++r) {
        double x = a.F[r][0] * X(i, k);
        for (int j = 1; j < n; ++j) x = x + a.F[r][j] * X(i, k + j);
        for (int j = 0; j <= r; ++j) x = x + a.L[r][j] * W(i, k + j);
        X_next(i, k + r) = x;
      }
    }
    wind(i, 0) = (cos_track * body[0] - sin_track * body[1]) + mean[0];
    wind(i, 1) = (sin_track * body[0] + cos_track * body[1]) + mean[1];
    wind(i, 2) = body[2] + mean[2];
  }
}

}  // namespace simmodheli
