#include "simmodheli/batch/thread_pool.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace simmodheli {

namespace {
thread_local bool on_pool_worker = false;  // true on the threads of every pool
}

int ThreadPool::default_threads() {
  const unsigned n = std::thread::hardware_concurrency();
  return n > 0 ? static_cast<int>(n) : 1;
}

ThreadPool::ThreadPool(int threads) {
  if (threads < 0) {
    std::ostringstream os;
    os << "ThreadPool: threads = " << threads << " must be >= 0 (0: one per hardware thread)";
    throw std::invalid_argument(os.str());
  }
  const int n = threads == 0 ? default_threads() : threads;
  workers_.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) workers_.emplace_back([this] { work(); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (auto& w : workers_) w.join();
}

void ThreadPool::work() {
  on_pool_worker = true;  // a job calling parallel_for would wait for itself: refused
  unsigned long seen = 0;
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
    if (stop_) return;
    seen = generation_;
    ++busy_;
    while (!cancelled_ && next_ < n_) {
      const std::size_t begin = next_, end = std::min(n_, begin + grain_);
      next_ = end;
      for (std::size_t i = begin; i < end; ++i) (*ran_)[i] = true;
      const auto* job = job_;
      lock.unlock();
      for (std::size_t i = begin; i < end; ++i) {
        try {
          (*job)(i);
        } catch (...) {
          std::lock_guard<std::mutex> guard(mutex_);
          if (!error_) error_ = std::current_exception();
        }
      }
      lock.lock();
      done_ += end - begin;
      if (finished()) finished_.notify_all();  // the caller wakes for progress on its own
    }
    --busy_;
    if (finished()) finished_.notify_all();
  }
}

bool ThreadPool::finished() const { return busy_ == 0 && done_ == next_ && (next_ == n_ || cancelled_); }

std::vector<bool> ThreadPool::parallel_for(std::size_t n, const std::function<void(std::size_t)>& job,
                                           const ProgressFunction& progress, double interval, std::size_t grain) {
  if (on_pool_worker) throw std::logic_error("ThreadPool::parallel_for: called from inside a job of a pool");
  if (!job) throw std::invalid_argument("ThreadPool::parallel_for: the job is empty");
  if (!(interval > 0.0)) throw std::invalid_argument("ThreadPool::parallel_for: interval must be positive");
  if (grain < 1) throw std::invalid_argument("ThreadPool::parallel_for: grain must be >= 1");
  std::vector<bool> ran(n, false);
  std::unique_lock<std::mutex> lock(mutex_);
  if (running_) throw std::logic_error("ThreadPool::parallel_for: the pool is running another batch");
  running_ = true;
  job_ = &job;
  ran_ = &ran;
  n_ = n;
  grain_ = grain;
  next_ = done_ = 0;
  cancelled_ = false;
  error_ = nullptr;
  ++generation_;
  wake_.notify_all();

  using clock = std::chrono::steady_clock;
  const auto period = std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(interval));
  auto last = clock::now();
  std::size_t reported = std::numeric_limits<std::size_t>::max();
  auto report = [&] {  // with the lock held; calls progress without it
    const std::size_t d = done_;
    reported = d;
    last = clock::now();
    lock.unlock();
    bool go = true;
    try {
      go = progress(d, n);
    } catch (...) {
      lock.lock();
      if (!error_) error_ = std::current_exception();
      cancelled_ = true;
      return;
    }
    lock.lock();
    if (!go) cancelled_ = true;
  };
  while (!finished()) {
    finished_.wait_for(lock, period);
    if (progress && !finished() && clock::now() - last >= period) report();
  }
  if (progress && reported != done_) report();
  running_ = false;
  job_ = nullptr;
  ran_ = nullptr;
  std::exception_ptr error = error_;
  error_ = nullptr;
  lock.unlock();
  if (error) std::rethrow_exception(error);
  return ran;
}

}  // namespace simmodheli
