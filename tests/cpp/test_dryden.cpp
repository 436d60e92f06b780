// Dryden turbulence in C++: the random stream, the exact discretisation of the forming
// filters, and the statistics of the samples (variances, the longitudinal and lateral
// correlation functions of MIL-F-8785C), reproducibility, and the checks of bad input.
#include <gtest/gtest.h>

#include <simmodheli/components/dryden.hpp>

#include <cmath>
#include <string>

using namespace simmodheli;

namespace {

double autocorrelation(const Eigen::RowVectorXd& x, Eigen::Index lag) {
  const Eigen::RowVectorXd c = x.array() - x.mean();
  const Eigen::Index n = c.size() - lag;
  return c.head(n).dot(c.tail(n)) / c.squaredNorm();
}

}  // namespace

TEST(NormalRandom, KnownStreamAndMoments) {
  // xoshiro256** seeded through splitmix64 from 0 (the reference algorithms' output).
  NormalRandom a(0);
  EXPECT_EQ(a.next_u64(), 0x99ec5f36cb75f2b4ULL);
  EXPECT_EQ(a.next_u64(), 0xbf6e1f784956452aULL);
  EXPECT_EQ(a.next_u64(), 0x1a5f849d4933e6e0ULL);
  NormalRandom b(42), c(42), d(43);
  double sum = 0.0, sum2 = 0.0, sum4 = 0.0, diff = 0.0;
  const int n = 400000;
  for (int i = 0; i < n; ++i) {
    const double x = b();
    EXPECT_EQ(x, c());
    diff += std::abs(x - d());
    sum += x;
    sum2 += x * x;
    sum4 += x * x * x * x;
  }
  EXPECT_NEAR(sum / n, 0.0, 5.0 / std::sqrt(n));
  EXPECT_NEAR(sum2 / n, 1.0, 0.01);
  EXPECT_NEAR(sum4 / n, 3.0, 0.05);  // the normal's kurtosis
  EXPECT_GT(diff / n, 0.5);          // another seed, another stream
  for (int i = 0; i < 1000; ++i) {
    const double u = b.uniform();
    EXPECT_TRUE(u >= 0.0 && u < 1.0);
  }
}

TEST(Dryden, ExactDiscretisationOfTheLongitudinalFilter) {
  DrydenParameters p;
  p.airspeed = 4.0;
  p.length = Eigen::Vector3d(60.0, 60.0, 20.0);
  const double T = 0.02;
  DrydenTurbulence d(p, T);
  const auto& u = d.axis(0);
  const double F = std::exp(-T * p.airspeed / p.length[0]);
  EXPECT_EQ(u.order, 1);
  EXPECT_NEAR(u.F(0, 0), F, 1e-14);
  // Unit stationary variance of C x, conserved by each step: C^2 (P0^2) = 1, C^2 (F^2 P0^2 + L^2) = 1.
  EXPECT_NEAR(std::pow(u.C[0] * u.P0(0, 0), 2), 1.0, 1e-12);
  EXPECT_NEAR(std::pow(u.C[0], 2) * (F * F * std::pow(u.P0(0, 0), 2) + std::pow(u.L(0, 0), 2)), 1.0, 1e-12);
  // The second-order axes: the stationary covariance is invariant under the step.
  for (int a = 1; a < 3; ++a) {
    const auto& ax = d.axis(a);
    EXPECT_EQ(ax.order, 2);
    const Eigen::Matrix2d P = ax.P0 * ax.P0.transpose();
    const Eigen::Matrix2d next = ax.F * P * ax.F.transpose() + ax.L * ax.L.transpose();
    EXPECT_NEAR((next - P).norm(), 0.0, 1e-10 * P.norm());
    EXPECT_NEAR(ax.C * P * ax.C.transpose(), 1.0, 1e-10);
    // exp(A T) of the double pole at -1/tau: e^{-T/tau} (1 + T/tau) in the corner.
    const double tau = p.length[a] / p.airspeed;
    EXPECT_NEAR(ax.F(0, 0), std::exp(-T / tau) * (1.0 + T / tau), 1e-13);
  }
}

TEST(Dryden, StatisticsOfTheSamples) {
  DrydenParameters p;
  p.airspeed = 5.0;
  p.sigma = Eigen::Vector3d(1.0, 0.8, 0.5);
  p.length = Eigen::Vector3d(50.0, 50.0, 20.0);
  const double T = 0.02;
  const Eigen::Index n = 1000000;  // 20000 s: 2000 correlation times of u
  const Eigen::MatrixXd w = DrydenTurbulence(p, T).sample(n, 1);
  ASSERT_EQ(w.rows(), 3);
  ASSERT_EQ(w.cols(), n);
  for (int a = 0; a < 3; ++a) {
    const Eigen::RowVectorXd x = w.row(a).array() - w.row(a).mean();
    EXPECT_NEAR(std::sqrt(x.squaredNorm() / n), p.sigma[a], 0.06 * p.sigma[a]) << "axis " << a;
  }
  // MIL-F-8785C's correlation functions at the separation xi = V t:
  // longitudinal exp(-xi / L), lateral and vertical (1 - xi / (2 L)) exp(-xi / L).
  for (double lag_s : {0.5, 2.0, 6.0}) {
    const Eigen::Index lag = static_cast<Eigen::Index>(std::lround(lag_s / T));
    const double xi_u = p.airspeed * lag_s / p.length[0];
    EXPECT_NEAR(autocorrelation(w.row(0), lag), std::exp(-xi_u), 0.05) << "u, lag " << lag_s;
    for (int a = 1; a < 3; ++a) {
      const double xi = p.airspeed * lag_s / p.length[a];
      EXPECT_NEAR(autocorrelation(w.row(a), lag), (1.0 - xi / 2.0) * std::exp(-xi), 0.05)
          << "axis " << a << ", lag " << lag_s;
    }
  }
}

TEST(Dryden, StationaryFromTheFirstSampleReproducibleAndRotated) {
  DrydenParameters p;
  p.airspeed = 3.0;
  p.sigma = Eigen::Vector3d(1.2, 0.0, 0.4);
  p.track = 0.5;
  p.mean_ned = Eigen::Vector3d(1.0, -2.0, 0.1);
  const DrydenTurbulence d(p, 0.02);
  // The first sample over many seeds: the stationary variance, not a start at rest.
  double s_n = 0.0, s_e = 0.0;
  const int m = 20000;
  for (int seed = 0; seed < m; ++seed) {
    const Eigen::MatrixXd w = d.sample(1, static_cast<std::uint64_t>(seed));
    s_n += std::pow(w(0, 0) - p.mean_ned[0], 2);
    s_e += std::pow(w(1, 0) - p.mean_ned[1], 2);
  }
  // Only u is turbulent (sigma_v = 0): along the track, north cos 0.5, east sin 0.5.
  EXPECT_NEAR(std::sqrt(s_n / m), 1.2 * std::cos(0.5), 0.03);
  EXPECT_NEAR(std::sqrt(s_e / m), 1.2 * std::sin(0.5), 0.03);
  const Eigen::MatrixXd a = d.sample(100, 7), b = d.sample(100, 7), c = d.sample(100, 8);
  EXPECT_EQ(a, b);
  EXPECT_GT((a - c).cwiseAbs().maxCoeff(), 1e-3);
  // The seeded stream is the filter of that stream's normals.
  NormalRandom rng(7);
  Eigen::VectorXd initial(DrydenTurbulence::kStates);
  for (int i = 0; i < initial.size(); ++i) initial[i] = rng();
  Eigen::MatrixXd innovations(DrydenTurbulence::kStates, 99);
  for (Eigen::Index k = 0; k < innovations.cols(); ++k)
    for (int i = 0; i < innovations.rows(); ++i) innovations(i, k) = rng();
  EXPECT_EQ(d.filter(initial, innovations), a);
  EXPECT_EQ(d.sample(0, 1).cols(), 0);
}

TEST(Dryden, LowAltitudeScalesAndBadInput) {
  const DrydenParameters p = DrydenParameters::low_altitude(2.0, 10.0, 5.0);
  const double h = 10.0 / 0.3048, dd = 0.177 + 0.000823 * h;
  EXPECT_NEAR(p.length[2], 10.0, 1e-12);
  EXPECT_NEAR(p.length[0], h / std::pow(dd, 1.2) * 0.3048, 1e-9);
  EXPECT_NEAR(p.sigma[2], 0.5, 1e-12);
  EXPECT_NEAR(p.sigma[0], 0.5 / std::pow(dd, 0.4), 1e-12);
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  EXPECT_NE(message([] { DrydenParameters::low_altitude(2.0, 1.0); }).find("altitude = 1"), std::string::npos);
  DrydenParameters q;
  q.airspeed = 0.0;
  EXPECT_NE(message([&] { DrydenTurbulence(q, 0.02); }).find("airspeed = 0"), std::string::npos);
  q.airspeed = 2.0;
  q.length[1] = -1.0;
  EXPECT_NE(message([&] { DrydenTurbulence(q, 0.02); }).find("length[1] (v) = -1"), std::string::npos);
  q.length[1] = 10.0;
  EXPECT_NE(message([&] { DrydenTurbulence(q, 0.0); }).find("sample_time = 0"), std::string::npos);
  const DrydenTurbulence d(q, 0.02);
  EXPECT_NE(message([&] { d.filter(Eigen::VectorXd::Zero(4), Eigen::MatrixXd::Zero(5, 3)); }).find("expected 5, got 4"),
            std::string::npos);
}
