#pragma once
// A small fixed-size thread pool for independent jobs. parallel_for(n, job) hands the
// indices 0..n-1 out one at a time (a shared counter), so that jobs of unequal cost
// balance over the workers, or `grain` at a time for many short jobs (N helicopters
// stepped by one sample: a hand-out per job would cost as much as the job); the calling
// thread waits (woken at the end, and every progress interval) and reports progress. What each
// job computes depends only on its index, never on which worker runs it or when, so a
// batch gives the same results whatever the number of threads.
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace simmodheli {

/// Called on the thread that called parallel_for with (jobs done, jobs in all): after
/// completions (at most every `interval`, and once at the end) and at least every
/// `interval` while jobs run. Returning false cancels the jobs not yet started.
using ProgressFunction = std::function<bool(std::size_t done, std::size_t total)>;

class ThreadPool {
 public:
  /// threads: worker threads; 0 takes std::thread::hardware_concurrency(). Throws
  /// std::invalid_argument for a negative count.
  explicit ThreadPool(int threads = 0);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return static_cast<int>(workers_.size()); }

  /// Run job(i) for every i in [0, n) on the workers and return when all have run (after
  /// a cancellation: when the started ones have). Returns ran, ran[i] saying whether job i
  /// ran (false only after a cancellation). If a job throws, the others still run and the
  /// first exception is rethrown at the end. One parallel_for at a time per pool (another
  /// thread's call throws std::logic_error, as does a call from inside a job). grain:
  /// consecutive indices handed out together (>= 1; a cancellation stops at a grain's end).
  std::vector<bool> parallel_for(std::size_t n, const std::function<void(std::size_t)>& job,
                                 const ProgressFunction& progress = {}, double interval = 0.1, std::size_t grain = 1);

  /// The number of threads 0 stands for (at least 1).
  static int default_threads();

 private:
  void work();
  bool finished() const;

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, finished_;
  // The batch being run (guarded by mutex_ except the counters read by run_jobs).
  const std::function<void(std::size_t)>* job_ = nullptr;
  std::size_t n_ = 0, next_ = 0, done_ = 0, grain_ = 1;
  std::vector<bool>* ran_ = nullptr;
  int busy_ = 0;
  unsigned long generation_ = 0;
  bool cancelled_ = false, stop_ = false, running_ = false;
  std::exception_ptr error_;
};

}  // namespace simmodheli
