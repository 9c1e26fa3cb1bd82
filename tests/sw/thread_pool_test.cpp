// The thread pool runs every task of a section exactly once and returns only when all have
// finished, whether its workers are still spinning from the last section or asleep.

#include <atomic>
#include <chrono>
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

}  // namespace
}  // namespace rheosim
