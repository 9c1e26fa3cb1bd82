#include "sw/util/thread_pool.hpp"

#include <chrono>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace rheosim {

namespace {

// How long a thread polls before it blocks: longer than the gap between a step's sections
// and, where a co-simulation's step has one section (the fixed-point datapath's element pass
// of the default scenario, about 100 us apart), than a step; short enough that an idle pool
// gives its cores back within a fraction of a millisecond. Blocking between such steps cost
// a wake-up each time, and one run in four or five lost the second thread's gain (20 us:
// 111-140 us a step, 200 us: 102-112).
constexpr std::chrono::microseconds kSpin{200};
// After this long the polling gives the core away every 64 polls, to any other thread that is
// ready: another pool's worker (the golden model and a float64 datapath each have one) must
// not lose its core to this one's waiting. On 20^3 points in float64 on two threads, polling
// 200 us without yielding took 598-649 us a step, 20 us 535-542, this 501-516.
constexpr std::chrono::microseconds kSpinBeforeYielding{20};

void relax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#else
  std::this_thread::yield();
#endif
}

// Polls `done` until it holds or kSpin has passed; true if it holds.
template <class Done>
bool spin_until(const Done& done) {
  const auto start = std::chrono::steady_clock::now();
  const auto yielding = start + kSpinBeforeYielding, until = start + kSpin;
  for (int i = 0;; ++i) {
    if (done()) return true;
    if (i % 64 == 63) {
      const auto now = std::chrono::steady_clock::now();
      if (now > until) return done();
      if (now > yielding) std::this_thread::yield();
    }
    relax();
  }
}

}  // namespace

ThreadPool::ThreadPool(unsigned threads) : next_(threads > 0 ? threads : 1) {
  for (unsigned t = 1; t < threads; ++t)
    workers_.emplace_back([this, t] { work(t); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  start_.notify_all();
  for (std::thread& t : workers_)
    t.join();
}

unsigned ThreadPool::hardware_threads() {
  const unsigned n = std::thread::hardware_concurrency();
  return n > 0 ? n : 1;
}

// Takes tasks until none are left: its own block's first, then the others' in turn. Called
// with the mutex unlocked.
void ThreadPool::run_tasks(unsigned self) {
  const std::size_t threads = next_.size();
  for (std::size_t b = 0; b < threads; ++b) {
    const std::size_t block = (self + b) % threads;
    const std::size_t first = tasks_ * block / threads, last = tasks_ * (block + 1) / threads;
    for (;;) {
      const std::size_t task = first + next_[block].fetch_add(1);
      if (task >= last) break;
      (*task_)(task);
      std::lock_guard<std::mutex> lock(mutex_);
      if (++finished_ == tasks_) done_.notify_all();
    }
  }
}

void ThreadPool::work(unsigned self) {
  std::size_t seen = 0;
  for (;;) {
    spin_until([&] { return stop_.load() || generation_.load() != seen; });
    {
      std::unique_lock<std::mutex> lock(mutex_);
      start_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      // A section that ended while this worker waited for the mutex is over: its caller may
      // have returned, and the next section will reset the blocks' counters and its count of
      // tasks under a worker that ran on with this one's. Only a worker counted busy before
      // the section ends takes part in it (the caller waits for it), so the count and the
      // blocks it reads stay this section's.
      if (finished_ == tasks_) continue;
      ++busy_;
    }
    run_tasks(self);
    std::lock_guard<std::mutex> lock(mutex_);
    if (--busy_ == 0) done_.notify_all();
  }
}

void ThreadPool::for_each(std::size_t tasks, const std::function<void(std::size_t)>& task) {
  if (workers_.empty() || tasks <= 1) {
    for (std::size_t i = 0; i < tasks; ++i)
      task(i);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    task_ = &task;
    tasks_ = tasks;
    for (std::atomic<std::size_t>& n : next_)
      n = 0;
    finished_ = 0;
    ++generation_;
  }
  start_.notify_all();
  run_tasks(0);
  // Wait until every task has finished and every worker has left this section, so that the
  // next section's counters are not touched by a late worker of this one (a worker that
  // comes to this section after it ended does not join it: work()).
  spin_until([&] { return finished_.load() == tasks && busy_.load() == 0; });
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, [&] { return finished_ == tasks_ && busy_ == 0; });
  task_ = nullptr;
}

}  // namespace rheosim
