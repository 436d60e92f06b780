// Uses the installed library: a rigid body released from rest falls under gravity,
// integrated by the library's CVODE wrapper; the result is compared with the closed form.
#include <simmodheli/integrator.hpp>
#include <simmodheli/rigid_body.hpp>
#include <simmodheli/version.hpp>

#include <cmath>
#include <cstdio>
#include <memory>

int main() {
  using namespace simmodheli;
  auto body = RigidBody::from_moments(8.2, 0.18, 0.34, 0.28, 0.01);
  auto ode = std::make_shared<RigidBodyOde>(body, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(rb::kSize);
  IntegratorOptions opts;
  opts.rtol = 1e-10;
  opts.atol = 1e-12;
  CvodeIntegrator integrator(ode, 0.0, x0, opts);
  const double t = 2.0;
  const Eigen::VectorXd& x = integrator.advance_to(t);
  const double z_exact = 0.5 * kStandardGravity * t * t;
  std::printf("simmodheli %s: free fall for %.1f s: z = %.9f m (closed form %.9f m), %ld steps\n",
              kVersion, t, x[rb::Z], z_exact, integrator.stats().steps);
  return std::abs(x[rb::Z] - z_exact) < 1e-6 ? 0 : 1;
}
