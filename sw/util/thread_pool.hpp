#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace rheosim {

// A fixed set of worker threads that run one parallel section at a time: for_each(n, task)
// calls task(0) .. task(n - 1), each exactly once, spread over the workers and the calling
// thread, and returns when all are done. Sections are short (one force pass) and follow each
// other closely, so the workers are not created per section: between sections they poll for
// up to 200 microseconds (yielding the core to any other ready thread after the first 20),
// then wait on a condition variable (a wake-up through it takes as long as a small section).
// Each thread starts on tasks of its own, the same block of consecutive tasks every section
// (the caller the first), and takes from the other blocks when its own is done: a thread then
// mostly works on the same data from section to section, which its core's caches still hold.
class ThreadPool {
 public:
  // `threads` counts the caller: 1 runs everything on the caller, with no worker.
  explicit ThreadPool(unsigned threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  unsigned threads() const { return static_cast<unsigned>(workers_.size()) + 1; }
  void for_each(std::size_t tasks, const std::function<void(std::size_t)>& task);

  // All hardware threads, at least 1.
  static unsigned hardware_threads();

 private:
  void work(unsigned self);
  void run_tasks(unsigned self);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_, done_;
  const std::function<void(std::size_t)>* task_ = nullptr;
  std::size_t tasks_ = 0;  // set under the mutex, before the section's generation
  // Per thread, the next of its block's tasks to take (tasks_ t / threads() onwards for thread
  // t): reset under the mutex, claimed by any thread without it.
  std::vector<std::atomic<std::size_t>> next_;
  // Changed under the mutex only; atomic so that the spinning can read them without it.
  std::atomic<std::size_t> finished_{0};
  std::atomic<std::size_t> generation_{0};
  std::atomic<unsigned> busy_{0};
  std::atomic<bool> stop_{false};
};

}  // namespace rheosim
