#include "flowcalib/util/thread_pool.hpp"

#include <sched.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <utility>

namespace flowcalib {
namespace {

// Spins for up to half a millisecond until `ready()`, yielding the core now and then to any
// other thread that wants it; false if it never was.
template <typename Ready>
bool spin_until(Ready ready) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::microseconds(500);
  for (int i = 0;; ++i) {
    if (ready()) return true;
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();  // leaves the core's resources to a sibling thread while waiting
#endif
    if ((i & 63) == 0) {
      if (std::chrono::steady_clock::now() > end) return false;
      std::this_thread::yield();
    }
  }
}

}  // namespace

int usable_cpus() {
  int cpus = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) cpus = std::max(1, CPU_COUNT(&set));
  if (const char* slurm = std::getenv("SLURM_CPUS_PER_TASK")) {
    char* end = nullptr;
    const long n = std::strtol(slurm, &end, 10);
    if (end != slurm && *end == '\0' && n > 0) cpus = std::min(cpus, static_cast<int>(n));
  }
  return cpus;
}

int threads_or_usable(int threads) { return threads > 0 ? threads : usable_cpus(); }

ThreadPool::ThreadPool(int threads) : threads_(threads_or_usable(threads)) {
  for (int w = 1; w < threads_; ++w) workers_.emplace_back([this, w] { work(w); });
}

ThreadPool::~ThreadPool() {
  {
    const std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (auto& t : workers_) t.join();
}

void ThreadPool::run_share(int worker) {
  for (int task = worker; task < tasks_; task += threads_) {
    try {
      (*job_)(task);
    } catch (...) {
      const std::lock_guard lock(mutex_);
      if (!error_) error_ = std::current_exception();
    }
  }
}

void ThreadPool::work(int worker) {
  unsigned long seen = 0;
  for (;;) {
    const auto woken = [&] { return stop_ || generation_ != seen; };
    if (!spin_until(woken)) {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, woken);
    }
    if (stop_) return;
    seen = generation_;
    run_share(worker);
    if (pending_.fetch_sub(1) == 1) {
      const std::lock_guard lock(mutex_);  // the caller checks pending_ under this lock before sleeping
      done_.notify_one();
    }
  }
}

void ThreadPool::run(int tasks, const std::function<void(int)>& fn) {
  if (tasks <= 0) return;
  if (threads_ == 1 || tasks == 1) {
    for (int task = 0; task < tasks; ++task) fn(task);
    return;
  }
  {
    const std::lock_guard lock(mutex_);
    job_ = &fn;
    tasks_ = tasks;
    pending_ = threads_ - 1;
    error_ = nullptr;
    ++generation_;
  }
  wake_.notify_all();
  run_share(0);
  const auto finished = [&] { return pending_ == 0; };
  std::unique_lock lock(mutex_, std::defer_lock);
  if (!spin_until(finished)) {
    lock.lock();
    done_.wait(lock, finished);
  } else {
    lock.lock();  // orders this caller's reads after the workers' writes and error_
  }
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

std::pair<long, long> block_range(long count, int tasks, int task) {
  const long base = count / tasks, extra = count % tasks;
  const long begin = task * base + std::min<long>(task, extra);
  return {begin, begin + base + (task < extra ? 1 : 0)};
}

}  // namespace flowcalib
