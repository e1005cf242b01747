// Lock-free single-writer single-reader hand-off of the latest value (in the spirit of
// realtime_tools' RealtimeThreadSafeBox try_get, without its mutex): the writer fills writer()
// and publish()es; the reader calls update() and then reads read(). Neither side ever blocks or
// copies; a value is never torn. The three slots are allocated once, at construction: default
// values, or copies of a sized prototype (values holding Eigen storage, runtime::io::Policy).
// The runtime's hand-offs (runtime::io::LatestBox) are this one.
#pragma once
#include <atomic>
#include <cstdint>
#include <vector>

namespace fb {

template <class T>
class TripleBuffer {
 public:
  TripleBuffer() : buf_(3) {}
  explicit TripleBuffer(const T& prototype) : buf_(3, prototype) {}
  T& writer() noexcept { return buf_[write_]; }
  void publish() noexcept {
    const uint8_t old = back_.exchange(uint8_t(write_ | kFresh), std::memory_order_acq_rel);
    write_ = old & 3u;
  }
  // Takes the latest published value if there is a new one; returns whether read() changed.
  bool update() noexcept {
    if (!(back_.load(std::memory_order_acquire) & kFresh)) return false;
    const uint8_t old = back_.exchange(front_, std::memory_order_acq_rel);
    front_ = old & 3u;
    return true;
  }
  const T& read() const noexcept { return buf_[front_]; }

 private:
  static constexpr uint8_t kFresh = 4;
  std::vector<T> buf_;
  std::atomic<uint8_t> back_{1};
  uint8_t front_ = 0;  // reader's
  uint8_t write_ = 2;  // writer's
};

}  // namespace fb
