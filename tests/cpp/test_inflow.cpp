// Momentum / blade-element inflow: hover value, branches, continuity through the vortex
// ring, the coupled solve and its exact AD derivative.
#include <gtest/gtest.h>

#include <simmodheli/autodiff.hpp>
#include <simmodheli/errors.hpp>
#include <simmodheli/components/dynamic_inflow.hpp>
#include <simmodheli/components/inflow.hpp>
#include <simmodheli/components/main_rotor.hpp>

#include <cstdio>
#include <cstdlib>

using namespace simmodheli;

TEST(Inflow, HoverIsSqrtCTOver2) {
  for (double CT : {1e-4, 0.003, 0.008}) EXPECT_NEAR(momentum_inflow<double>(CT, 0.0, 0.0), std::sqrt(CT / 2), 1e-14);
  // Negative thrust: odd symmetry.
  EXPECT_NEAR(momentum_inflow<double>(-0.004, 0.0, 0.0), -std::sqrt(0.002), 1e-14);
  EXPECT_EQ(momentum_inflow<double>(0.0, 0.01, 0.0), 0.0);
}

TEST(Inflow, ClimbAndWindmillBranchesMatchMomentumTheory) {
  const double CT = 0.005, lh = std::sqrt(CT / 2);
  for (double Xc : {0.5, 1.0, 3.0}) {  // climb: v_i/v_h = -Xc/2 + sqrt(Xc^2/4 + 1)
    const double l = momentum_inflow<double>(CT, 0.0, -Xc * lh);
    EXPECT_NEAR(l / lh, -Xc / 2 + std::sqrt(Xc * Xc / 4 + 1), 1e-12);
  }
  for (double Xc : {-2.5, -4.0}) {  // windmill brake: v_i/v_h = -Xc/2 - sqrt(Xc^2/4 - 1)
    const double l = momentum_inflow<double>(CT, 0.0, -Xc * lh);
    EXPECT_NEAR(l / lh, -Xc / 2 - std::sqrt(Xc * Xc / 4 - 1), 1e-10);
  }
  // Forward flight far from the vortex ring: Glauert, CT = 2 l sqrt(mu^2 + l^2).
  const double mu = 0.1, l = momentum_inflow<double>(CT, mu * mu, 0.0);
  EXPECT_NEAR(2 * l * std::sqrt(mu * mu + l * l), CT, 1e-15);
}

TEST(Inflow, ContinuousThroughTheVortexRing) {
  const double CT = 0.005, lh = std::sqrt(CT / 2);
  for (double mu_ratio : {0.0, 0.3, 0.7, 1.5}) {
    const double mu2 = std::pow(mu_ratio * lh, 2);
    double prev = momentum_inflow<double>(CT, mu2, -0.5 * lh), max_jump = 0.0;
    const int n = 20000;
    for (int k = 1; k <= n; ++k) {
      const double Xc = 0.5 - 4.0 * k / n;  // from climb 0.5 to descent -3.5
      const double l = momentum_inflow<double>(CT, mu2, -Xc * lh);
      max_jump = std::max(max_jump, std::abs(l - prev) / lh);
      prev = l;
    }
    // A continuous curve moves by at most (max slope) * (step 2e-4) per step; the
    // windmill branch's square-root slope is the steepest, still far below 0.02.
    EXPECT_LT(max_jump, 0.02) << "mu/lambda_h = " << mu_ratio;
  }
}

TEST(Inflow, CoupledSolveAndExactDerivative) {
  // Blade-element thrust: CT = (sigma a / 2)(theta0/3 + (mu_z - l)/2), slight climb and
  // forward speed, solved with the inflow model; AD derivative against differences.
  const double sigma = 0.05, a = 5.5, mu2 = 0.0004, mu_z = -0.002;
  auto solve = [&](double theta0) {
    auto thrust = [&](const auto& l) {
      using T = std::decay_t<decltype(l)>;
      return T(T(sigma * a / 2) * (T(theta0 / 3) + (T(mu_z) - l) / T(2.0)));
    };
    return solve_inflow<double>(thrust, thrust, mu2, mu_z, 0.004, "test");
  };
  const double theta0 = 0.1;
  const auto [CT, l] = solve(theta0);
  EXPECT_NEAR(CT, sigma * a / 2 * (theta0 / 3 + (mu_z - l) / 2), 1e-15);
  EXPECT_NEAR(2 * l * std::sqrt(mu2 + (l - mu_z) * (l - mu_z)), CT, 1e-15);
  using A = AutoDiff<1>;
  const A th(theta0, Eigen::Matrix<double, 1, 1>::Ones());
  auto thrust_v = [&](const auto& lam) {
    using T = std::decay_t<decltype(lam)>;
    return T(T(sigma * a / 2) * (T(theta0 / 3) + (T(mu_z) - lam) / T(2.0)));
  };
  auto thrust_s = [&](const A& lam) -> A { return A(sigma * a / 2) * (th / A(3.0) + (A(mu_z) - lam) / A(2.0)); };
  const auto [CTa, la] = solve_inflow<A>(thrust_v, thrust_s, A(mu2), A(mu_z), 0.004, "test");
  const double h = 1e-6;
  const double fd = (solve(theta0 + h).second - solve(theta0 - h).second) / (2 * h);
  EXPECT_NEAR(la.value(), l, 1e-15);
  EXPECT_NEAR(la.derivatives()(0), fd, 1e-8);
  // Vertical descent inside the vortex ring converges too.
  auto thrust_d = [&](const auto& lam) {
    using T = std::decay_t<decltype(lam)>;
    return T(T(sigma * a / 2) * (T(0.1 / 3) + (T(0.05) - lam) / T(2.0)));
  };
  const auto [CTd, ld] = solve_inflow<double>(thrust_d, thrust_d, 0.0, 0.05, 0.004, "test");
  EXPECT_NEAR(ld, momentum_inflow<double>(CTd, 0.0, 0.05), 1e-15);
}

TEST(Inflow, DirectAndNestedPathsAgreeWithMomentumTheory) {
  // solve_inflow takes a direct Newton iteration on lambda0 where the inflow is Glauert's
  // branch alone and the nested iteration on C_T elsewhere (descent). On random climb,
  // forward-flight and descent cases, whichever path it takes, the result is the fixed
  // point: lambda0 = momentum_inflow(C_T) and C_T = the blade-element thrust at lambda0,
  // with the exact AD derivative.
  const double sigma = 0.05, a = 5.5;
  std::srand(12345);
  auto uniform = [](double lo, double hi) { return lo + (hi - lo) * (std::rand() / double(RAND_MAX)); };
  using A = AutoDiff<1>;
  int checked = 0;
  for (int k = 0; k < 2000; ++k) {
    const double theta0 = uniform(-0.05, 0.25), mu = uniform(0.0, 0.12), mu_z = uniform(-0.06, 0.06);
    const double mu2 = mu * mu;
    auto solve = [&](double th) {
      auto thrust = [&](const auto& l) {
        using T = std::decay_t<decltype(l)>;
        return T(T(sigma * a / 2) * (T(th / 3) + (T(mu_z) - l) / T(2.0)));
      };
      return solve_inflow<double>(thrust, thrust, mu2, mu_z, 0.004, "test");
    };
    // Every case has a root (the residual is increasing and unbounded both ways), and the
    // safeguarded iteration finds it: no SolverError, deep in the vortex ring included.
    const auto [CT, l] = solve(theta0);
    EXPECT_NEAR(l, momentum_inflow<double>(CT, mu2, mu_z), 1e-13) << theta0 << " " << mu << " " << mu_z;
    EXPECT_NEAR(CT, sigma * a / 2 * (theta0 / 3 + (mu_z - l) / 2), 1e-15);
    if (k % 50 == 0) {
      const A th(theta0, Eigen::Matrix<double, 1, 1>::Ones());
      auto thrust_v = [&](const auto& lam) {
        using T = std::decay_t<decltype(lam)>;
        return T(T(sigma * a / 2) * (T(theta0 / 3) + (T(mu_z) - lam) / T(2.0)));
      };
      auto thrust_s = [&](const A& lam) -> A { return A(sigma * a / 2) * (th / A(3.0) + (A(mu_z) - lam) / A(2.0)); };
      const auto [CTa, la] = solve_inflow<A>(thrust_v, thrust_s, A(mu2), A(mu_z), 0.004, "test");
      const double h = 1e-7;
      const double fd = (solve(theta0 + h).second - solve(theta0 - h).second) / (2 * h);
      EXPECT_NEAR(la.derivatives()(0), fd, 1e-6 * std::max(1.0, std::abs(fd)));
      EXPECT_NEAR(la.value(), l, 1e-15);
    }
    ++checked;
  }
  EXPECT_EQ(checked, 2000);
}

namespace {
// The blade-element thrust of an untwisted rotor without flapping at collective theta0:
// C_T = (sigma a / 2)[theta0 (1/3 + mu^2/2) + (mu_z - lambda)/2] (the tail rotor's form).
struct FixedCollective {
  double sigma = 0.05, a = 5.5, theta0 = 0.12, mu2 = 0.0;
  double mu_z = 0.0;
  template <class T>
  T operator()(const T& l) const {
    return T(T(sigma * a / 2) * (T(theta0 * (1.0 / 3.0 + mu2 / 2.0)) + (T(mu_z) - l) / T(2.0)));
  }
};
}  // namespace

TEST(Inflow, HeaveDampingIsLostInsideJohnsonsBoundary) {
  // At fixed collective the thrust falls with the descent rate exactly where the total
  // inflow g = X + v/v_h falls with X = V_z/v_h (NASA TP-2005-213477). On a grid of the
  // scaled edgewise speed Y, the interval of X where dg/dX < 0 is Johnson's boundary
  // X_X(Y) .. X_N(Y) (within 0.03 v_h) up to Y = 0.9, and empty from Y = 0.95 on (Johnson's
  // nose; the model's closes at 0.92, vortex_ring.hpp); the same
  // at any thrust (the model is on the scaled velocities).
  using namespace vortex_ring_detail;
  for (double CT : {0.002, 0.006}) {
    const double lh = std::sqrt(CT / 2);
    for (double Y = 0.0; Y <= 1.4001; Y += 0.05) {
      double lo = HUGE_VAL, hi = -HUGE_VAL;
      const double dx = 0.002;
      double prev = -3.5 + momentum_inflow<double>(CT, Y * Y * CT / 2, 3.5 * lh) / lh;
      for (double X = -3.5 + dx; X <= 0.5; X += dx) {
        const double g = X + momentum_inflow<double>(CT, Y * Y * CT / 2, -X * lh) / lh;
        if (g < prev) {
          lo = std::min(lo, X - dx);
          hi = std::max(hi, X);
        }
        prev = g;
      }
      if (Y <= 0.9001) {
        const double s = 1.0 - Y * Y / (kXM * kXM);
        const double xn = kZM + kHalfWidth * std::pow(s, 0.2), xx = kZM - kHalfWidth * std::pow(s, 1.5);
        EXPECT_NEAR(lo, xx, 0.03) << "CT " << CT << " Y " << Y;
        EXPECT_NEAR(hi, xn, 0.03) << "CT " << CT << " Y " << Y;
      } else if (Y >= 0.95) {
        EXPECT_EQ(lo, HUGE_VAL) << "CT " << CT << " Y " << Y << ": lost damping at " << lo << " .. " << hi;
      }
    }
  }
}

TEST(Inflow, VortexRingIncrementsScaleWithJohnsonsEdgewiseFactor) {
  // At the nodes N and X the total inflow is momentum theory's there plus Johnson's axial
  // increment (g_N, g_X less momentum theory's in axial flow) times (1 - (Y/V_xM)^6)^(1/2)
  // (NASA TP-2005-213477), below the library's fade near the nose ((Y/V_xM)^2 < kFadeFrom).
  using namespace vortex_ring_detail;
  const double CT = 0.004, lh = std::sqrt(CT / 2);
  const auto g_mom = [](double Y, double X) { return X + glauert_ratio<double>(Y * Y, X); };
  const auto g_axial = [](double X) { return X / 2 + std::sqrt(X * X / 4 + 1); };
  for (double Y : {0.0, 0.3, 0.5, 0.7, 0.8, 0.85}) {
    ASSERT_LT(Y * Y / (kXM * kXM), kFadeFrom);
    const double s = 1.0 - Y * Y / (kXM * kXM), a = std::sqrt(1.0 - std::pow(Y / kXM, 6));
    const double floor_one = kNoseFloor + 0.5 * ((1.0 - kNoseFloor) + std::hypot(1.0 - kNoseFloor, kNoseFloor));
    const double sm = s - kNoseFloor,
                 sf = (kNoseFloor + 0.5 * (sm + std::sqrt(sm * sm + kNoseFloor * kNoseFloor))) / floor_one;
    const double xn = kZM + kHalfWidth * std::pow(sf, 0.2), xx = kZM - kHalfWidth * std::pow(sf, 1.5);
    const double nodes[2][3] = {{xn, kZN, kGN}, {xx, kZX, kGX}};  // node, its axial position and g
    for (const auto& node : nodes) {
      const double X = node[0], g = X + momentum_inflow<double>(CT, Y * Y * CT / 2, -X * lh) / lh;
      EXPECT_NEAR(g, g_mom(Y, X) + a * (node[2] - g_axial(node[1])), 1e-9) << "Y " << Y << " X " << X;
    }
  }
}

TEST(Inflow, VortexRingInflowIncreasesWithThrust) {
  // The fixed point with the blade-element thrust is unique only if the momentum inflow
  // increases with C_T at fixed mu and mu_z: the exact derivative on a grid of the scaled
  // velocities over the whole vortex-ring model (and its edges) at two thrusts.
  using A = AutoDiff<1>;
  double worst = HUGE_VAL;
  for (double CT : {0.003, 0.008}) {
    const double lh = std::sqrt(CT / 2);
    for (double Y = 0.0; Y <= 1.3; Y += 0.01)
      for (double X = -3.0; X <= 0.0; X += 0.01) {
        const A l = momentum_inflow<A>(A(CT, Eigen::Matrix<double, 1, 1>::Ones()), A(Y * Y * lh * lh), A(-X * lh));
        worst = std::min(worst, l.derivatives()(0) * lh);  // d lambda / d C_T in units of 1 / lambda_h
        ASSERT_GT(l.derivatives()(0), 0.0) << "CT " << CT << " Y " << Y << " X " << X;
      }
  }
  EXPECT_GT(worst, 0.02);
}

TEST(Inflow, VortexRingInducedPowerAtTheHoverInducedDescentRate) {
  // Axial descent at V_d = v_h: Johnson's model as published (momentum theory plus his cubic
  // increment Delta(V_z + v) between N and X, matched to the values and slopes there)
  // gives g = V_z/v_h + v/v_h = 1.065, the induced power over T v_h; the model within 0.1 %.
  // (Leishman's fit to the measured induced velocity, 2nd ed. sec. 2.14, gives 0.966.)
  using namespace vortex_ring_detail;
  auto mom = [](double X) { return X / 2 + std::sqrt(X * X / 4 + 1); };            // g, normal working state
  auto mom_s = [](double X) { return 0.5 + X / (4 * std::sqrt(X * X / 4 + 1)); };  // dg/dX
  const double x0 = kZX, x1 = kZN, L = x1 - x0, t = (-1.0 - x0) / L;
  const double d0 = kGX - mom(x0), d1 = kGN - mom(x1), s0 = -mom_s(x0), s1 = -mom_s(x1);  // Delta, Delta'
  const double t2 = t * t, t3 = t2 * t;
  const double delta =
      d0 * (2 * t3 - 3 * t2 + 1) + L * s0 * (t3 - 2 * t2 + t) + d1 * (3 * t2 - 2 * t3) + L * s1 * (t3 - t2);
  const double g_johnson = mom(-1.0) + delta;
  EXPECT_NEAR(g_johnson, 1.065, 1e-3);
  for (double CT : {0.003, 0.008}) {
    const double lh = std::sqrt(CT / 2);
    const double g = -1.0 + momentum_inflow<double>(CT, 0.0, lh) / lh;
    EXPECT_NEAR(g, g_johnson, 1e-3 * g_johnson) << CT;
  }
}

TEST(Inflow, ThrustMonotonicInDescentAboveTheHoverInducedVelocity) {
  // At edgewise speeds above the hover induced velocity no vortex ring forms: at fixed
  // collective the thrust grows with the descent rate (the blade sees more angle of attack),
  // with no vortex-ring dip. mu from 1.2 lambda_h up, mu_z from hover to about 2 lambda_h.
  FixedCollective be;
  be.theta0 = 0.08;
  for (double mu : {0.08, 0.1, 0.15}) {
    be.mu2 = mu * mu;
    double prev = -1.0;
    int n = 0;
    for (double mu_z = 0.0; mu_z <= 0.12; mu_z += 0.0004) {
      be.mu_z = mu_z;
      const auto [CT, l] = solve_inflow<double>(be, be, be.mu2, mu_z, 0.004, "test");
      (void)l;
      ASSERT_GT(mu, std::sqrt(CT / 2)) << "the case must have mu > lambda_h";
      EXPECT_GT(CT, prev) << "mu = " << mu << ", mu_z = " << mu_z;
      prev = CT;
      ++n;
    }
    EXPECT_GT(n, 300);
  }
}

TEST(Inflow, AxialCurveIsJohnsonsModel) {
  // mu = 0: momentum theory down to V_zD = -0.2 v_h, Johnson's published points
  // g = V_z/v_h + v/v_h = 0.85 at -0.45 and 1.25 at -1.5 (both with dg/dX = 0), and the axial
  // curve (its windmill-brake branch) from V_zE = -2 v_h down.
  using namespace vortex_ring_detail;
  for (double CT : {0.003, 0.008}) {
    const double lh = std::sqrt(CT / 2);
    auto f = [&](double Xc) { return momentum_inflow<double>(CT, 0.0, -Xc * lh) / lh; };
    for (double Xc = 1.0; Xc >= kZD; Xc -= 0.01) EXPECT_NEAR(f(Xc), -Xc / 2 + std::sqrt(Xc * Xc / 4 + 1), 1e-12) << Xc;
    for (double Xc = kZE; Xc >= -4.0; Xc -= 0.01) EXPECT_NEAR(f(Xc), axial_inflow_ratio<double>(Xc), 1e-12) << Xc;
    EXPECT_NEAR(kZN + f(kZN), kGN, 1e-12);
    EXPECT_NEAR(kZX + f(kZX), kGX, 1e-12);
    const double h = 1e-6;
    EXPECT_NEAR(1.0 + (f(kZN + h) - f(kZN - h)) / (2 * h), 0.0, 1e-4);
    EXPECT_NEAR(1.0 + (f(kZX + h) - f(kZX - h)) / (2 * h), 0.0, 1e-4);
  }
}

TEST(Inflow, ThrustAndDerivativesContinuousIntoTheVortexRing) {
  // Sweep the descent rate at fixed edgewise speeds across the start of the vortex-ring
  // model (V_z = V_zD v_h) into the vortex ring. The coupled thrust moves by small
  // steps only; at the start (located by bisection) the exact AD derivatives
  // with respect to mu^2, mu_z and the collective are the same on both sides; and the AD
  // derivatives match central differences along the sweep.
  using A = AutoDiff<3>;
  FixedCollective be;
  const double lh_hover = 0.052;  // this collective's hover lambda_h (C_T ~ 0.0054)
  // C_T, its derivatives and the scaled climb rate e = -mu_z / lambda_h at mu_z (mu fixed).
  auto eval = [&](double mu, double mu_z, double& e) {
    FixedCollective c = be;
    c.mu2 = mu * mu;
    c.mu_z = mu_z;
    const A m2(c.mu2, Eigen::Vector3d(1, 0, 0)), mz(mu_z, Eigen::Vector3d(0, 1, 0)),
        th(c.theta0, Eigen::Vector3d(0, 0, 1));
    auto thrust_s = [&](const A& l) -> A {
      return A(c.sigma * c.a / 2) * (th * (A(1.0 / 3.0) + m2 / A(2.0)) + (mz - l) / A(2.0));
    };
    const A CT = solve_inflow<A>(c, thrust_s, m2, mz, 0.004, "test").first;
    e = -mu_z / std::sqrt(CT.value() / 2);
    return CT;
  };
  int ends = 0;
  for (double x : {0.2, 0.5, 0.75, 0.9, 0.98}) {
    const double mu = x * lh_hover;
    double prev_ct = 0.0, prev_e = HUGE_VAL, max_jump = 0.0;
    const int n = 4000;
    for (int k = 0; k <= n; ++k) {
      // up to mu_z/lambda_h ~ 1.3: short of the windmill branch's infinite slope at -2 on the axis
      const double mu_z = 0.08 * k / n;
      double e = 0.0;
      const A CT = eval(mu, mu_z, e);
      if (k > 0) max_jump = std::max(max_jump, std::abs(CT.value() - prev_ct));
      for (double edge : {vortex_ring_detail::kZD}) {
        if (k == 0 || (prev_e - edge) * (e - edge) > 0.0) continue;
        double lo = 0.08 * (k - 1) / n, hi = mu_z, el = 0.0;  // e falls with mu_z
        for (int it = 0; it < 60; ++it) {
          const double mid = 0.5 * (lo + hi);
          eval(mu, mid, el);
          (el > edge ? lo : hi) = mid;
        }
        const double d = 1e-10;
        const Eigen::Vector3d left = eval(mu, lo - d, el).derivatives(), right = eval(mu, hi + d, el).derivatives();
        EXPECT_LT((left - right).cwiseAbs().maxCoeff(), 1e-4 * std::max(1.0, left.cwiseAbs().maxCoeff()))
            << "x = " << x << ", edge e = " << edge << ": " << left.transpose() << " | " << right.transpose();
        ++ends;
      }
      if (k % 200 == 0) {  // AD against central differences in mu_z
        const double h = 1e-7;
        double ed = 0.0;
        const double fd = (eval(mu, mu_z + h, ed).value() - eval(mu, mu_z - h, ed).value()) / (2 * h);
        EXPECT_NEAR(CT.derivatives()[1], fd, 1e-5 * std::max(1.0, std::abs(fd))) << "x = " << x << ", mu_z = " << mu_z;
      }
      prev_ct = CT.value();
      prev_e = e;
    }
    // Step 2e-5 in mu_z: a continuous thrust moves by |dCT/dmu_z| (< 0.1) times the step.
    EXPECT_LT(max_jump, 5e-6) << "x = " << x;
  }
  EXPECT_GE(ends, 5);  // x = 0.2 and 0.5 cross both ends of the band, x = 0.75 the Glauert end
}

namespace {
// A rotor with the tail rotor's blade-element thrust (untwisted, no flapping) that counts
// the evaluations of its thrust: C_T = (sigma a / 2)[theta0 (1/3 + mu^2/2) + (mu_z - l)/2].
struct CountingRotor {
  double sigma = 0.15915494309189535, a = 5.0, theta0 = 0.0, mu2 = 0.0, mu_z = 0.0;
  mutable int evaluations = 0;
  template <class T>
  T operator()(const T& l) const {
    ++evaluations;
    return T(T(sigma * a / 2) * (T(theta0 * (1.0 / 3.0 + mu2 / 2.0)) + (T(mu_z) - l) / T(2.0)));
  }
  double thrust(double l) const { return sigma * a / 2 * (theta0 * (1.0 / 3.0 + mu2 / 2.0) + (mu_z - l) / 2.0); }
  std::pair<double, double> solve() const { return solve_inflow<double>(*this, *this, mu2, mu_z, 0.005, "test"); }
};
}  // namespace

TEST(Inflow, TailRotorAtNegativeThrustInAFastYawConverges) {
  // The case of issue 10/13: SimModHeli/Hover-v0 under random actions, tail rotor in a fast
  // yaw (r = -4.5 rad/s), theta0t = -0.45 deg. The thrust is negative and the flow comes
  // from the side the thrust points away from: the reversed rotor's vortex ring (mu_z at
  // 1.2 lambda_h of the reversed rotor). Newton's method alone cycled between C_T = -0.00056
  // and -0.00228 (the residual is S-shaped across the steep end of the vortex-ring curve)
  // and the bracket shrank by ~1e-5 per step: INFLOW_NOT_CONVERGED after 100 iterations.
  CountingRotor tr;
  tr.theta0 = -0.007794636975812182;
  tr.mu2 = 1.2748150195333112e-05;
  tr.mu_z = -0.03959186196159196;
  const auto [CT, l] = tr.solve();
  EXPECT_LT(CT, 0.0);
  EXPECT_NEAR(CT, tr.thrust(l), 1e-17);
  EXPECT_NEAR(l, momentum_inflow<double>(CT, tr.mu2, tr.mu_z), 1e-16);
  EXPECT_GT(-tr.mu_z / std::sqrt(-CT / 2), 1.0) << "the reversed rotor's vortex ring";
  EXPECT_LE(tr.evaluations, 30);
  // The exact derivative in theta0 against central differences.
  using A = AutoDiff<1>;
  const A th(tr.theta0, Eigen::Matrix<double, 1, 1>::Ones());
  auto thrust_s = [&](const A& lam) -> A {
    return A(tr.sigma * tr.a / 2) * (th * A(1.0 / 3.0 + tr.mu2 / 2.0) + (A(tr.mu_z) - lam) / A(2.0));
  };
  const A la = solve_inflow<A>(tr, thrust_s, A(tr.mu2), A(tr.mu_z), 0.005, "test").second;
  const double h = 1e-7;
  CountingRotor p = tr, m = tr;
  p.theta0 += h;
  m.theta0 -= h;
  const double fd = (p.solve().second - m.solve().second) / (2 * h);
  EXPECT_NEAR(la.value(), l, 1e-16);
  EXPECT_NEAR(la.derivatives()(0), fd, 1e-6 * std::abs(fd));
}

TEST(Inflow, ConvergesInEveryWorkingState) {
  // Collective from strongly negative to high, edgewise speed 0..0.4, normal velocity from
  // fast climb to fast descent (either thrust sign sees both: vortex ring and windmill brake
  // of the forward and of the reversed rotor): always the fixed point, in a bounded number
  // of evaluations (direct and nested iterations together).
  CountingRotor r;
  int worst = 0, n = 0;
  for (double theta0 = -0.4; theta0 <= 0.4001; theta0 += 0.02)
    for (double mu = 0.0; mu <= 0.4001; mu += 0.02)
      for (double mu_z = -0.2; mu_z <= 0.2001; mu_z += 0.004) {
        r.theta0 = theta0;
        r.mu2 = mu * mu;
        r.mu_z = mu_z;
        r.evaluations = 0;
        const auto [CT, l] = r.solve();
        ASSERT_NEAR(CT, r.thrust(l), 1e-15) << theta0 << " " << mu << " " << mu_z;
        ASSERT_NEAR(l, momentum_inflow<double>(CT, r.mu2, mu_z), 1e-13) << theta0 << " " << mu << " " << mu_z;
        worst = std::max(worst, r.evaluations);
        ++n;
      }
  EXPECT_EQ(n, 41 * 21 * 101);
  EXPECT_LE(worst, 100);
}

TEST(Inflow, SolutionContinuousThroughZeroThrust) {
  // The collective swept through zero thrust in climb, descent (vortex ring and windmill
  // brake on either side of C_T = 0) and forward flight: C_T and lambda0 move by small
  // steps, and the exact derivative matches central differences, at C_T = 0 too.
  using A = AutoDiff<1>;
  for (double mu : {0.0, 0.05}) {
    for (double mu_z : {-0.04, -0.01, 0.01, 0.04}) {
      CountingRotor r;
      r.mu2 = mu * mu;
      r.mu_z = mu_z;
      // The collective of zero thrust: theta0 (1/3 + mu^2/2) + mu_z/2 = 0 (no inflow then).
      const double theta_zero = -mu_z / 2 / (1.0 / 3.0 + r.mu2 / 2.0);
      double prev_ct = 0.0, prev_l = 0.0;
      for (int k = -200; k <= 200; ++k) {
        r.theta0 = theta_zero + 1e-4 * k;
        const auto [CT, l] = r.solve();
        if (k == 0) {
          EXPECT_NEAR(CT, 0.0, 1e-18);
          EXPECT_NEAR(l, 0.0, 1e-16);
        }
        if (k > -200) {
          EXPECT_LT(std::abs(CT - prev_ct), 2e-5) << mu << " " << mu_z << " " << k;
          EXPECT_LT(std::abs(l - prev_l), 2e-3) << mu << " " << mu_z << " " << k;
        }
        prev_ct = CT;
        prev_l = l;
        if (k % 20 == 0) {
          const A th(r.theta0, Eigen::Matrix<double, 1, 1>::Ones());
          auto thrust_s = [&](const A& lam) -> A {
            return A(r.sigma * r.a / 2) * (th * A(1.0 / 3.0 + r.mu2 / 2.0) + (A(r.mu_z) - lam) / A(2.0));
          };
          const auto [CTa, la] = solve_inflow<A>(r, thrust_s, A(r.mu2), A(r.mu_z), 0.005, "test");
          CountingRotor p = r, m = r;
          const double h = 1e-8;
          p.theta0 += h;
          m.theta0 -= h;
          const double fd_ct = (p.solve().first - m.solve().first) / (2 * h);
          const double fd_l = (p.solve().second - m.solve().second) / (2 * h);
          EXPECT_NEAR(CTa.derivatives()(0), fd_ct, 1e-6 * std::abs(fd_ct)) << mu << " " << mu_z << " " << k;
          EXPECT_NEAR(la.derivatives()(0), fd_l, 1e-6 * std::abs(fd_l)) << mu << " " << mu_z << " " << k;
        }
      }
    }
  }
}

TEST(Inflow, AxialCurveIsC1AtTheWindmillBrakeJoin) {
  // The axial curve meets the windmill-brake branch of momentum theory at Xc = -2.2 and the
  // vortex-ring curve at Xc = -2 with the value and the slope of each; it is monotone
  // between, and momentum theory's windmill-brake branch beyond.
  using A = AutoDiff<1>;
  auto x_and_slope = [](double Xc) {
    const A x = axial_inflow_ratio<A>(A(Xc, Eigen::Matrix<double, 1, 1>::Ones()));
    return std::make_pair(x.value(), x.derivatives()(0));
  };
  for (double join : {inflow_detail::kWindmillJoin, -2.0}) {
    const double d = 1e-9;
    const auto [xl, sl] = x_and_slope(join - d);
    const auto [xr, sr] = x_and_slope(join + d);
    EXPECT_NEAR(xl, xr, 1e-8) << join;
    EXPECT_NEAR(sl, sr, 1e-7 * std::abs(sl)) << join;
  }
  double prev = axial_inflow_ratio<double>(inflow_detail::kWindmillJoin);
  for (int k = 1; k <= 1000; ++k) {
    const double Xc = inflow_detail::kWindmillJoin + 0.2 * k / 1000;
    const auto [x, slope] = x_and_slope(Xc);
    EXPECT_GT(x, prev) << Xc;
    EXPECT_GT(slope, 0.0) << Xc;
    prev = x;
  }
  for (double Xc : {-2.2, -2.5, -3.0, -6.0})
    EXPECT_NEAR(axial_inflow_ratio<double>(Xc), -Xc / 2 - std::sqrt(Xc * Xc / 4 - 1), 1e-15) << Xc;
  // At the joins the derivatives of the coupled solution (axial descent) match central
  // differences from both sides.
  CountingRotor r;
  r.theta0 = 0.05;
  for (double Xc_target : {inflow_detail::kWindmillJoin, -2.0}) {
    // mu_z at which the solution sits on the join: bisection on Xc(mu_z) = -mu_z / lambda_h.
    auto Xc_at = [&](double mu_z) {
      CountingRotor c = r;
      c.mu_z = mu_z;
      return -mu_z / std::sqrt(c.solve().first / 2);
    };
    double lo = 0.005, hi = 0.2;
    for (int it = 0; it < 80; ++it) {
      const double mid = 0.5 * (lo + hi);
      (Xc_at(mid) > Xc_target ? lo : hi) = mid;
    }
    for (double side : {-1e-6, 1e-6}) {
      CountingRotor c = r;
      c.mu_z = lo + side;
      const A mz(c.mu_z, Eigen::Matrix<double, 1, 1>::Ones());
      auto thrust_s = [&](const A& lam) -> A {
        return A(c.sigma * c.a / 2) * (A(c.theta0 * (1.0 / 3.0)) + (mz - lam) / A(2.0));
      };
      const A la = solve_inflow<A>(c, thrust_s, A(0.0), mz, 0.005, "test").second;
      const double h = 1e-8;
      CountingRotor p = c, m = c;
      p.mu_z += h;
      m.mu_z -= h;
      const double fd = (p.solve().second - m.solve().second) / (2 * h);
      EXPECT_NEAR(la.derivatives()(0), fd, 1e-5 * std::abs(fd)) << Xc_target << " " << side;
    }
  }
}

TEST(Inflow, SafeguardedNewtonConvergesWherePlainNewtonCycles) {
  // Newton's method on r(x) = atan(x) from |x| > 1.39 diverges, and from x0 = 1.3917452
  // it cycles between x0 and -x0. The safeguarded iteration brackets the root and halves
  // the bracket when a step does not at least halve the step before last.
  for (double x0 : {1.3917452002707350, 3.0, -10.0, 100.0}) {
    inflow_detail::SafeguardedNewton newton(1e-2);
    double x = x0;
    int it = 0;
    for (; it < inflow_detail::kMaxIterations; ++it) {
      const double r = std::atan(x), d = 1.0 / (1.0 + x * x);
      if (std::abs(r) <= 1e-15) break;
      const double next = newton.next(x, r, d);
      if (newton.done(next, x, 1e-15, 1e-4)) {
        x = next;
        break;
      }
      x = next;
    }
    EXPECT_NEAR(x, 0.0, 1e-15) << x0;
    EXPECT_LT(it, 40) << x0;
  }
}

TEST(Inflow, SShapedResidualConverges) {
  // A tail rotor far in its windmill-brake state with edgewise flow (mu_z = 0.162, mu = 0.072,
  // flat collective): across the blend band the residual is S-shaped, and an unguarded
  // Newton iteration went back and forth across the root for 100 iterations. With the
  // rtsafe safeguard (inflow_detail::SafeguardedNewton) it converges.
  FixedCollective be;
  be.sigma = 2 * 0.05 / (M_PI * 0.17);
  be.a = 5.0;
  be.theta0 = 0.034215778660535094;
  be.mu_z = 0.1618229660047199;
  be.mu2 = std::pow(0.0716734024346167, 2);
  const auto [CT, l] = solve_inflow<double>(be, be, be.mu2, be.mu_z, 0.005, "test");
  EXPECT_NEAR(l, momentum_inflow<double>(CT, be.mu2, be.mu_z), 1e-13);
  EXPECT_NEAR(CT, be(l), 1e-15);
  EXPECT_GT(CT, 0.0145);  // the root between s = 0.125 and 0.130 (C_T = s^2)
  EXPECT_LT(CT, 0.0169);
}

TEST(Inflow, GlauertsThreeRootRegionLiesWhereTheModelDoesNotUseGlauert) {
  // In units of lambda_h, Glauert's equation l sqrt(x^2 + (l - z)^2) = 1 has three roots
  // inside its fold, bounded where dz/dl = 0 along the branch z(l_n) = 1/sqrt(x^2 + l_n^2) - l_n
  // (l_n = l - z < 0): |l_n| = (x^2 + l_n^2)^(3/2). The fold exists for x < (4/27)^(1/4) and
  // z above its cusp z = 1.755 there. The vortex-ring model uses Glauert's root only at
  // x > kDeepGlauertFrom = 0.70 or z <= -V_zX = 1.5, so never a branch Glauert cannot tell
  // apart (docs/model.md, section 6).
  const double x_cusp = std::pow(4.0 / 27.0, 0.25);
  EXPECT_NEAR(x_cusp, 0.6204, 1e-4);
  const double ln_cusp = -x_cusp / std::sqrt(2.0);
  const double z_cusp = 1.0 / std::sqrt(x_cusp * x_cusp + ln_cusp * ln_cusp) - ln_cusp;
  EXPECT_NEAR(z_cusp, 1.755, 1e-3);
  for (int i = 1; i < 2000; ++i) {
    const double x = x_cusp * i / 2000.0;
    // the two fold points: roots of g(l) = -l - (x^2 + l^2)^(3/2) on (-inf, 0), either side of -x/sqrt(2)
    auto g = [&](double l) { return -l - std::pow(x * x + l * l, 1.5); };
    for (auto [a, b] : {std::pair<double, double>{-x / std::sqrt(2.0), -1e-12}, {-3.0, -x / std::sqrt(2.0)}}) {
      if (g(a) * g(b) > 0.0) continue;
      for (int it = 0; it < 200; ++it) {
        const double m = 0.5 * (a + b);
        (g(m) * g(a) > 0.0 ? a : b) = m;
      }
      const double l = 0.5 * (a + b), z = 1.0 / std::sqrt(x * x + l * l) - l;
      EXPECT_GT(z, 1.75) << "x = " << x;
    }
  }
  EXPECT_LT(x_cusp, vortex_ring_detail::kDeepGlauertFrom);
  EXPECT_GT(z_cusp, -vortex_ring_detail::kZX);
}

// The main rotor's inflow iteration uses the blade-element thrust as an affine function of
// the inflow (MainRotor::thrust_inflow_coefficients, taken once per evaluation). That is
// exact only if the thrust is affine in (lambda0, lambda1c, lambda1s): check it against the
// full thrust at inflows far apart, for both flapping models, in hover, in forward flight,
// in climb and descent, with the rotor's rates and flapping (rates) nonzero.
TEST(Inflow, MainRotorThrustIsAffineInTheInflow) {
  const HelicopterParameters p = xcell60_parameters();
  for (const FlappingModel fl : {FlappingModel::Dynamic, FlappingModel::QuasiSteady}) {
    const MainRotor mr(p, fl);
    for (const double mu : {0.0, 0.04, 0.15}) {
      for (const double mz : {-0.03, 0.0, 0.02}) {
        MainRotorInput<double> in;
        mr.kinematics<double>(Eigen::Vector3d(mu * mr.tip_speed(), -0.3 * mu * mr.tip_speed(), mz * mr.tip_speed()),
                              Eigen::Vector3d(0.4, -0.3, 0.2), in);
        in.theta0 = 0.09;
        in.theta1c = -0.02;
        in.theta1s = 0.03;
        in.beta0 = 0.03;
        in.beta1c = -0.01;
        in.beta1s = 0.015;
        in.dbeta0 = 0.002;
        in.dbeta1c = -0.004;
        in.dbeta1s = 0.003;
        in.rho = 1.2;
        const Eigen::Vector4d c = mr.thrust_inflow_coefficients(in);
        for (const double l0 : {-0.05, 0.0, 0.03, 0.2}) {
          for (const double l1c : {-0.04, 0.0, 0.07}) {
            const double l1s = 0.5 * l1c - 0.02;
            const double ct = mr.thrust_at<double>(in, l0, l1c, l1s);
            const double affine = c[0] + c[1] * l0 + c[2] * l1c + c[3] * l1s;
            EXPECT_NEAR(affine, ct, 1e-14 * std::max(1.0, std::abs(c[1])))
                << "flapping " << int(fl) << " mu " << mu << " mu_z " << mz << " lambda " << l0 << ", " << l1c;
          }
        }
        // The inflow slope is blade-element theory's -sigma a / 4 (the U_P term).
        const double sigma = p.mr_blades * p.mr_chord / (M_PI * p.mr_radius);
        if (fl == FlappingModel::Dynamic) EXPECT_NEAR(c[1], -sigma * p.mr_lift_slope / 4.0, 1e-15);
      }
    }
  }
}

// Momentum theory's branches at a vanishing hover inflow (|Xc| = |V_c| / v_h huge, a
// near-zero thrust in a fast climb or descent): x ~ 1 / |Xc| with the slope -+1 / Xc^2, where
// the difference form -Xc/2 -+ sqrt(Xc^2/4 -+ 1) cancels to 0. A zero-thrust solve in
// descent (Inflow.SolutionContinuousThroughZeroThrust) converges into that corner.
TEST(Inflow, MomentumBranchesKeepTheirDigitsAtAVanishingHoverInflow) {
  using A = AutoDiff<1>;
  for (const double xc : {-2e8, -3e4, 5e4, 2e8}) {
    const double x = axial_inflow_ratio<double>(xc);
    const double big = std::abs(xc) / 2 + std::sqrt(xc * xc / 4 + (xc > 0 ? 1.0 : -1.0));  // the other root's size
    EXPECT_NEAR(x, 1.0 / big, 1e-15 / big) << xc;
    EXPECT_GT(x, 0.0);
    const A xa = axial_inflow_ratio<A>(A(xc, Eigen::Matrix<double, 1, 1>::Ones()));
    // d/dXc of 1 / (|Xc|/2 + sqrt(Xc^2/4 -+ 1)) = -(sgn Xc) x / (2 sqrt(Xc^2/4 -+ 1)).
    const double slope = -(xc > 0 ? 1.0 : -1.0) * x / 2.0 / std::sqrt(xc * xc / 4 + (xc > 0 ? 1.0 : -1.0));
    EXPECT_NEAR(xa.derivatives()(0), slope, 1e-12 * std::abs(slope)) << xc;
  }
}

// The wake skew's ratio k = lambda0 / (V + |lambda0 - mu_z|) and the slope that the inflow
// iteration's plain-double thrust uses (MainRotor::wake_skew_ratio): the slope against the
// AD derivative of the same function, in hover, forward flight, climb and descent, on both
// sides of lambda0 = mu_z (the kink of |lambda0 - mu_z|), and 0 with no flow at all.
TEST(Inflow, WakeSkewRatioSlopeMatchesAutoDiff) {
  using A = AutoDiff<1>;
  const Eigen::Matrix<double, 1, 1> one = Eigen::Matrix<double, 1, 1>::Ones();
  for (double mu2 : {0.0, 1e-4, 0.01, 0.09})
    for (double mz : {0.0, 0.03, -0.05})
      for (double l0 : {0.04, -0.02, 0.031, 0.029, 1e-6}) {
        if (mu2 == 0.0 && l0 == mz) continue;  // the kink in hover, where no slope exists
        double slope = -1.0;
        const double k = MainRotor::wake_skew_ratio<double>(l0, mu2, mz, &slope);
        const A ka = MainRotor::wake_skew_ratio<A>(A(l0, one), A(mu2), A(mz));
        EXPECT_DOUBLE_EQ(k, ka.value()) << mu2 << " " << mz << " " << l0;
        EXPECT_NEAR(slope, ka.derivatives()(0), 1e-12 * (1.0 + std::abs(slope))) << mu2 << " " << mz << " " << l0;
      }
  double slope = -1.0;
  EXPECT_EQ(MainRotor::wake_skew_ratio<double>(0.0, 0.0, 0.0, &slope), 0.0);
  EXPECT_EQ(slope, 0.0);
}

namespace {
// Glauert's root in units of lambda_h (f^2 (Y^2 + (X + f)^2) = 1, C_T = 2) by plain bisection
// on [0, max(-X, 0) + 1], the reference of the starts below; only where the root is unique.
double glauert_by_bisection(double Y2, double X) {
  double lo = 0.0, hi = std::max(-X, 0.0) + 1.0;
  for (int it = 0; it < 200 && hi - lo > 0.0; ++it) {
    const double m = 0.5 * (lo + hi);
    if (m == lo || m == hi) break;
    (m * m * (Y2 + (X + m) * (X + m)) < 1.0 ? lo : hi) = m;
  }
  return 0.5 * (lo + hi);
}
// The grid of the starts' tests, in units of lambda_h: the vortex ring and the turbulent wake
// (Y < 1.25, -3 < X < -0.2), the windmill brake (X < -2), forward flight (Y up to 8), climb;
// without Glauert's three-root fold (Y < 0.62 and X < -1.75), where the model does not use it.
template <class F>
void for_each_glauert_point(F&& f) {
  for (int i = 0; i <= 40; ++i)
    for (int j = 0; j <= 60; ++j) {
      const double Y = i <= 25 ? 1.25 * i / 25.0 : 1.25 + (8.0 - 1.25) * (i - 25) / 15.0, X = -4.0 + 6.0 * j / 60.0;
      if (Y < 0.62 && X < -1.75) continue;
      f(Y, X);
    }
}
}  // namespace

TEST(Inflow, GlauertStartsConvergeToTheRootInFewEvaluations) {
  // glauert_inflow's cold start (glauert_inflow's own) and warm starts (a nearby root, or its
  // first-order Taylor estimate, as momentum_inflow's warm starts give) all find the same
  // root as bisection, to rounding level, with Halley's iteration in a few evaluations.
  int worst_cold = 0, worst_warm = 0;
  for_each_glauert_point([&](double Y, double X) {
    const double ref = glauert_by_bisection(Y * Y, X);
    int n = 0;
    const double cold = glauert_inflow(2.0, Y * Y, -X, 0.0, &n).first;
    ASSERT_NEAR(cold, ref, 1e-13 * ref) << "Y = " << Y << ", X = " << X;
    worst_cold = std::max(worst_cold, n);
    for (double rel : {1e-2, -1e-3, 1e-6}) {
      const double warm = glauert_inflow(2.0, Y * Y, -X, ref * (1.0 + rel), &n).first;
      ASSERT_NEAR(warm, ref, 1e-13 * ref) << "Y = " << Y << ", X = " << X << ", start error " << rel;
      worst_warm = std::max(worst_warm, n);
    }
    // The Taylor estimate from the root at a point 1e-3 away in Y^2 and X.
    inflow_detail::GlauertWarmStart w;
    w.store(Y * Y + 1e-3, X - 1e-3, glauert_by_bisection(Y * Y + 1e-3, X - 1e-3));
    const double taylor = glauert_inflow(2.0, Y * Y, -X, w.start(Y * Y, X), &n).first;
    ASSERT_NEAR(taylor, ref, 1e-13 * ref) << "Y = " << Y << ", X = " << X;
    EXPECT_LE(n, 3) << "Y = " << Y << ", X = " << X;
  });
  EXPECT_LE(worst_cold, 8);
  EXPECT_LE(worst_warm, 5);
  // A start outside the bracket (0, max(mu_z, 0) + lambda_h) is not used.
  int n = 0;
  EXPECT_NEAR(glauert_inflow(2.0, 0.0, 0.0, 5.0, &n).first, 1.0, 1e-15);
  EXPECT_NEAR(glauert_inflow(2.0, 0.0, 0.0, -1.0, &n).first, 1.0, 1e-15);
}

TEST(Inflow, WarmStartsLeaveTheInflowUnchanged) {
  // momentum_inflow with warm starts left by a call at a nearby thrust (as in the nested
  // iteration) against the cold call: values and AD slopes to rounding level, over the
  // vortex ring, the windmill brake, forward flight and climb.
  using A = AutoDiff<1>;
  const double CT = 0.006, lh = std::sqrt(CT / 2.0);
  for_each_glauert_point([&](double Y, double X) {
    const double mu2 = Y * Y * lh * lh, mu_z = -X * lh;
    const double cold = momentum_inflow<double>(CT, mu2, mu_z);
    const A cold_ad = momentum_inflow<A>(A(CT, Eigen::Matrix<double, 1, 1>::Ones()), A(mu2), A(mu_z));
    for (double rel : {3e-2, 1e-5}) {
      inflow_detail::InflowWarmStarts warm;
      momentum_inflow<double>(CT * (1.0 + rel), mu2, mu_z, &warm);
      const double l = momentum_inflow<double>(CT, mu2, mu_z, &warm);
      ASSERT_NEAR(l, cold, 1e-13 * std::abs(cold)) << "Y = " << Y << ", X = " << X << ", rel " << rel;
      const A la = momentum_inflow<A>(A(CT, Eigen::Matrix<double, 1, 1>::Ones()), A(mu2), A(mu_z), &warm);
      ASSERT_NEAR(la.value(), cold, 1e-13 * std::abs(cold)) << "Y = " << Y << ", X = " << X;
      ASSERT_NEAR(la.derivatives()(0), cold_ad.derivatives()(0), 1e-10 * std::abs(cold_ad.derivatives()(0)))
          << "Y = " << Y << ", X = " << X;
    }
  });
}

TEST(Inflow, CoupledSolveInTheVortexRingMatchesBisectionInFewIterations) {
  // solve_inflow (the direct iteration, then the nested one from the direct root's C_T with
  // warm starts, ending on a converged Newton step) against bisection on the fixed point
  // C_T = C_T,bem(momentum_inflow(C_T)) with cold calls, whose residual increases with C_T;
  // affine blade-element thrusts of a main and a tail rotor, over the vortex ring, the
  // turbulent wake and forward flight. The evaluations are bounded.
  using A = AutoDiff<1>;
  int worst_direct = 0, worst_nested = 0, nested_cases = 0, nested_total = 0;
  for (double b : {0.085, 0.2})
    for (double mu : {0.0, 0.003, 0.01, 0.02, 0.04, 0.06, 0.1})
      for (int k = 0; k <= 40; ++k) {
        const double a = 0.0107, mz = -0.02 + 0.004 * k;
        auto tv = [&](const A& l) -> A {
          A t(a - b * l.value());
          t.derivatives() = -b * l.derivatives();
          return t;
        };
        auto ts = [&](const double& l) -> double { return a - b * l; };
        SolveInflowStats st;
        const auto [CT, l] = solve_inflow<double>(tv, ts, mu * mu, mz, 0.006, "test", &st);
        double lo = 1e-6, hi = 2.0 * a;  // the residual CT - thrust(lambda0(CT)) changes sign in between
        for (int it = 0; it < 200; ++it) {
          const double m = 0.5 * (lo + hi);
          if (m == lo || m == hi) break;
          (m - ts(momentum_inflow<double>(m, mu * mu, mz)) < 0.0 ? lo : hi) = m;
        }
        const double CTref = 0.5 * (lo + hi), lref = momentum_inflow<double>(CTref, mu * mu, mz);
        ASSERT_NEAR(CT, CTref, 1e-12 * CTref) << "b " << b << " mu " << mu << " mu_z " << mz;
        ASSERT_NEAR(l, lref, 1e-12 * std::abs(lref)) << "b " << b << " mu " << mu << " mu_z " << mz;
        worst_direct = std::max(worst_direct, st.direct);
        worst_nested = std::max(worst_nested, st.nested);
        nested_cases += st.nested > 0;
        nested_total += st.nested;
      }
  std::printf("nested iteration: %d cases, %.2f evaluations on average, at most %d; direct at most %d\n", nested_cases,
              double(nested_total) / nested_cases, worst_nested, worst_direct);
  EXPECT_GT(nested_cases, 50);  // the grid reaches into the vortex ring
  EXPECT_LE(worst_direct, 12);
  EXPECT_LE(worst_nested, 10);
  EXPECT_LE(double(nested_total) / nested_cases, 4.0);  // 3.8 with the curvature-corrected steps
}

TEST(Inflow, HandSlopeMatchesAutoDiffAndCentralDifference) {
  // momentum_inflow in inflow_detail::Slope (plain doubles, the implicit-function slopes of
  // its Glauert roots, the nested iteration's scalar) against AutoDiff<1> and a central
  // difference of the double model, along C_T and along mu_z, over the vortex ring, the
  // turbulent wake, the windmill brake, climb and forward flight; cold and with warm starts.
  // Its value is the double model's.
  using A = AutoDiff<1>;
  using D = inflow_detail::Slope;
  const Eigen::Matrix<double, 1, 1> one = Eigen::Matrix<double, 1, 1>::Ones();
  const double CT = 0.006, lh = std::sqrt(CT / 2.0);
  int ring_points = 0;
  double worst_ad = 0.0, worst_fd = 0.0;
  for_each_glauert_point([&](double Y, double X) {
    const double mu2 = Y * Y * lh * lh, mu_z = -X * lh;
    ring_points += vortex_ring_applies(mu2, mu_z, lh * lh);
    const double l = momentum_inflow<double>(CT, mu2, mu_z);
    for (int dir = 0; dir < 2; ++dir) {
      const D ls =
          dir == 0 ? momentum_inflow<D>(D(CT, 1.0), D(mu2), D(mu_z)) : momentum_inflow<D>(D(CT), D(mu2), D(mu_z, 1.0));
      const A la =
          dir == 0 ? momentum_inflow<A>(A(CT, one), A(mu2), A(mu_z)) : momentum_inflow<A>(A(CT), A(mu2), A(mu_z, one));
      ASSERT_NEAR(ls.v, l, 2e-16 * std::abs(l)) << "Y = " << Y << ", X = " << X;
      const double ad = la.derivatives()(0);
      const double h = 1e-5 * (dir == 0 ? CT : lh);
      const double fd =
          dir == 0
              ? (momentum_inflow<double>(CT + h, mu2, mu_z) - momentum_inflow<double>(CT - h, mu2, mu_z)) / (2 * h)
              : (momentum_inflow<double>(CT, mu2, mu_z + h) - momentum_inflow<double>(CT, mu2, mu_z - h)) / (2 * h);
      worst_ad = std::max(worst_ad, std::abs(ls.d - ad) / std::abs(ad));
      worst_fd = std::max(worst_fd, std::abs(ls.d - fd) / (std::abs(ad) + 1e-3));
      ASSERT_NEAR(ls.d, ad, 1e-12 * std::abs(ad)) << "Y = " << Y << ", X = " << X << ", direction " << dir;
      // The difference straddles the model's C1 joins (a jump of the curvature): O(h) there.
      ASSERT_NEAR(ls.d, fd, 1e-4 * std::abs(ad) + 1e-9) << "Y = " << Y << ", X = " << X << ", direction " << dir;
    }
    // Warm starts left by a nearby thrust (as in the nested iteration) change neither.
    inflow_detail::InflowWarmStarts warm;
    momentum_inflow<D>(D(CT * 1.01, 1.0), D(mu2), D(mu_z), &warm);
    const D lw = momentum_inflow<D>(D(CT, 1.0), D(mu2), D(mu_z), &warm);
    const double ad = momentum_inflow<A>(A(CT, one), A(mu2), A(mu_z)).derivatives()(0);
    ASSERT_NEAR(lw.v, l, 1e-13 * std::abs(l)) << "Y = " << Y << ", X = " << X;
    ASSERT_NEAR(lw.d, ad, 1e-10 * std::abs(ad)) << "Y = " << Y << ", X = " << X;
  });
  EXPECT_GT(ring_points, 300);  // the grid covers the vortex-ring model
  std::printf("hand slope vs AD: %.1e, vs central difference: %.1e (relative)\n", worst_ad, worst_fd);
}

TEST(Inflow, CurvatureCorrectedNewtonSavesSteps) {
  // BasicSafeguardedNewton<true> (the nested iteration's) on r(x) = exp(x) - 2 and on
  // x^3 + x - 3: the same root as Newton's steps, in fewer iterations.
  auto run = [](auto newton, auto r, auto d, double x) {
    int n = 0;
    for (; n < inflow_detail::kMaxIterations; ++n) {
      const double next = newton.next(x, r(x), d(x));
      const bool done = newton.done(next, x, 1e-15, 1e-4);
      x = next;
      if (done) break;
    }
    return std::make_pair(x, n);
  };
  auto r1 = [](double x) { return std::exp(x) - 2.0; };
  auto d1 = [](double x) { return std::exp(x); };
  auto r2 = [](double x) { return x * x * x + x - 3.0; };
  auto d2 = [](double x) { return 3.0 * x * x + 1.0; };
  for (double x0 : {0.0, 2.0}) {
    const auto [xn, nn] = run(inflow_detail::BasicSafeguardedNewton<false>(1e-2), r1, d1, x0);
    const auto [xc, nc] = run(inflow_detail::BasicSafeguardedNewton<true>(1e-2), r1, d1, x0);
    EXPECT_NEAR(xc, std::log(2.0), 1e-15);
    EXPECT_NEAR(xn, std::log(2.0), 1e-15);
    EXPECT_LT(nc, nn) << x0;
    const auto [yn, mn] = run(inflow_detail::BasicSafeguardedNewton<false>(1e-2), r2, d2, x0);
    const auto [yc, mc] = run(inflow_detail::BasicSafeguardedNewton<true>(1e-2), r2, d2, x0);
    EXPECT_NEAR(yc, yn, 1e-15);
    EXPECT_NEAR(r2(yc), 0.0, 1e-14);
    EXPECT_LE(mc, mn) << x0;
  }
}

TEST(Inflow, QuasiSteadyThrustInvertsTheMomentumInflow) {
  // quasi_steady_thrust is momentum_inflow's inverse in the thrust: on Glauert's branch by
  // its closed form, elsewhere (descent through the vortex ring, where momentum_inflow
  // blends) by the Newton iteration on the residual's slope in plain doubles. Its AD
  // derivatives (the iteration's root refined by one Newton step in the AD type) are
  // checked through the model's Jacobian (JacobianMatchesCentralDifferences, a descent
  // through the blend, test_dynamic_inflow.cpp).
  const double mu2 = 0.0004;
  int off_branch = 0;
  for (double mu_z : {0.02, -0.005, -0.02, -0.035, -0.05, -0.08}) {
    for (double ct : {0.002, 0.004, 0.006}) {
      const double lambda = momentum_inflow<double>(ct, mu2, mu_z);
      EXPECT_NEAR(quasi_steady_thrust<double>(lambda, mu2, mu_z), ct, 1e-10 * ct) << "mu_z " << mu_z << ", C_T " << ct;
      if (std::abs(inflow_detail::momentum_thrust<double>(lambda, mu2, mu_z) - ct) > 1e-6 * ct) ++off_branch;
    }
  }
  EXPECT_GT(off_branch, 0) << "no case left Glauert's branch: the iteration was not exercised";
}
