// Pitt-Peters dynamic inflow (components/dynamic_inflow.hpp, docs/dynamic_inflow.md): the hover
// time constant against its closed form, the quasi-steady limit (an equilibrium state is
// today's inflow: every derivative equal to the quasi-steady model's, in hover, climb,
// descent through the blend, forward flight and ground effect), the trims, the frequency
// response from collective to heave at low frequency, the exact Jacobian.
#include <gtest/gtest.h>

#include <simmodheli/analysis/trim.hpp>
#include <simmodheli/components/dynamic_inflow.hpp>
#include <simmodheli/model/helicopter.hpp>

#include "support/jacobian_check.hpp"

#include <cmath>
#include <complex>
#include <cstdio>
#include <string>

using namespace simmodheli;

namespace {
ModelOptions with_inflow(InflowModel m, bool ground = false) {
  ModelOptions o;
  o.inflow = m;
  o.ground = ground;
  return o;
}

// The wake's inflow l (out of ground effect) whose disc inflow ground_effect_inflow(l) is
// lambda_disc: bisection (the map increases with l).
double wake_inflow(double lambda_disc, double mu2, double g) {
  double lo = -1.0, hi = 1.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (ground_effect_inflow<double>(mid, mu2, g) < lambda_disc ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// The quasi-steady model's state x0 and input u, with the dynamic model's inflow states at
// today's inflow: lambda0 (the wake's), and for pitt_peters the harmonics left to the caller.
Eigen::VectorXd dynamic_state(const Helicopter& qs, const Helicopter& dyn, const Eigen::VectorXd& x0,
                              const Eigen::VectorXd& u) {
  const ComponentLoads<double> c = qs.component_loads(x0, u);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(dyn.n_states());
  x.head(x0.size()) = x0;
  const Eigen::Vector3d v(x0[rb::U], x0[rb::V], x0[rb::W]);
  MainRotorInput<double> in;
  qs.main_rotor().kinematics<double>(v, Eigen::Vector3d(x0[rb::P], x0[rb::Q], x0[rb::R]), in);
  const double mu2 = in.mu_x * in.mu_x + in.mu_y * in.mu_y;
  x[dyn.inflow_offset()] = qs.options().ground ? wake_inflow(c.mr_lambda0, mu2, c.ground_effect) : c.mr_lambda0;
  if (dyn.dynamic_inflow().harmonics()) {
    x[dyn.inflow_offset() + 1] = c.mr_lambda1c;
    x[dyn.inflow_offset() + 2] = c.mr_lambda1s;
  }
  return x;
}
}  // namespace

TEST(DynamicInflow, HoverTimeConstantIsTheClosedForm) {
  // At a held thrust the uniform row linearises to M11 dlambda0/dtau = -4 lambda0 dlambda0
  // (d(2 lambda0^2)/dlambda0): tau = (8 / 3 pi) / (4 lambda0 Omega), 0.849 / (4 lambda0 Omega).
  const HelicopterParameters p;
  const MainRotor mr(p, FlappingModel::Dynamic);
  for (InflowModel m : {InflowModel::DynamicUniform, InflowModel::PittPeters}) {
    const DynamicInflow inflow(p, m);
    for (double lambda0 : {0.02, 0.05, 0.08}) {
      using A = AutoDiff<1>;
      MainRotorInput<A> in;
      mr.kinematics<A>(Eigen::Matrix<A, 3, 1>::Zero(), Eigen::Matrix<A, 3, 1>::Zero(), in);
      in.rho = A(1.225);
      in.theta0 = in.theta1c = in.theta1s = A(0.0);
      in.beta0 = in.beta1c = in.beta1s = in.dbeta0 = in.dbeta1c = in.dbeta1s = A(0.0);
      MainRotorOutput<A> out;
      out.CT = A(2.0 * lambda0 * lambda0);  // held: the momentum balance in hover
      out.lambda0 = A(lambda0, Eigen::Matrix<double, 1, 1>::Ones());
      A x[3] = {A(lambda0, Eigen::Matrix<double, 1, 1>::Ones()), A(0.0), A(0.0)}, xdot[3];
      inflow.derivatives<A>(in, out, x, xdot);
      EXPECT_NEAR(xdot[0].value(), 0.0, 1e-12);
      const double tau = -1.0 / xdot[0].derivatives()[0];
      const double closed = 8.0 / (3.0 * M_PI) / (4.0 * lambda0 * p.mr_omega);
      EXPECT_NEAR(tau / closed, 1.0, 1e-12) << "lambda0 = " << lambda0;
      EXPECT_NEAR(8.0 / (3.0 * M_PI), 0.849, 5e-4);
    }
  }
}

TEST(DynamicInflow, HoverInflowRootOfTheTrimmedModelIsTheClosedForm) {
  // In the trimmed hover the inflow row's diagonal is -(Omega / M11) (4 lambda0 + sigma a / 4):
  // momentum's 4 lambda0 and the blade element's thrust slope -dC_T/dlambda0 = sigma a / 4
  // (flapping held, mu = 0).
  const HelicopterParameters p;
  const Helicopter h(p, with_inflow(InflowModel::PittPeters));
  const TrimResult t = trim(h, TrimCondition{});
  ASSERT_TRUE(t.success) << t.message;
  Eigen::MatrixXd A(h.n_states(), h.n_states()), B(h.n_states(), h.n_inputs());
  h.jacobian(t.x, t.u, A, B);
  const int i = h.inflow_offset();
  const double lambda0 = t.x[i], sigma = p.mr_blades * p.mr_chord / (M_PI * p.mr_radius);
  const double expected = -p.mr_omega / (8.0 / (3.0 * M_PI)) * (4.0 * lambda0 + sigma * p.mr_lift_slope / 4.0);
  EXPECT_NEAR(A(i, i) / expected, 1.0, 1e-9);
  // The uniform state's hover inflow is momentum theory's at the trimmed thrust.
  const ComponentLoads<double> c = h.component_loads(t.x, t.u);
  EXPECT_NEAR(lambda0, std::sqrt(c.mr_thrust_coefficient / 2.0), 1e-10);
}

TEST(DynamicInflow, EquilibriumStateIsTodaysInflow) {
  // dynamic_uniform with lambda0 at today's inflow: d lambda0 / dt = 0 and every other
  // derivative the quasi-steady model's, in hover, climb, descent (through the vortex-ring
  // blend), forward and sideward flight, in and out of ground effect.
  const HelicopterParameters p;
  struct Case {
    double u, v, w, z;
    const char* what;
  };
  const Case cases[] = {{0.0, 0.0, 0.0, -20.0, "hover"},           {0.0, 0.0, -3.0, -20.0, "climb"},
                        {0.0, 0.0, 3.0, -20.0, "descent (blend)"}, {0.5, 0.0, 4.0, -20.0, "descent, edgewise"},
                        {0.0, 0.0, 12.0, -20.0, "windmill"},       {12.0, 1.0, 0.5, -20.0, "forward"},
                        {1.0, 0.0, 0.0, -0.9, "ground effect"},    {6.0, 0.0, 0.0, -0.8, "ground, forward"}};
  for (bool ground : {false, true}) {
    const Helicopter qs(p, with_inflow(InflowModel::QuasiSteady, ground));
    const Helicopter dyn(p, with_inflow(InflowModel::DynamicUniform, ground));
    for (const Case& k : cases) {
      Eigen::VectorXd x0 = Eigen::VectorXd::Zero(qs.n_states());
      x0.head(12) << k.u, k.v, k.w, 0.05, -0.02, 0.1, 0.02, 0.01, 0.3, 0.0, 0.0, k.z;
      for (int i = 12; i < 18; ++i) x0[i] = 0.01 * ((i % 3) - 1);
      Eigen::VectorXd u(4);
      u << 0.09, 0.01, -0.015, 0.05;
      const Eigen::VectorXd x = dynamic_state(qs, dyn, x0, u);
      Eigen::VectorXd f0(qs.n_states()), f(dyn.n_states());
      qs.derivatives(x0, u, f0);
      dyn.derivatives(x, u, f);
      const std::string what = std::string(k.what) + (ground ? " (ground)" : "");
      EXPECT_NEAR(f[dyn.inflow_offset()], 0.0, 1e-9 * p.mr_omega) << what;
      for (int i = 0; i < qs.n_states(); ++i)
        EXPECT_NEAR(f[i], f0[i], 1e-8 * (1.0 + std::abs(f0[i]))) << what << " " << i;
    }
  }
}

TEST(DynamicInflow, TrimsMatchTheQuasiSteadyModel) {
  // dynamic_uniform: today's trim exactly. pitt_peters: the same once the rotor carries no
  // aerodynamic hub moment in trim (no hinge spring: the steady moments vanish), so the only
  // difference is the moment-driven first harmonics, new physics of the three-state model.
  HelicopterParameters articulated;
  articulated.mr_hinge_stiffness = 0.0;
  const HelicopterParameters nominal;
  for (double speed : {0.0, 5.0, 15.0}) {
    for (double gamma : {0.0, 0.1}) {
      TrimCondition c;
      c.speed = speed;
      c.flight_path_angle = speed > 0.0 ? gamma : 0.0;
      struct Run {
        const HelicopterParameters* p;
        InflowModel m;
        double tol;
      };
      for (const Run& r :
           {Run{&nominal, InflowModel::DynamicUniform, 1e-8}, Run{&articulated, InflowModel::PittPeters, 1e-8}}) {
        const Helicopter qs(*r.p, with_inflow(InflowModel::QuasiSteady));
        const Helicopter dyn(*r.p, with_inflow(r.m));
        const TrimResult a = trim(qs, c), b = trim(dyn, c);
        ASSERT_TRUE(a.success && b.success) << a.message << " " << b.message;
        EXPECT_LT((a.u - b.u).lpNorm<Eigen::Infinity>(), r.tol) << "V = " << speed;
        EXPECT_LT((a.x - b.x.head(a.x.size())).lpNorm<Eigen::Infinity>(), r.tol) << "V = " << speed;
        const ComponentLoads<double> la = qs.component_loads(a.x, a.u), lb = dyn.component_loads(b.x, b.u);
        EXPECT_NEAR(la.mr_lambda0, lb.mr_lambda0, r.tol);
        EXPECT_NEAR(la.mr_lambda1c, lb.mr_lambda1c, r.tol);
        EXPECT_NEAR(la.mr_lambda1s, lb.mr_lambda1s, r.tol);
      }
      // With the hinge spring the three-state trim moves by the moment-driven harmonics: small.
      const Helicopter qs(nominal, with_inflow(InflowModel::QuasiSteady));
      const Helicopter pp(nominal, with_inflow(InflowModel::PittPeters));
      const TrimResult a = trim(qs, c), b = trim(pp, c);
      ASSERT_TRUE(a.success && b.success);
      EXPECT_LT((a.u - b.u).lpNorm<Eigen::Infinity>(), 1e-2) << "V = " << speed;  // rad
      std::printf("pitt_peters against quasi_steady, V = %g m/s, gamma %g: inputs differ by %.2e rad\n", speed,
                  c.flight_path_angle, (a.u - b.u).lpNorm<Eigen::Infinity>());
      EXPECT_GT((a.u - b.u).lpNorm<Eigen::Infinity>(), 1e-7) << "V = " << speed;  // new physics
    }
  }
}

TEST(DynamicInflow, CollectiveToHeaveConvergesAtLowFrequency) {
  // w / theta0 of the hover linearisation, G(i omega) = e_w (i omega I - A)^-1 B e_theta0: the
  // dynamic models' response tends to the quasi-steady model's as the frequency falls, and
  // departs from it where the inflow's lag (tau ~ 30 ms) matters.
  const HelicopterParameters nominal;
  HelicopterParameters articulated;
  articulated.mr_hinge_stiffness = 0.0;
  struct Linear {
    Eigen::MatrixXd A, B;
  };
  auto linearise = [](const Helicopter& h) {
    const TrimResult t = trim(h, TrimCondition{});
    EXPECT_TRUE(t.success) << t.message;
    Linear l{Eigen::MatrixXd(h.n_states(), h.n_states()), Eigen::MatrixXd(h.n_states(), h.n_inputs())};
    h.jacobian(t.x, t.u, l.A, l.B);
    return l;
  };
  auto response = [](const Linear& l, double omega) {
    using C = std::complex<double>;
    const Eigen::Index n = l.A.rows();
    const Eigen::MatrixXcd M = C(0.0, omega) * Eigen::MatrixXcd::Identity(n, n) - l.A.cast<C>();
    const Eigen::VectorXcd g = M.partialPivLu().solve(l.B.col(0).cast<C>());
    return g[rb::W];
  };
  const HelicopterParameters* airframes[] = {&nominal, &articulated};
  for (const HelicopterParameters* p : airframes) {
    const Linear qs = linearise(Helicopter(*p, with_inflow(InflowModel::QuasiSteady)));
    for (InflowModel m : {InflowModel::DynamicUniform, InflowModel::PittPeters}) {
      const Linear dyn = linearise(Helicopter(*p, with_inflow(m)));
      auto error = [&](double omega) {
        const std::complex<double> a = response(qs, omega), b = response(dyn, omega);
        return std::abs(b - a) / std::abs(a);
      };
      const std::string what = std::string(enum_name(m)) + (p == &nominal ? "" : " (no hinge spring)");
      if (m == InflowModel::DynamicUniform) {
        // Today's model at zero frequency: the difference falls with the frequency (as omega).
        EXPECT_LT(error(0.01), 1e-3) << what;
        EXPECT_LT(error(0.01), 0.2 * error(0.1)) << what;
      } else {
        // The harmonic states also change the rotor's roll and pitch damping (the aerodynamic
        // moments of a rolling or pitching rotor induce harmonics), which the slow coupled body
        // modes in the heave response see: the low-frequency limit is within a few 1e-3.
        EXPECT_LT(error(0.01), 1e-2) << what;
      }
      EXPECT_LT(error(0.1), error(1.0)) << what;
      EXPECT_GT(error(30.0), 1e-2) << what;  // the inflow's lag shows
      std::printf("%s: |dG|/|G| at 0.01, 0.1, 1, 10, 30 rad/s: %.2e %.2e %.2e %.2e %.2e\n", what.c_str(), error(0.01),
                  error(0.1), error(1.0), error(10.0), error(30.0));
    }
  }
}

TEST(DynamicInflow, JacobianMatchesCentralDifferences) {
  // Away from equilibrium (the inflow states off their quasi-steady values), in forward flight
  // and in a descent through the blend, with ground effect and a varying rotor speed.
  const HelicopterParameters p;
  for (InflowModel m : {InflowModel::DynamicUniform, InflowModel::PittPeters}) {
    for (bool ground : {false, true}) {
      for (RotorSpeedModel rs : {RotorSpeedModel::Constant, RotorSpeedModel::Governed}) {
        ModelOptions o = with_inflow(m, ground);
        o.rotor_speed = rs;
        const Helicopter h(p, o);
        for (double w : {0.5, 3.0}) {
          Eigen::VectorXd x = Eigen::VectorXd::Zero(h.n_states());
          x.head(12) << 4.0, 0.4, w, 0.1, -0.05, 0.08, 0.03, -0.04, 0.5, 1.0, -2.0, ground ? -0.9 : -10.0;
          for (int i = 12; i < 22; ++i) x[i] = 0.01 * ((i % 3) - 1) + 0.005;
          if (h.variable_rotor_speed()) x[h.rotor_speed_offset()] = 0.97 * p.mr_omega;
          const int io = h.inflow_offset();
          x[io] = 0.045;
          if (h.dynamic_inflow().harmonics()) {
            x[io + 1] = 0.012;
            x[io + 2] = -0.004;
          }
          Eigen::VectorXd u(h.n_inputs());
          u << 0.09, 0.01, -0.015, 0.05;
          SCOPED_TRACE(std::string(enum_name(m)) + (ground ? " ground" : "") + " " + enum_name(rs) +
                       " w = " + std::to_string(w));
          simmodheli::testing::expect_jacobian_matches_central_differences(h, x, u, 2e-5);
        }
      }
    }
  }
}
