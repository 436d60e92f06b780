// The matrix-vector kernels of the exponential integrators (numerics/matvec.hpp): each
// available kernel against a long-double sum and against Eigen's product, within the
// a-priori bound of a dot product's rounding, over sizes around the vector widths and
// block sizes; the masked last rows never write beyond y; a result independent of the
// data's alignment; and a helicopter run with the portable kernel forced against the
// dispatched one.
#include <gtest/gtest.h>

#include <simmodheli/analysis/trim.hpp>
#include <simmodheli/numerics/matvec.hpp>
#include <simmodheli/simulation/accuracy.hpp>
#include <simmodheli/simulation/simulation.hpp>

#include <Eigen/Core>

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <vector>

using namespace simmodheli;

namespace {

std::vector<MatvecKernel> available_kernels() {
  std::vector<MatvecKernel> out;
  for (MatvecKernel k : {MatvecKernel::Portable, MatvecKernel::Avx2Fma})
    if (matvec_kernel_available(k)) out.push_back(k);
  return out;
}

// Restores the process's kernel after a test that forces one.
struct KernelGuard {
  MatvecKernel saved = matvec_kernel();
  ~KernelGuard() { set_matvec_kernel(saved); }
};

}  // namespace

TEST(Matvec, EachKernelWithinTheRoundingBoundOfTheSum) {
  ASSERT_TRUE(matvec_kernel_available(MatvecKernel::Portable));
  std::mt19937 gen(11);
  std::normal_distribution<double> g;
  const double eps = std::numeric_limits<double>::epsilon();
  for (MatvecKernel kernel : available_kernels()) {
    for (int n : {1, 2, 3, 4, 5, 7, 8, 9, 12, 15, 16, 17, 21, 22, 23, 24, 25, 28, 31, 47, 48, 49, 50}) {
      for (int count = 1; count <= 4; ++count) {
        for (int mode = 0; mode < 3; ++mode) {  // c null, c separate, c = y
          for (double sign : {1.0, -1.0}) {
            std::vector<Eigen::MatrixXd> A(count);
            std::vector<Eigen::VectorXd> x(count);
            std::vector<MatvecTerm> terms;
            for (int k = 0; k < count; ++k) {
              A[k].resize(n, n);
              x[k].resize(n);
              for (Eigen::Index i = 0; i < A[k].size(); ++i) A[k].data()[i] = g(gen);
              for (Eigen::Index i = 0; i < n; ++i) x[k][i] = g(gen) * std::exp2(i % 7 - 3);
              terms.push_back({A[k].data(), x[k].data()});
            }
            Eigen::VectorXd c = Eigen::VectorXd::NullaryExpr(n, [&] { return g(gen); });
            Eigen::VectorXd y = mode == 2 ? c : Eigen::VectorXd::Constant(n, 99.0);
            const double* cp = mode == 0 ? nullptr : mode == 1 ? c.data() : y.data();
            matvec_sum_with(kernel, n, terms.data(), terms.size(), cp, sign, y.data());
            // Eigen's product, and the sum in long double with the sum of magnitudes for the bound
            // |error| <= (count n + 1) eps sum |terms| of a recursive sum (and twice that between two sums).
            Eigen::VectorXd eig = mode == 0 ? Eigen::VectorXd::Zero(n) : c;
            for (int k = 0; k < count; ++k) eig.noalias() += sign * (A[k] * x[k]);
            for (int i = 0; i < n; ++i) {
              long double exact = mode == 0 ? 0.0L : c[i];
              double mag = mode == 0 ? 0.0 : std::abs(c[i]);
              for (int k = 0; k < count; ++k)
                for (int j = 0; j < n; ++j) {
                  exact += sign * static_cast<long double>(A[k](i, j)) * x[k][j];
                  mag += std::abs(A[k](i, j) * x[k][j]);
                }
              const double bound = (count * n + 1) * eps * mag;
              ASSERT_LE(std::abs(static_cast<double>(y[i] - exact)), bound)
                  << matvec_kernel_name(kernel) << " n " << n << " terms " << count << " mode " << mode << " row " << i;
              ASSERT_LE(std::abs(y[i] - eig[i]), 2.0 * bound)
                  << matvec_kernel_name(kernel) << " n " << n << " terms " << count << " mode " << mode << " row " << i;
            }
          }
        }
      }
    }
  }
}

TEST(Matvec, WritesOnlyTheRowsOfYAndIgnoresAlignment) {
  std::mt19937 gen(3);
  std::normal_distribution<double> g;
  for (MatvecKernel kernel : available_kernels()) {
    for (int n : {1, 3, 6, 22, 26, 30}) {
      // The same numbers at two offsets (one double apart) in buffers with NaN sentinels after y.
      std::vector<double> a0(n * n), x0(n), c0(n);
      for (double& v : a0) v = g(gen);
      for (double& v : x0) v = g(gen);
      for (double& v : c0) v = g(gen);
      std::vector<std::vector<double>> results;
      for (int offset : {0, 1}) {
        std::vector<double> a(offset + n * n), x(offset + n), c(offset + n), y(offset + n + 8, std::nan(""));
        std::memcpy(a.data() + offset, a0.data(), sizeof(double) * n * n);
        std::memcpy(x.data() + offset, x0.data(), sizeof(double) * n);
        std::memcpy(c.data() + offset, c0.data(), sizeof(double) * n);
        const MatvecTerm term{a.data() + offset, x.data() + offset};
        matvec_sum_with(kernel, n, &term, 1, c.data() + offset, -1.0, y.data() + offset);
        for (int i = n; i < n + 8; ++i)
          ASSERT_TRUE(std::isnan(y[offset + i])) << matvec_kernel_name(kernel) << " wrote row " << i << " of " << n;
        results.emplace_back(y.begin() + offset, y.begin() + offset + n);
      }
      EXPECT_EQ(std::memcmp(results[0].data(), results[1].data(), sizeof(double) * n), 0)
          << matvec_kernel_name(kernel) << " n " << n;
    }
  }
}

TEST(Matvec, UnavailableKernelIsRefused) {
  KernelGuard guard;
  EXPECT_TRUE(matvec_kernel_available(matvec_kernel()));
  if (matvec_kernel_available(MatvecKernel::Avx2Fma)) GTEST_SKIP() << "this processor runs both kernels";
  EXPECT_THROW(set_matvec_kernel(MatvecKernel::Avx2Fma), std::invalid_argument);
  double a = 1.0, x = 1.0, y = 0.0;
  const MatvecTerm term{&a, &x};
  EXPECT_THROW(matvec_sum_with(MatvecKernel::Avx2Fma, 1, &term, 1, nullptr, 1.0, &y), std::invalid_argument);
}

TEST(Matvec, PortableKernelForcedGivesTheSameFlightToRounding) {
  // The adaptive ETDRK4 ("balanced") for 2 s of hover after a collective step, with each
  // available kernel: the same states to a small multiple of rounding (the fused multiply-adds
  // round differently; the step sizes and L are taken at the same places).
  KernelGuard guard;
  const auto heli = std::make_shared<const Helicopter>(HelicopterParameters{}, ModelOptions{});
  const TrimResult hover = trim(*heli, TrimCondition{});
  ASSERT_TRUE(hover.success) << hover.message;
  const IntegratorOptions o = accuracy_preset(*heli, Accuracy::Balanced).options;
  std::vector<Eigen::VectorXd> finals;
  for (MatvecKernel kernel : available_kernels()) {
    set_matvec_kernel(kernel);
    Simulator sim(heli, hover.x, 0.0, o, InputChange::Continue);
    Eigen::VectorXd u = hover.u;
    u[0] += 0.02;
    for (int k = 1; k <= 100; ++k) sim.step(u, 0.02);
    finals.push_back(sim.state());
  }
  for (std::size_t k = 1; k < finals.size(); ++k) {
    const double scale = finals[0].cwiseAbs().maxCoeff();
    EXPECT_LT((finals[k] - finals[0]).cwiseAbs().maxCoeff(), 1e-9 * scale);
  }
  if (finals.size() < 2) GTEST_SKIP() << "only the portable kernel on this processor";
}
