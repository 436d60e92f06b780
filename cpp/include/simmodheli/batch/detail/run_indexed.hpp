#pragma once
// run_indexed (see run_batch.hpp).
#include <algorithm>
#include <chrono>
#include <memory>

namespace simmodheli {

template <class Result, class Run, class Cancelled>
std::vector<Result> run_indexed(std::size_t n, const BatchOptions& options, Run run, Cancelled cancelled) {
  std::vector<Result> out(n);
  const auto job = [&](std::size_t i) { out[i] = run(i); };
  std::vector<bool> ran;
  if (options.pool) {
    ran = options.pool->parallel_for(n, job, options.progress, options.progress_interval);
  } else if (options.threads == 1) {
    // Serially in the calling thread, with the same progress reports.
    using clock = std::chrono::steady_clock;
    const auto period = std::chrono::duration<double>(options.progress_interval);
    auto last = clock::now();
    ran.assign(n, false);
    for (std::size_t i = 0; i < n; ++i) {
      job(i);
      ran[i] = true;
      if (options.progress && (i + 1 == n || clock::now() - last >= period)) {
        last = clock::now();
        if (!options.progress(i + 1, n)) break;
      }
    }
  } else {
    const int wanted = options.threads == 0 ? ThreadPool::default_threads() : options.threads;
    ThreadPool pool(std::max(1, std::min<int>(wanted, static_cast<int>(std::max<std::size_t>(n, 1)))));
    ran = pool.parallel_for(n, job, options.progress, options.progress_interval);
  }
  for (std::size_t i = 0; i < n; ++i)
    if (!ran[i]) out[i] = cancelled(i);
  return out;
}

}  // namespace simmodheli
