#pragma once

// A first-in first-out queue on a ring of slots that grows by doubling and never frees: the
// blocks' pipelines and FIFOs push and pop every cycle, which std::deque pays for with an
// allocation every few elements.

#include <cstddef>
#include <utility>
#include <vector>

namespace rheosim::hw::structural {

template <class T>
class Ring {
 public:
  bool empty() const { return size_ == 0; }
  std::size_t size() const { return size_; }
  T& front() { return slots_[head_]; }
  const T& front() const { return slots_[head_]; }
  T& back() { return slots_[index(size_ - 1)]; }
  const T& back() const { return slots_[index(size_ - 1)]; }
  T& operator[](std::size_t i) { return slots_[index(i)]; }
  const T& operator[](std::size_t i) const { return slots_[index(i)]; }

  void push_back(T value) {
    if (size_ == slots_.size()) grow();
    slots_[index(size_)] = std::move(value);
    ++size_;
  }
  void pop_front() {
    head_ = index(1);
    --size_;
  }
  void clear() { head_ = size_ = 0; }

 private:
  std::size_t index(std::size_t i) const {
    const std::size_t j = head_ + i;
    return j < slots_.size() ? j : j - slots_.size();
  }
  void grow() {
    std::vector<T> bigger(slots_.empty() ? 8 : 2 * slots_.size());
    for (std::size_t i = 0; i < size_; ++i)
      bigger[i] = std::move(slots_[index(i)]);
    slots_.swap(bigger);
    head_ = 0;
  }

  std::vector<T> slots_;
  std::size_t head_ = 0, size_ = 0;
};

}  // namespace rheosim::hw::structural
