#pragma once
// A fixed set of worker threads for data-parallel loops. Task i always runs on worker
// i % threads, and a loop's tasks write disjoint outputs, so results depend on the thread
// count but never on timing.
#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace flowcalib {

// The CPUs this process may run on: its affinity mask (taskset, cgroups, Slurm's binding),
// and no more than SLURM_CPUS_PER_TASK when Slurm sets it; at least 1.
int usable_cpus();
// `threads` when positive, else usable_cpus(): what `threads: 0` means everywhere.
int threads_or_usable(int threads);

class ThreadPool {
 public:
  explicit ThreadPool(int threads);  // <= 0: usable_cpus()
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  [[nodiscard]] int threads() const { return threads_; }
  // Runs fn(0) ... fn(tasks - 1); the calling thread takes part. The first exception thrown
  // by a task is rethrown here after every task has finished.
  void run(int tasks, const std::function<void(int)>& fn);

 private:
  void work(int worker);
  void run_share(int worker);

  int threads_;
  std::vector<std::thread> workers_;
  // Workers spin up to half a millisecond on `generation_` before sleeping, and the caller
  // on `pending_`: an optimisation runs thousands of short loops with short serial steps
  // between them, and a futex wake-up each costs as much as the loop's work. The spin
  // yields the core to any other runnable thread.
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(int)>* job_ = nullptr;
  int tasks_ = 0;
  std::atomic<int> pending_{0};
  std::atomic<unsigned long> generation_{0};
  std::atomic<bool> stop_{false};
  std::exception_ptr error_;
};

// [begin, end) of block `task` when `count` items are cut into `tasks` near-equal blocks.
std::pair<long, long> block_range(long count, int tasks, int task);

}  // namespace flowcalib
