#include "runtime/solver/thread_pool.h"

#include <algorithm>
#include <cstdlib>

namespace drape::runtime {

namespace {

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

// Spin this many times before sleeping: a substep issues a few dozen loops
// microseconds apart, so a short spin saves most wake-ups, while a long one
// would steal the core from other processes on a small machine.
constexpr int kSpins = 4000;

}  // namespace

ThreadPool::ThreadPool(int threads) {
  if (threads <= 0) {
    threads = static_cast<int>(std::thread::hardware_concurrency());
    // On a machine whose cores are already busy, a worker that is waiting
    // for its time slice stalls every parallel loop (measured: 2.4× slower
    // than one thread at 3.4 load on 2 cores), so use one thread then. The
    // solver's results do not depend on the thread count.
    double load = 0.0;
    if (threads > 1 && getloadavg(&load, 1) == 1 && load > threads - 0.5) threads = 1;
  }
  size_ = std::max(1, threads);
  threads_.reserve(static_cast<size_t>(size_ - 1));
  for (int i = 1; i < size_; ++i) threads_.emplace_back([this, i] { worker(i); });
}

ThreadPool::~ThreadPool() {
  stop_.store(true, std::memory_order_release);
  generation_.fetch_add(1, std::memory_order_acq_rel);
  generation_.notify_all();
  for (auto& t : threads_) t.join();
}

void ThreadPool::chunk(int index, int* begin, int* end) const {
  const long long n = n_;
  *begin = static_cast<int>(n * index / size_);
  *end = static_cast<int>(n * (index + 1) / size_);
}

void ThreadPool::take_items() {
  for (int i = next_item_.fetch_add(1, std::memory_order_relaxed); i < n_;
       i = next_item_.fetch_add(1, std::memory_order_relaxed))
    task_(ctx_, i, i + 1);
}

void ThreadPool::run(int n, Task task, void* ctx, bool one_at_a_time) {
  task_ = task;
  ctx_ = ctx;
  n_ = n;
  one_at_a_time_ = one_at_a_time;
  next_item_.store(0, std::memory_order_relaxed);
  remaining_.store(size_ - 1, std::memory_order_relaxed);
  generation_.fetch_add(1, std::memory_order_acq_rel);
  generation_.notify_all();
  if (one_at_a_time) {
    take_items();
  } else {
    int b = 0, e = 0;
    chunk(0, &b, &e);
    if (b < e) task(ctx, b, e);
  }
  for (int spin = 0; remaining_.load(std::memory_order_acquire) != 0; ++spin) {
    if (spin < kSpins) {
      cpu_relax();
    } else {
      int r = remaining_.load(std::memory_order_acquire);
      if (r != 0) remaining_.wait(r, std::memory_order_acquire);
    }
  }
}

void ThreadPool::worker(int index) {
  std::uint64_t seen = 0;
  for (;;) {
    std::uint64_t g = generation_.load(std::memory_order_acquire);
    for (int spin = 0; g == seen; ++spin) {
      if (spin < kSpins) {
        cpu_relax();
      } else {
        generation_.wait(seen, std::memory_order_acquire);
      }
      g = generation_.load(std::memory_order_acquire);
    }
    seen = g;
    if (stop_.load(std::memory_order_acquire)) return;
    if (one_at_a_time_) {
      take_items();
    } else {
      int b = 0, e = 0;
      chunk(index, &b, &e);
      if (b < e) task_(ctx_, b, e);
    }
    if (remaining_.fetch_sub(1, std::memory_order_acq_rel) == 1) remaining_.notify_one();
  }
}

}  // namespace drape::runtime
