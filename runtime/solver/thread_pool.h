// A small persistent pool of std::threads for the solver's data-parallel
// loops. parallel_for splits a loop into one contiguous chunk per thread;
// parallel_chunks into a few chunks a thread, taken by whichever thread is
// free. Either way the chunks are the same for the same (n, thread count),
// so callers whose chunks write disjoint data get results that do not
// depend on scheduling.
#pragma once
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

namespace drape::runtime {

class ThreadPool {
 public:
  // threads <= 0: std::thread::hardware_concurrency() (at least 1), or 1
  // when the 1-minute load average already fills the cores.
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return size_; }

  // Number of chunks parallel_chunks() will use for n items: kChunksPerThread
  // a thread (fewer where a chunk would be under grain / kChunksPerThread
  // items), or one for a loop shorter than `grain`.
  static constexpr int kChunksPerThread = 8;
  int chunks_for(int n, int grain = 8192) const {
    if (size_ == 1 || n < grain) return 1;
    const int finest = std::max(1, n / std::max(1, grain / kChunksPerThread));
    return std::max(size_, std::min(kChunksPerThread * size_, finest));
  }

  // Like parallel_for, but fn(chunk, begin, end) also gets the chunk index
  // (< chunks_for(n, grain)), for per-chunk outputs merged in chunk order.
  // The chunks are handed out one at a time to whichever thread is free, so
  // a loop whose work gathers in one part of the range (a search where the
  // cloth is folded) still keeps every thread busy; which thread runs a
  // chunk changes nothing, as each chunk writes only its own outputs.
  template <class Fn>
  void parallel_chunks(int n, Fn&& fn, int grain = 8192) {
    if (n <= 0) return;
    const int chunks = chunks_for(n, grain);
    if (chunks == 1) {
      fn(0, 0, n);
      return;
    }
    auto one = [&](int c, int) {
      fn(c, static_cast<int>(static_cast<long long>(n) * c / chunks),
         static_cast<int>(static_cast<long long>(n) * (c + 1) / chunks));
    };
    run(chunks, [](void* ctx, int c, int e) { (*static_cast<decltype(one)*>(ctx))(c, e); }, &one, true);
  }

  // Calls fn(begin, end) on [0, n) in size() contiguous chunks, the calling
  // thread taking the first, and returns when all are done. Loops shorter
  // than `grain` run on the calling thread alone: on a small, shared machine
  // a wake-up costs more than a short loop. fn must not throw and must
  // not call parallel_for itself.
  template <class Fn>
  void parallel_for(int n, Fn&& fn, int grain = 8192) {
    if (n <= 0) return;
    if (size_ == 1 || n < grain) {
      fn(0, n);
      return;
    }
    run(n, [](void* ctx, int b, int e) { (*static_cast<Fn*>(ctx))(b, e); }, &fn, false);
  }

 private:
  using Task = void (*)(void*, int, int);
  // Runs task over [0, n): in size() contiguous chunks, or, when
  // `one_at_a_time`, as task(i, i + 1) for each i, taken by whichever thread
  // is free.
  void run(int n, Task task, void* ctx, bool one_at_a_time);
  void take_items();
  void worker(int index);
  void chunk(int index, int* begin, int* end) const;

  int size_ = 1;
  std::vector<std::thread> threads_;
  // The job being run: written by the caller before `generation_` is bumped.
  Task task_ = nullptr;
  void* ctx_ = nullptr;
  int n_ = 0;
  bool one_at_a_time_ = false;
  std::atomic<int> next_item_{0};
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<int> remaining_{0};
  std::atomic<bool> stop_{false};
};

}  // namespace drape::runtime
