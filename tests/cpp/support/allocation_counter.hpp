#pragma once
// Heap-allocation counter for the no-allocation test and the benchmark: replaces operator
// new/delete and the malloc family (Eigen allocates through malloc) for the whole
// process, libsimmodheli.so included. Include it in exactly ONE translation unit of an
// executable of its own. Counting is on only inside alloc_counter::count(f). With
// SIMMODHELI_ALLOC_BACKTRACE=1 every counted allocation prints a backtrace to stderr.
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <execinfo.h>
#include <new>
#include <unistd.h>
#include <utility>

extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
void __libc_free(void*);
}

namespace alloc_counter {
inline std::atomic<bool> g_armed{false};
inline std::atomic<long> g_news{0}, g_mallocs{0};
inline bool g_backtrace = std::getenv("SIMMODHELI_ALLOC_BACKTRACE") != nullptr;
inline thread_local bool t_in_hook = false;

/// Allocations counted while f() runs: (operator new calls, malloc-family calls).
template <class F>
std::pair<long, long> count(F&& f) {
  g_news = 0;
  g_mallocs = 0;
  g_armed = true;
  f();
  g_armed = false;
  return {g_news.load(), g_mallocs.load()};
}

inline void on_allocation(const char* kind, std::size_t n, bool is_new) {
  if (!g_armed.load(std::memory_order_relaxed) || t_in_hook) return;
  (is_new ? g_news : g_mallocs).fetch_add(1, std::memory_order_relaxed);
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
inline void* new_impl(std::size_t n) {
  on_allocation("operator new", n, true);
  if (void* p = __libc_malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
inline void* new_aligned_impl(std::size_t n, std::align_val_t a) {
  on_allocation("operator new(align)", n, true);
  if (void* p = __libc_memalign(static_cast<std::size_t>(a), n ? n : 1)) return p;
  throw std::bad_alloc();
}
}  // namespace alloc_counter

extern "C" {
void* malloc(size_t n) __THROW {
  alloc_counter::on_allocation("malloc", n, false);
  return __libc_malloc(n);
}
void* calloc(size_t k, size_t n) __THROW {
  alloc_counter::on_allocation("calloc", k * n, false);
  return __libc_calloc(k, n);
}
void* realloc(void* p, size_t n) __THROW {
  alloc_counter::on_allocation("realloc", n, false);
  return __libc_realloc(p, n);
}
void* memalign(size_t a, size_t n) __THROW {
  alloc_counter::on_allocation("memalign", n, false);
  return __libc_memalign(a, n);
}
void* aligned_alloc(size_t a, size_t n) __THROW {
  alloc_counter::on_allocation("aligned_alloc", n, false);
  return __libc_memalign(a, n);
}
int posix_memalign(void** out, size_t a, size_t n) __THROW {
  alloc_counter::on_allocation("posix_memalign", n, false);
  void* p = __libc_memalign(a, n);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
void free(void* p) __THROW { __libc_free(p); }
}

void* operator new(std::size_t n) { return alloc_counter::new_impl(n); }
void* operator new[](std::size_t n) { return alloc_counter::new_impl(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  alloc_counter::on_allocation("operator new(nothrow)", n, true);
  return __libc_malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  alloc_counter::on_allocation("operator new[](nothrow)", n, true);
  return __libc_malloc(n ? n : 1);
}
void* operator new(std::size_t n, std::align_val_t a) { return alloc_counter::new_aligned_impl(n, a); }
void* operator new[](std::size_t n, std::align_val_t a) { return alloc_counter::new_aligned_impl(n, a); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
