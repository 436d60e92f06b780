#include "simmodheli/batch/env_step.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "simmodheli/errors.hpp"

namespace simmodheli {

namespace {
constexpr double kPi = 3.141592653589793;
constexpr double kTwoPi = 2.0 * kPi;

// Row i of a row-major matrix (its elements contiguous).
template <class M>
const double* row(const M& m, Eigen::Index i) {
  return m.data() + i * m.outerStride();
}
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

void env_evaluate_member(const double* body, const double* cos, const double* sin, const double* reference,
                         const double* prev_action, const double* rate, const EnvRewardTerms& terms, double* obs,
                         EnvCost& out) {
  const double u = body[0], v = body[1], w = body[2], psi = body[8];
  const double cph = cos[0], cth = cos[1], cps = cos[2];
  const double sph = sin[0], sth = sin[1], sps = sin[2];
  for (int r = 0; r < 8; ++r) obs[r] = body[r];
  obs[8] = env_wrap_angle(psi);
  // The body velocity in the heading frame, R_y(theta) R_x(phi) v_b.
  const double vz1 = sph * v + cph * w;
  const double vh_x = cth * u + sth * vz1;
  const double vh_y = cph * v - sph * w;
  const double vh_z = cth * vz1 - sth * u;
  // The NED position error, then the errors in the heading frame, R_z(psi)^T.
  const double ex = reference[0] - body[9], ey = reference[1] - body[10], ez = reference[2] - body[11];
  const double rvx = reference[3], rvy = reference[4], rvz = reference[5];
  obs[9] = cps * ex + sps * ey;
  obs[10] = cps * ey - sps * ex;
  obs[11] = ez;
  obs[12] = (cps * rvx + sps * rvy) - vh_x;
  obs[13] = (cps * rvy - sps * rvx) - vh_y;
  obs[14] = rvz - vh_z;
  obs[15] = env_wrap_angle(reference[6] - psi);
  for (int j = 0; j < 4; ++j) obs[16 + j] = prev_action[j];
  if (!rate) return;
  double e2[7];
  for (int j = 0; j < 7; ++j) e2[j] = obs[9 + j] * obs[9 + j];
  const double p = body[3], q = body[4], r = body[5];
  double c = terms.position * ((e2[0] + e2[1]) + e2[2]);
  c += terms.velocity * ((e2[3] + e2[4]) + e2[5]);
  c += terms.heading * e2[6];
  c += terms.rate * ((p * p + q * q) + r * r);
  out.cost = c;
  out.rate_cost = (rate[0] * rate[0] + rate[1] * rate[1]) + (rate[2] * rate[2] + rate[3] * rate[3]);
  // The tilt of the rotor shaft from the vertical: cos(tilt) = cos(phi) cos(theta).
  bool end = (cph * cth) < terms.cos_tilt;
  if (!std::isnan(terms.altitude_band) && std::abs(ez) > terms.altitude_band) end = true;
  if (!std::isnan(terms.max_distance_sq) && (ex * ex + ey * ey) > terms.max_distance_sq) end = true;
  out.terminated = end || !std::isfinite(c);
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
  double b[12], c[3], sn[3], obs[kEnvObservations];
  for (Eigen::Index i = 0; i < m; ++i) {
    for (int r = 0; r < 12; ++r) b[r] = body(r, i);
    for (int r = 0; r < 3; ++r) {
      c[r] = cos(r, i);
      sn[r] = sin(r, i);
    }
    EnvCost cost;
    env_evaluate_member(b, c, sn, row(reference, i), row(prev_action, i), rate ? row(*rate, i) : nullptr, terms, obs,
                        cost);
    for (int r = 0; r < kEnvObservations; ++r) out.obs(r, i) = obs[r];
    if (!rate) continue;
    out.cost[i] = cost.cost;
    out.rate_cost[i] = cost.rate_cost;
    out.terminated[i] = cost.terminated;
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

void EnvGusts::step_member(const double* X, const double* W, double* wind, double* X_next) const {
  double body[3] = {0.0, 0.0, 0.0};
  for (const EnvGustAxis& a : axes) {
    const int k = a.offset, n = a.order;
    double acc = a.C[0] * X[k];
    for (int j = 1; j < n; ++j) acc = acc + a.C[j] * X[k + j];
    body[a.axis] = acc;
    for (int r = 0; r < n; ++r) {
      double x = a.F[r][0] * X[k];
      for (int j = 1; j < n; ++j) x = x + a.F[r][j] * X[k + j];
      for (int j = 0; j <= r; ++j) x = x + a.L[r][j] * W[k + j];
      X_next[k + r] = x;
    }
  }
  wind[0] = (cos_track * body[0] - sin_track * body[1]) + mean[0];
  wind[1] = (sin_track * body[0] + cos_track * body[1]) + mean[1];
  wind[2] = body[2] + mean[2];
}

void EnvGusts::step(const Eigen::Ref<const EnvRows>& X, const Eigen::Ref<const EnvRows>& W, EnvRows& wind,
                    EnvRows& X_next) const {
  const Eigen::Index m = X.rows();
  check_size("EnvGusts::step: columns of X (filter states)", dim(), X.cols());
  check_size("EnvGusts::step: rows of W (members)", m, W.rows());
  check_size("EnvGusts::step: columns of W (filter states)", X.cols(), W.cols());
  wind.resize(m, 3);
  X_next.resize(m, X.cols());
  for (Eigen::Index i = 0; i < m; ++i) step_member(row(X, i), row(W, i), &wind(i, 0), &X_next(i, 0));
}

}  // namespace simmodheli
