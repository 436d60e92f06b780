// The right-hand side Helicopter::derivatives<double> does not allocate: 100 calls for
// each of the 6 model-option combinations, at a hover-like and a forward-flight state,
// with exactly 0 heap allocations. Deterministic and untimed.
//
// This is its own executable (simmodheli_no_allocation_tests): it replaces operator
// new/delete and the malloc family (Eigen allocates through malloc) for the whole
// process, which must not leak into the other tests. Counting is on only inside the
// measured window. With SIMMODHELI_ALLOC_BACKTRACE=1 in the environment every counted
// allocation prints a backtrace to stderr, to find where it comes from.
#include <gtest/gtest.h>

#include <simmodheli/helicopter.hpp>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <execinfo.h>
#include <new>
#include <string>
#include <tuple>
#include <unistd.h>

extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
void __libc_free(void*);
}

namespace {
std::atomic<bool> g_armed{false};
std::atomic<long> g_count{0};
bool g_backtrace = false;
thread_local bool t_in_hook = false;

void on_allocation(const char* kind, std::size_t n) {
  if (!g_armed.load(std::memory_order_relaxed) || t_in_hook) return;
  g_count.fetch_add(1, std::memory_order_relaxed);
  if (!g_backtrace) return;
  t_in_hook = true;
  char buf[96];
  const int len = snprintf(buf, sizeof buf, "\n--- counted allocation: %s(%zu)\n", kind, n);
  if (len > 0) (void)!write(2, buf, static_cast<size_t>(len));
  void* frames[32];
  const int k = backtrace(frames, 32);
  backtrace_symbols_fd(frames, k, 2);  // does not allocate
  t_in_hook = false;
}
void* new_impl(std::size_t n) {
  on_allocation("operator new", n);
  if (void* p = __libc_malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* new_aligned_impl(std::size_t n, std::align_val_t a) {
  on_allocation("operator new(align)", n);
  if (void* p = __libc_memalign(static_cast<std::size_t>(a), n ? n : 1)) return p;
  throw std::bad_alloc();
}
}  // namespace

extern "C" {
void* malloc(size_t n) __THROW {
  on_allocation("malloc", n);
  return __libc_malloc(n);
}
void* calloc(size_t k, size_t n) __THROW {
  on_allocation("calloc", k * n);
  return __libc_calloc(k, n);
}
void* realloc(void* p, size_t n) __THROW {
  on_allocation("realloc", n);
  return __libc_realloc(p, n);
}
void* memalign(size_t a, size_t n) __THROW {
  on_allocation("memalign", n);
  return __libc_memalign(a, n);
}
void* aligned_alloc(size_t a, size_t n) __THROW {
  on_allocation("aligned_alloc", n);
  return __libc_memalign(a, n);
}
int posix_memalign(void** out, size_t a, size_t n) __THROW {
  on_allocation("posix_memalign", n);
  void* p = __libc_memalign(a, n);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
void free(void* p) __THROW { __libc_free(p); }
}

void* operator new(std::size_t n) { return new_impl(n); }
void* operator new[](std::size_t n) { return new_impl(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  on_allocation("operator new(nothrow)", n);
  return __libc_malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  on_allocation("operator new[](nothrow)", n);
  return __libc_malloc(n ? n : 1);
}
void* operator new(std::size_t n, std::align_val_t a) { return new_aligned_impl(n, a); }
void* operator new[](std::size_t n, std::align_val_t a) { return new_aligned_impl(n, a); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }

using namespace simmodheli;

namespace {

/// Allocations counted during `calls` calls of f (after one uncounted warm-up call).
template <class F>
long allocations(F&& f, int calls = 100) {
  f();
  g_count = 0;
  g_armed = true;
  for (int i = 0; i < calls; ++i) f();
  g_armed = false;
  return g_count.load();
}

}  // namespace

TEST(AllocationCounter, SeesOperatorNewAndMalloc) {
  // The counter itself works: one new and one malloc (as Eigen does) per call.
  const long n = allocations([] {
    int* volatile p = new int(1);
    delete p;
    void* volatile q = std::malloc(64);
    std::free(q);
    Eigen::VectorXd v(50);  // Eigen's heap storage goes through malloc
    v.setZero();
  });
  EXPECT_EQ(n, 300);
  // Allocations made inside libsimmodheli are seen too (the constructor, compiled in the
  // library, fills the vectors of state and input names).
  const long in_library = allocations([] { const Helicopter h(HelicopterParameters{}); }, 1);
  EXPECT_GT(in_library, 0);
}

class NoAllocation : public ::testing::TestWithParam<std::tuple<FlappingModel, FlybarModel>> {};

std::string option_name(const ::testing::TestParamInfo<NoAllocation::ParamType>& info) {
  static const char* const flap[] = {"DynamicFlapping", "QuasiSteadyFlapping"};
  static const char* const bar[] = {"SecondOrderBar", "FirstOrderBar", "NoBar"};
  return std::string(flap[static_cast<int>(std::get<0>(info.param))]) + "_" +
         bar[static_cast<int>(std::get<1>(info.param))];
}

TEST_P(NoAllocation, DerivativesDoNotAllocate) {
  g_backtrace = std::getenv("SIMMODHELI_ALLOC_BACKTRACE") != nullptr;
  const ModelOptions opt{std::get<0>(GetParam()), std::get<1>(GetParam())};
  const Helicopter h(HelicopterParameters{}, opt);
  const int n = h.n_states();

  Eigen::VectorXd hover = Eigen::VectorXd::Zero(n);
  hover[rb::Z] = -10.0;
  Eigen::VectorXd forward = Eigen::VectorXd::Zero(n);
  forward.head(12) << 10.0, 0.2, 0.5, 0.02, 0.03, -0.01, -0.03, -0.05, 0.3, 50.0, 3.0, -50.0;
  for (int i = 12; i < n; ++i) forward[i] = 0.01 * ((i % 3) - 1) + 0.005;
  const Eigen::Vector4d u_hover(0.09, 0.0, 0.0, 0.05), u_forward(0.08, 0.01, -0.02, 0.06);

  Eigen::VectorXd xdot = Eigen::VectorXd::Zero(n);
  StateVector<double> xdot_fixed(n);
  double sink = 0.0;
  const long a_hover = allocations([&] {
    h.derivatives<double>(hover, u_hover, xdot);
    sink += xdot[0];
  });
  const long a_forward = allocations([&] {
    h.derivatives<double>(forward, u_forward, xdot);
    sink += xdot[0];
  });
  // The fixed-capacity state vector the library uses internally, as output.
  const long a_fixed = allocations([&] {
    h.derivatives<double>(forward, u_forward, xdot_fixed);
    sink += xdot_fixed[0];
  });
  EXPECT_TRUE(std::isfinite(sink));
  EXPECT_EQ(a_hover, 0) << "allocations in 100 calls at the hover-like state";
  EXPECT_EQ(a_forward, 0) << "allocations in 100 calls at the forward-flight state";
  EXPECT_EQ(a_fixed, 0) << "allocations in 100 calls with a StateVector<double> output";
}

INSTANTIATE_TEST_SUITE_P(AllOptions, NoAllocation,
                         ::testing::Combine(::testing::Values(FlappingModel::Dynamic, FlappingModel::QuasiSteady),
                                            ::testing::Values(FlybarModel::SecondOrder, FlybarModel::FirstOrder,
                                                              FlybarModel::None)),
                         option_name);
