#include "simmodheli/numerics/matvec.hpp"

#include <atomic>
#include <cstdlib>
#include <stdexcept>
#include <string>

#if (defined(__GNUC__) || defined(__clang__)) && (defined(__x86_64__) || defined(__i386__))
#define SIMMODHELI_MATVEC_AVX2 1
#include <immintrin.h>
#endif

namespace simmodheli {

namespace {

#if defined(__SSE2__)
#include <emmintrin.h>
// The portable kernel on x86-64: SSE2, which every x86-64 processor has, in blocks of up to
// 2 V rows (V <= 12 vectors of two doubles: 24 rows, as the AVX2 kernel), separate multiply
// and add (no fused multiply-add in SSE2); Half: the block's last vector holds one row.
constexpr int kVectors2 = 12;

#define SIMMODHELI_MATVEC_MULADD(v, r)                            \
  if constexpr (V > v) {                                          \
    if constexpr (Half && V == v + 1)                             \
      r = _mm_add_pd(r, _mm_mul_pd(_mm_load_sd(a + 2 * v), xj));  \
    else                                                          \
      r = _mm_add_pd(r, _mm_mul_pd(_mm_loadu_pd(a + 2 * v), xj)); \
  }
#define SIMMODHELI_MATVEC_STORE2(v, r)                        \
  if constexpr (V > v) {                                      \
    double* out = y + i0 + 2 * v;                             \
    __m128d t = _mm_mul_pd(s, r);                             \
    if constexpr (Half && V == v + 1) {                       \
      if (c) t = _mm_add_sd(_mm_load_sd(c + i0 + 2 * v), t);  \
      _mm_store_sd(out, t);                                   \
    } else {                                                  \
      if (c) t = _mm_add_pd(_mm_loadu_pd(c + i0 + 2 * v), t); \
      _mm_storeu_pd(out, t);                                  \
    }                                                         \
  }

template <int V, bool Half>
void portable_block(std::size_t n, std::size_t i0, const MatvecTerm* terms, std::size_t count, const double* c,
                    double sign, double* y) {
  static_assert(V >= 1 && V <= kVectors2, "twelve accumulators");
  __m128d r0 = _mm_setzero_pd(), r1 = r0, r2 = r0, r3 = r0, r4 = r0, r5 = r0, r6 = r0, r7 = r0, r8 = r0, r9 = r0,
          r10 = r0, r11 = r0;
  for (std::size_t k = 0; k < count; ++k) {
    const double* a = terms[k].a + i0;
    const double* x = terms[k].x;
    for (std::size_t j = 0; j < n; ++j, a += n) {
      const __m128d xj = _mm_set1_pd(x[j]);
      SIMMODHELI_MATVEC_MULADD(0, r0)
      SIMMODHELI_MATVEC_MULADD(1, r1)
      SIMMODHELI_MATVEC_MULADD(2, r2)
      SIMMODHELI_MATVEC_MULADD(3, r3)
      SIMMODHELI_MATVEC_MULADD(4, r4)
      SIMMODHELI_MATVEC_MULADD(5, r5)
      SIMMODHELI_MATVEC_MULADD(6, r6)
      SIMMODHELI_MATVEC_MULADD(7, r7)
      SIMMODHELI_MATVEC_MULADD(8, r8)
      SIMMODHELI_MATVEC_MULADD(9, r9)
      SIMMODHELI_MATVEC_MULADD(10, r10)
      SIMMODHELI_MATVEC_MULADD(11, r11)
    }
  }
  const __m128d s = _mm_set1_pd(sign);
  SIMMODHELI_MATVEC_STORE2(0, r0)
  SIMMODHELI_MATVEC_STORE2(1, r1)
  SIMMODHELI_MATVEC_STORE2(2, r2)
  SIMMODHELI_MATVEC_STORE2(3, r3)
  SIMMODHELI_MATVEC_STORE2(4, r4)
  SIMMODHELI_MATVEC_STORE2(5, r5)
  SIMMODHELI_MATVEC_STORE2(6, r6)
  SIMMODHELI_MATVEC_STORE2(7, r7)
  SIMMODHELI_MATVEC_STORE2(8, r8)
  SIMMODHELI_MATVEC_STORE2(9, r9)
  SIMMODHELI_MATVEC_STORE2(10, r10)
  SIMMODHELI_MATVEC_STORE2(11, r11)
}
#undef SIMMODHELI_MATVEC_MULADD
#undef SIMMODHELI_MATVEC_STORE2

void portable(std::size_t n, const MatvecTerm* terms, std::size_t count, const double* c, double sign, double* y) {
  using Block = void (*)(std::size_t, std::size_t, const MatvecTerm*, std::size_t, const double*, double, double*);
  // blocks[rows - 1] for a block of 1..24 rows.
  static constexpr Block blocks[2 * kVectors2] = {
      portable_block<1, true>,  portable_block<1, false>,  portable_block<2, true>,  portable_block<2, false>,
      portable_block<3, true>,  portable_block<3, false>,  portable_block<4, true>,  portable_block<4, false>,
      portable_block<5, true>,  portable_block<5, false>,  portable_block<6, true>,  portable_block<6, false>,
      portable_block<7, true>,  portable_block<7, false>,  portable_block<8, true>,  portable_block<8, false>,
      portable_block<9, true>,  portable_block<9, false>,  portable_block<10, true>, portable_block<10, false>,
      portable_block<11, true>, portable_block<11, false>, portable_block<12, true>, portable_block<12, false>};
  constexpr std::size_t full = 2 * kVectors2;
  std::size_t i0 = 0;
  for (; i0 + full < n; i0 += full) portable_block<kVectors2, false>(n, i0, terms, count, c, sign, y);
  blocks[n - i0 - 1](n, i0, terms, count, c, sign, y);
}
#else
// The portable kernel elsewhere: blocks of kRows rows of y in a local array (the compiler
// vectorises the row loop at its baseline), the last block shorter.
constexpr std::size_t kRows = 8;

template <std::size_t R>
void portable_block(std::size_t n, std::size_t i0, const MatvecTerm* terms, std::size_t count, const double* c,
                    double sign, double* y) {
  double acc[R] = {};
  for (std::size_t k = 0; k < count; ++k) {
    const double* a = terms[k].a + i0;
    const double* x = terms[k].x;
    for (std::size_t j = 0; j < n; ++j, a += n) {
      const double xj = x[j];
      for (std::size_t r = 0; r < R; ++r) acc[r] += a[r] * xj;
    }
  }
  for (std::size_t r = 0; r < R; ++r) y[i0 + r] = c ? c[i0 + r] + sign * acc[r] : sign * acc[r];
}

void portable(std::size_t n, const MatvecTerm* terms, std::size_t count, const double* c, double sign, double* y) {
  using Block = void (*)(std::size_t, std::size_t, const MatvecTerm*, std::size_t, const double*, double, double*);
  static constexpr Block tails[kRows] = {nullptr,           portable_block<1>, portable_block<2>, portable_block<3>,
                                         portable_block<4>, portable_block<5>, portable_block<6>, portable_block<7>};
  std::size_t i0 = 0;
  for (; i0 + kRows <= n; i0 += kRows) portable_block<kRows>(n, i0, terms, count, c, sign, y);
  if (i0 < n) tails[n - i0](n, i0, terms, count, c, sign, y);
}
#endif

#ifdef SIMMODHELI_MATVEC_AVX2
// The AVX2 kernel: blocks of up to 4 V rows (V <= 6 vectors of four doubles: 24 rows, the
// 22-state model in one block, so x is read once), the block's last vector masked to the
// rows it has; fused multiply-adds, one broadcast of x_j per column.
constexpr std::size_t kVectors = 6;

// One vector of the block: rows 4 v.. of the column a, its product with xj added to the
// accumulator r. The block's last vector is masked to the rows it has only in the last column
// (Masked): in the others the rows beyond it are the next column's, inside the matrix, and
// only their lanes, never stored, see them. The accumulators are separate variables, not an
// array: GCC stores an array of vectors to the stack at every column.
#define SIMMODHELI_MATVEC_FMA(v, r, a, xj, Masked)                       \
  if constexpr (V > v) {                                                 \
    if constexpr (Masked && V == v + 1)                                  \
      r = _mm256_fmadd_pd(_mm256_maskload_pd((a) + 4 * v, mask), xj, r); \
    else                                                                 \
      r = _mm256_fmadd_pd(_mm256_loadu_pd((a) + 4 * v), xj, r);          \
  }
#define SIMMODHELI_MATVEC_COLUMN(a, xj, Masked) \
  SIMMODHELI_MATVEC_FMA(0, r0, a, xj, Masked)   \
  SIMMODHELI_MATVEC_FMA(1, r1, a, xj, Masked)   \
  SIMMODHELI_MATVEC_FMA(2, r2, a, xj, Masked)   \
  SIMMODHELI_MATVEC_FMA(3, r3, a, xj, Masked)   \
  SIMMODHELI_MATVEC_FMA(4, r4, a, xj, Masked)   \
  SIMMODHELI_MATVEC_FMA(5, r5, a, xj, Masked)
// The block's last vector of y and c, 1..4 rows, by plain loads and stores: a masked store
// does not forward to the loads that read y next (measured: 10-15 ns a product).
__attribute__((target("avx2,fma"))) inline __m256d load_tail(const double* p, long long tail) {
  switch (tail) {
    case 1: return _mm256_castpd128_pd256(_mm_load_sd(p));
    case 2: return _mm256_castpd128_pd256(_mm_loadu_pd(p));
    case 3: return _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(p)), _mm_load_sd(p + 2), 1);
    default: return _mm256_loadu_pd(p);
  }
}
__attribute__((target("avx2,fma"))) inline void store_tail(double* p, __m256d v, long long tail) {
  const __m128d lo = _mm256_castpd256_pd128(v);
  switch (tail) {
    case 1: _mm_store_sd(p, lo); break;
    case 2: _mm_storeu_pd(p, lo); break;
    case 3:
      _mm_storeu_pd(p, lo);
      _mm_store_sd(p + 2, _mm256_extractf128_pd(v, 1));
      break;
    default: _mm256_storeu_pd(p, v);
  }
}

// y = c + sign r for the block's vector v (c null: sign r); sign is +-1, so the product is
// exact and a fused multiply-add of it rounds as the sum.
#define SIMMODHELI_MATVEC_STORE(v, r)                               \
  if constexpr (V > v) {                                            \
    double* out = y + i0 + 4 * v;                                   \
    __m256d t = _mm256_mul_pd(s, r);                                \
    if constexpr (V == v + 1) {                                     \
      if (c) t = _mm256_add_pd(load_tail(c + i0 + 4 * v, tail), t); \
      store_tail(out, t, tail);                                     \
    } else {                                                        \
      if (c) t = _mm256_add_pd(_mm256_loadu_pd(c + i0 + 4 * v), t); \
      _mm256_storeu_pd(out, t);                                     \
    }                                                               \
  }

template <int V>
__attribute__((target("avx2,fma"))) void avx2_block(std::size_t n, std::size_t i0, std::size_t rows,
                                                    const MatvecTerm* terms, std::size_t count, const double* c,
                                                    double sign, double* y) {
  static_assert(V >= 1 && V <= 6, "six accumulators");
  const long long tail = static_cast<long long>(rows) - 4 * (V - 1);  // 1..4 rows in the last vector
  const __m256i mask = _mm256_setr_epi64x(-1, tail > 1 ? -1 : 0, tail > 2 ? -1 : 0, tail > 3 ? -1 : 0);
  __m256d r0 = _mm256_setzero_pd(), r1 = r0, r2 = r0, r3 = r0, r4 = r0, r5 = r0;
  for (std::size_t k = 0; k < count; ++k) {
    const double* a = terms[k].a + i0;
    const double* x = terms[k].x;
    // Two columns a pass (the same order of the sums), then the last one masked.
    std::size_t j = 0;
    for (; j + 2 < n; j += 2, a += 2 * n) {
      const __m256d x0 = _mm256_broadcast_sd(x + j), x1 = _mm256_broadcast_sd(x + j + 1);
      SIMMODHELI_MATVEC_COLUMN(a, x0, false)
      SIMMODHELI_MATVEC_COLUMN(a + n, x1, false)
    }
    for (; j + 1 < n; ++j, a += n) {
      const __m256d x0 = _mm256_broadcast_sd(x + j);
      SIMMODHELI_MATVEC_COLUMN(a, x0, false)
    }
    const __m256d x0 = _mm256_broadcast_sd(x + j);
    SIMMODHELI_MATVEC_COLUMN(a, x0, true)
  }
  const __m256d s = _mm256_set1_pd(sign);
  SIMMODHELI_MATVEC_STORE(0, r0)
  SIMMODHELI_MATVEC_STORE(1, r1)
  SIMMODHELI_MATVEC_STORE(2, r2)
  SIMMODHELI_MATVEC_STORE(3, r3)
  SIMMODHELI_MATVEC_STORE(4, r4)
  SIMMODHELI_MATVEC_STORE(5, r5)
}
#undef SIMMODHELI_MATVEC_FMA
#undef SIMMODHELI_MATVEC_COLUMN
#undef SIMMODHELI_MATVEC_STORE

__attribute__((target("avx2,fma"))) void avx2(std::size_t n, const MatvecTerm* terms, std::size_t count,
                                              const double* c, double sign, double* y) {
  constexpr std::size_t full = 4 * kVectors;
  std::size_t i0 = 0;
  for (; i0 + full < n; i0 += full) avx2_block<kVectors>(n, i0, full, terms, count, c, sign, y);
  const std::size_t rows = n - i0;  // 1..24
  // A switch, not a table of pointers: direct calls the compiler can inline (measured: a
  // table cost about 10 ns a product).
  switch ((rows + 3) / 4) {
    case 1: avx2_block<1>(n, i0, rows, terms, count, c, sign, y); break;
    case 2: avx2_block<2>(n, i0, rows, terms, count, c, sign, y); break;
    case 3: avx2_block<3>(n, i0, rows, terms, count, c, sign, y); break;
    case 4: avx2_block<4>(n, i0, rows, terms, count, c, sign, y); break;
    case 5: avx2_block<5>(n, i0, rows, terms, count, c, sign, y); break;
    default: avx2_block<6>(n, i0, rows, terms, count, c, sign, y); break;
  }
}
#endif

bool cpu_has_avx2_fma() {
#ifdef SIMMODHELI_MATVEC_AVX2
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
  return false;
#endif
}

// -1: not chosen yet; else the MatvecKernel.
std::atomic<int> chosen_kernel{-1};

MatvecKernel choose_kernel() {
  const char* env = std::getenv("SIMMODHELI_MATVEC");
  const std::string want = env ? env : "";
  if (want == "portable") return MatvecKernel::Portable;
  if (want == "avx2") {
    if (!cpu_has_avx2_fma())
      throw std::invalid_argument("SIMMODHELI_MATVEC = 'avx2': this processor (or build) has no AVX2 and FMA");
    return MatvecKernel::Avx2Fma;
  }
  if (!want.empty() && want != "auto")
    throw std::invalid_argument("SIMMODHELI_MATVEC = '" + want + "': must be portable, avx2 or auto");
  return cpu_has_avx2_fma() ? MatvecKernel::Avx2Fma : MatvecKernel::Portable;
}

void check_available(MatvecKernel kernel) {
  if (!matvec_kernel_available(kernel))
    throw std::invalid_argument(std::string("matvec kernel '") + matvec_kernel_name(kernel) +
                                "' is not available on this processor (or build)");
}

}  // namespace

bool matvec_kernel_available(MatvecKernel kernel) {
  return kernel == MatvecKernel::Portable || (kernel == MatvecKernel::Avx2Fma && cpu_has_avx2_fma());
}

MatvecKernel matvec_kernel() {
  int k = chosen_kernel.load(std::memory_order_relaxed);
  if (k < 0) {
    k = static_cast<int>(choose_kernel());
    chosen_kernel.store(k, std::memory_order_relaxed);
  }
  return static_cast<MatvecKernel>(k);
}

void set_matvec_kernel(MatvecKernel kernel) {
  check_available(kernel);
  chosen_kernel.store(static_cast<int>(kernel), std::memory_order_relaxed);
}

const char* matvec_kernel_name(MatvecKernel kernel) { return kernel == MatvecKernel::Avx2Fma ? "avx2" : "portable"; }

namespace {
void run(MatvecKernel kernel, std::size_t n, const MatvecTerm* terms, std::size_t count, const double* c, double sign,
         double* y) {
  if (n == 0) return;
#ifdef SIMMODHELI_MATVEC_AVX2
  if (kernel == MatvecKernel::Avx2Fma) {
    avx2(n, terms, count, c, sign, y);
    return;
  }
#else
  (void)kernel;  // only the portable kernel in this build
#endif
  portable(n, terms, count, c, sign, y);
}
}  // namespace

void matvec_sum_with(MatvecKernel kernel, std::size_t n, const MatvecTerm* terms, std::size_t count, const double* c,
                     double sign, double* y) {
  check_available(kernel);
  run(kernel, n, terms, count, c, sign, y);
}

void matvec_sum(std::size_t n, const MatvecTerm* terms, std::size_t count, const double* c, double sign, double* y) {
  run(matvec_kernel(), n, terms, count, c, sign, y);
}

void matmul(std::size_t n, std::size_t cols, const double* a, const double* b, double* c) {
  const MatvecKernel kernel = matvec_kernel();
  for (std::size_t j = 0; j < cols; ++j) {
    const MatvecTerm term{a, b + j * n};
    run(kernel, n, &term, 1, nullptr, 1.0, c + j * n);
  }
}

}  // namespace simmodheli
