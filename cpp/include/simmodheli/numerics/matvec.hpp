#pragma once
// The dense matrix-vector products of the exponential integrators' steps (etdrk4_step.hpp):
// y = c +/- sum_k A_k x_k over a few square column-major matrices, in one pass that keeps
// the rows of y in registers (the 22-state helicopter: 22 x 22, a few kB, in L1). Eigen's
// general product reads and writes y once per product and, in a build for plain x86-64,
// multiplies two doubles at a time; here an AVX2 + FMA kernel, chosen once at run time by
// the processor's features, does four with fused multiply-adds, and a portable one (plain
// loops, whatever the compiler makes of them) runs everywhere else.
//
// Each row is summed in the same order (the terms in turn, each over the columns in turn), so
// a kernel's result does not depend on the data's alignment, the number of threads or the
// caller; the two kernels differ by rounding (the fused multiply-add rounds once). The
// kernel is chosen at the first product: the AVX2 one where the processor has AVX2 and FMA,
// unless the environment variable SIMMODHELI_MATVEC says "portable" ("avx2": that one,
// std::invalid_argument where the processor lacks it; "auto" or unset: the choice above).
// No Eigen here: the kernels are compiled with other target flags than the rest, and an
// Eigen template instantiated in both would be one definition with two bodies.
#include <cstddef>

namespace simmodheli {

/// One term A x of a product sum: A column-major, n x n, contiguous; x of length n.
struct MatvecTerm {
  const double* a;
  const double* x;
};

enum class MatvecKernel { Portable, Avx2Fma };

/// y = c + sign * sum_k A_k x_k for n x n matrices (c null: 0; sign +1 or -1). c may be y;
/// y must not overlap any x_k. With the kernel chosen for the process (above).
void matvec_sum(std::size_t n, const MatvecTerm* terms, std::size_t count, const double* c, double sign, double* y);

/// C = A B for A n x n and B, C n x cols, column-major and contiguous (C must not overlap A
/// or B): a product per column of C, with the kernel of matvec_sum.
void matmul(std::size_t n, std::size_t cols, const double* a, const double* b, double* c);

/// The same as matvec_sum with the given kernel (std::invalid_argument if the processor cannot run it).
void matvec_sum_with(MatvecKernel kernel, std::size_t n, const MatvecTerm* terms, std::size_t count, const double* c,
                     double sign, double* y);

/// Whether this processor (and build) can run the kernel.
bool matvec_kernel_available(MatvecKernel kernel);
/// The kernel matvec_sum uses (chosen at the first call, above).
MatvecKernel matvec_kernel();
/// Makes matvec_sum use the kernel from now on (std::invalid_argument if not available):
/// for tests and benchmarks, not while another thread integrates.
void set_matvec_kernel(MatvecKernel kernel);
/// "portable" or "avx2".
const char* matvec_kernel_name(MatvecKernel kernel);

}  // namespace simmodheli
