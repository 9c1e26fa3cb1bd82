// The thread pool runs every task of a section exactly once and returns only when all have
// finished, whether its workers are still spinning from the last section or asleep; each thread
// starts on its own block of tasks, and takes the others' when its own are done.

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "sw/util/thread_pool.hpp"

namespace rheosim {
namespace {

TEST(ThreadPool, RunsEveryTaskOnceAndWaitsForAll) {
  for (unsigned threads : {1u, 2u, 4u}) {
    ThreadPool pool(threads);
    EXPECT_EQ(pool.threads(), threads);
    for (int section = 0; section < 60; ++section) {
      const std::size_t tasks = 1 + static_cast<std::size_t>(section % 7);
      std::vector<std::atomic<int>> runs(tasks);
      for (std::atomic<int>& r : runs)
        r = 0;
      pool.for_each(tasks, [&](std::size_t i) {
        // Late tasks take a while, so that the caller runs out of tasks before they finish.
        if (i + 1 == tasks) std::this_thread::sleep_for(std::chrono::microseconds(300));
        runs[i].fetch_add(1);
      });
      for (std::size_t i = 0; i < tasks; ++i)
        ASSERT_EQ(runs[i].load(), 1)
            << threads << " threads, section " << section << ", task " << i;
      // Now and then a pause longer than the workers spin, so that they fall asleep.
      if (section % 10 == 9) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
}

// Which thread ran each task of one section of `tasks` (task(i) runs before its thread is
// recorded).
template <class Task>
std::vector<std::thread::id> runners(ThreadPool& pool, std::size_t tasks, const Task& task) {
  std::vector<std::thread::id> by(tasks);
  std::mutex m;
  pool.for_each(tasks, [&](std::size_t i) {
    task(i);
    std::lock_guard<std::mutex> lock(m);
    by[i] = std::this_thread::get_id();
  });
  return by;
}

// Waits until `done` holds, or 10 s: a broken pool fails the test instead of hanging it.
template <class Done>
bool wait_for(const Done& done) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!done()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::yield();
  }
  return true;
}

TEST(ThreadPool, EachThreadStartsOnItsOwnBlockOfTasks) {
  // Two threads, eight tasks: the caller's block is tasks 0-3, the worker's 4-7. Task 0 waits
  // until task 4 has begun, and task 4 until task 1 has: with the blocks the caller runs 0
  // and then 1 while the worker runs 4, every section. A pool that hands tasks out in order
  // gives task 1 to the worker while the caller waits in task 0.
  ThreadPool pool(2);
  const std::thread::id caller = std::this_thread::get_id();
  for (int section = 0; section < 20; ++section) {
    std::atomic<bool> began[8] = {};
    std::atomic<bool> timed_out{false};
    const std::vector<std::thread::id> by = runners(pool, 8, [&](std::size_t i) {
      began[i] = true;
      if (i == 0 && !wait_for([&] { return began[4].load(); })) timed_out = true;
      if (i == 4 && !wait_for([&] { return began[1].load(); })) timed_out = true;
    });
    ASSERT_FALSE(timed_out) << "section " << section;
    EXPECT_EQ(by[0], caller) << "section " << section;
    EXPECT_EQ(by[1], caller) << "section " << section;
    EXPECT_NE(by[4], caller) << "section " << section;
  }
}

TEST(ThreadPool, AThreadDoneWithItsBlockTakesTheOthersTasks) {
  // Task 4, the first of the worker's block, waits until tasks 5-7 have finished: whichever
  // thread runs it, only the other can run them meanwhile, from a block not its own.
  ThreadPool pool(2);
  for (int section = 0; section < 20; ++section) {
    std::atomic<int> finished_after_4{0};
    std::atomic<bool> timed_out{false};
    const std::vector<std::thread::id> by = runners(pool, 8, [&](std::size_t i) {
      if (i == 4 && !wait_for([&] { return finished_after_4.load() == 3; })) timed_out = true;
      if (i > 4) ++finished_after_4;
    });
    ASSERT_FALSE(timed_out) << "section " << section;
    for (std::size_t i = 5; i < 8; ++i)
      EXPECT_NE(by[i], by[4]) << "section " << section << ", task " << i;
  }
}

TEST(ThreadPool, SectionsOfChangingSizeRunEachTaskOnce) {
  // Short sections back to back, their sizes changing, with as many threads as tasks or more:
  // a worker that arrives after a section has ended must not take part in the next with the
  // last one's count of tasks (it would run a task twice and leave another out).
  for (unsigned threads : {2u, 4u}) {
    ThreadPool pool(threads);
    const std::size_t sizes[] = {2, 7, 3, 5, 2, 8, 4};
    for (int section = 0; section < 20000; ++section) {
      const std::size_t tasks = sizes[static_cast<std::size_t>(section) % 7];
      std::vector<std::atomic<int>> runs(tasks);
      for (std::atomic<int>& r : runs)
        r = 0;
      pool.for_each(tasks, [&](std::size_t i) { runs[i].fetch_add(1); });
      for (std::size_t i = 0; i < tasks; ++i)
        ASSERT_EQ(runs[i].load(), 1)
            << threads << " threads, section " << section << ", task " << i;
    }
  }
}

}  // namespace
}  // namespace rheosim
