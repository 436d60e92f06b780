#include "simmodheli/components/inflow.hpp"

#include "simmodheli/errors.hpp"

#include <limits>

namespace simmodheli {

namespace inflow_detail {
void fail(const char* who, double CT, double residual, int iterations) {
  std::ostringstream os;
  os << "the momentum/blade-element inflow iteration did not converge after " << iterations
     << " iterations (CT = " << CT << ", residual = " << residual << ")";
  throw SolverError("inflow", who, -1, "INFLOW_NOT_CONVERGED", 0.0, os.str());
}

double glauert_start(double lh2, double mu2, double mu_z) {
  // l0s = l0^2, l0 the root at mu_z = 0 (l^4 + mu^2 l^2 = lambda_h^4): exact in hover and level flight.
  const double l0s = 0.5 * (std::sqrt(mu2 * mu2 + 4.0 * lh2 * lh2) - mu2);
  // The normal working state: l = mu_z k + sqrt(mu_z^2 k^2 + l0^2), k = l0^2 / (mu^2 + 2 l0^2):
  // the root's value and slope dl/dmu_z at mu_z = 0 and exact in axial flight (k = 1/2);
  // in climb in the form without cancellation.
  const double k = l0s / (mu2 + 2.0 * l0s), mk = mu_z * k, rt = std::sqrt(mk * mk + l0s);
  const double ln = mk >= 0.0 ? mk + rt : l0s / (rt - mk);
  if (!(mu_z > 0.0)) return ln;
  // In descent, at edgewise speeds where the normal working state has no root (mu lambda_n >
  // lambda_h^2 roughly), the root is the small one of the windmill-brake side, about
  // lambda_h^2 / sqrt(mu^2 + (l - mu_z)^2): two fixed-point passes from l = 0. Keep the start
  // whose momentum thrust is closer to C_T (in ratio).
  const double w1 = lh2 / std::sqrt(mu2 + mu_z * mu_z), w = lh2 / std::sqrt(mu2 + (w1 - mu_z) * (w1 - mu_z));
  auto ratio = [&](double l) {
    const double d = l - mu_z, q = l * l * (mu2 + d * d) / (lh2 * lh2);
    return q > 1.0 ? q : 1.0 / q;
  };
  return ratio(ln) <= ratio(w) ? ln : w;
}
}  // namespace inflow_detail

std::pair<double, double> glauert_inflow(double CT, double mu2, double mu_z, double start, int* evaluations) {
  // f(0) = -CT < 0 <= f(h): 2 h sqrt(mu^2 + (h - mu_z)^2) >= 2 lambda_h lambda_h = CT at
  // h = max(mu_z, 0) + lambda_h, and f > 0 above the largest root. The bracket's end is 1 %
  // above h, which is the root itself in hover (a Halley step from below that rounds onto
  // the bracket's end would be refused for a bisection: slow).
  const double lh2 = CT / 2.0;
  const double lo = 0.0, hi = 1.01 * (std::max(mu_z, 0.0) + std::sqrt(lh2));
  double l = start;
  if (!(l > lo && l < hi)) l = inflow_detail::glauert_start(lh2, mu2, mu_z);
  if (!(l > lo && l < hi)) l = hi;
  // Converged when the residual is at rounding level of CT, or the step (or the bracket)
  // at rounding level of lambda. Halley's steps (third order: f'' is cheap here) through
  // the safeguarded Newton iteration, as Newton's steps on the slope f' - f f'' / (2 f').
  const double eps = 4.0 * std::numeric_limits<double>::epsilon();
  inflow_detail::SafeguardedNewton newton(hi, lo, hi);
  int n = 0;
  double fp = 0.0;
  bool at_l = false;  // whether fp is the slope at l
  for (int it = 0; it < inflow_detail::kMaxIterations; ++it) {
    const double d = l - mu_z, s2 = mu2 + d * d, s = std::sqrt(s2);
    const double r = 2.0 * l * s - CT;
    ++n;
    fp = 2.0 * s + (s > 0.0 ? 2.0 * l * d / s : 0.0);
    at_l = true;
    if (std::abs(r) <= eps * CT) break;
    const double fpp = s > 0.0 ? (4.0 * d + 2.0 * l * mu2 / s2) / s : 0.0;
    // Halley's factor 1 / (1 - f f'' / (2 f'^2)), kept within [1/2, 2] of Newton's step.
    double slope = fp - r * fpp / (2.0 * fp);
    if (!(slope >= 0.5 * fp && slope <= 2.0 * fp)) slope = fp;
    const double next = newton.next(l, r, slope);
    const bool done = newton.done(next, l, eps, 0.0);
    l = next;
    at_l = false;
    if (done) break;
  }
  if (!at_l) {
    const double d = l - mu_z, s = std::sqrt(mu2 + d * d);
    fp = 2.0 * s + (s > 0.0 ? 2.0 * l * d / s : 0.0);
  }
  if (evaluations) *evaluations = n;
  return {l, fp};
}

}  // namespace simmodheli
