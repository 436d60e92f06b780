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
}  // namespace inflow_detail

std::pair<double, double> glauert_inflow(double CT, double mu2, double mu_z) {
  auto f = [&](double l, double& fp) {
    const double d = l - mu_z, s = std::sqrt(mu2 + d * d);
    fp = 2.0 * s + (s > 0.0 ? 2.0 * l * d / s : 0.0);
    return 2.0 * l * s - CT;
  };
  // f(0) = -CT < 0 <= f(hi): 2 hi sqrt(mu^2 + (hi - mu_z)^2) >= 2 lambda_h lambda_h = CT.
  const double lo = 0.0, hi = std::max(mu_z, 0.0) + std::sqrt(CT / 2.0);
  // Start close to the root: exact for mu_z = 0 (lambda^4 + mu^2 lambda^2 = (CT/2)^2),
  // shifted by the axial-flight slope -mu_z/2; kept inside the bracket.
  const double lh2 = CT / 2.0;
  double l = std::sqrt(0.5 * (std::sqrt(mu2 * mu2 + 4.0 * lh2 * lh2) - mu2)) - 0.5 * mu_z;
  if (!(l > lo && l < hi)) l = hi;
  // Converged when the residual is at rounding level of CT, or the step (or the bracket)
  // at rounding level of lambda.
  const double eps = 4.0 * std::numeric_limits<double>::epsilon();
  inflow_detail::SafeguardedNewton newton(hi, lo, hi);
  double fp = 0.0;
  for (int it = 0; it < inflow_detail::kMaxIterations; ++it) {
    const double r = f(l, fp);
    if (std::abs(r) <= eps * CT) break;
    const double next = newton.next(l, r, fp);
    const bool done = newton.done(next, l, eps, 0.0);
    l = next;
    if (done) break;
  }
  f(l, fp);
  return {l, fp};
}

}  // namespace simmodheli
