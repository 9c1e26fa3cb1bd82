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

// Which thread ran each task of one section of `tasks`, each taking `duration(i)`.
template <class Duration>
std::vector<std::thread::id> runners(ThreadPool& pool, std::size_t tasks, Duration duration) {
  std::vector<std::thread::id> by(tasks);
  std::mutex m;
  pool.for_each(tasks, [&](std::size_t i) {
    std::this_thread::sleep_for(duration(i));
    std::lock_guard<std::mutex> lock(m);
    by[i] = std::this_thread::get_id();
  });
  return by;
}

TEST(ThreadPool, EachThreadStartsOnItsOwnBlockOfTasks) {
  // Two threads, eight tasks of 5 ms: the caller's block is tasks 0-3, the worker's 4-7. The
  // worker starts well within the 20 ms that the caller's block takes, so neither runs out of
  // its own before the other has finished, and every section splits the same way (a pool
  // that hands tasks out in order alternates them between the threads instead).
  ThreadPool pool(2);
  const std::thread::id caller = std::this_thread::get_id();
  for (int section = 0; section < 3; ++section) {
    const std::vector<std::thread::id> by =
        runners(pool, 8, [](std::size_t) { return std::chrono::milliseconds(5); });
    for (std::size_t i = 0; i < 8; ++i)
      EXPECT_EQ(by[i] == caller, i < 4) << "section " << section << ", task " << i;
  }
}

TEST(ThreadPool, AThreadDoneWithItsBlockTakesTheOthersTasks) {
  // Task 4, the first of the worker's block, takes 50 ms and the others nothing: whichever
  // thread runs it, the other runs tasks 5-7 meanwhile instead of leaving them to it.
  ThreadPool pool(2);
  for (int section = 0; section < 3; ++section) {
    const std::vector<std::thread::id> by =
        runners(pool, 8, [](std::size_t i) { return std::chrono::milliseconds(i == 4 ? 50 : 0); });
    for (std::size_t i = 5; i < 8; ++i)
      EXPECT_NE(by[i], by[4]) << "section " << section << ", task " << i;
  }
}

}  // namespace
}  // namespace rheosim
