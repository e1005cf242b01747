#include "runtime/thread_pool.hpp"

#include <algorithm>
#include <stdexcept>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define RUNTIME_CPU_RELAX() _mm_pause()
#else
#define RUNTIME_CPU_RELAX() ((void)0)
#endif

namespace runtime {

namespace {
// Spin before sleeping on the futex: 1000 pauses are ~10-50 us depending on the CPU's pause
// latency; short enough not to steal a shared core for long during the serial backward pass,
// long enough to catch back-to-back rounds.
constexpr int kSpinIterations = 1000;
}  // namespace

template <class Pred>
static void spinThenWait(std::atomic<int>& a, Pred done) {
  int spins = 0;
  for (int v = a.load(std::memory_order_acquire); !done(v); v = a.load(std::memory_order_acquire)) {
    if (++spins < kSpinIterations) {
      RUNTIME_CPU_RELAX();
    } else {
      a.wait(v, std::memory_order_acquire);
    }
  }
}

ThreadPool::ThreadPool(int n_threads) {
  if (n_threads < 1) throw std::invalid_argument("ThreadPool: n_threads < 1");
  workers_.reserve(static_cast<std::size_t>(n_threads - 1));
  for (int i = 1; i < n_threads; ++i) workers_.emplace_back([this] { workerLoop(); });
}

ThreadPool::~ThreadPool() {
  spinThenWait(pending_, [](int p) { return p == 0; });
  stop_.store(true, std::memory_order_relaxed);
  generation_.fetch_add(1, std::memory_order_release);
  generation_.notify_all();
  for (auto& w : workers_) w.join();
}

void ThreadPool::pause() { RUNTIME_CPU_RELAX(); }

bool ThreadPool::runOne() {
  const int i = next_.fetch_add(1, std::memory_order_relaxed);
  if (i >= n_) return false;
  fn_(ctx_, i);
  // release: the item's writes are visible to the caller once it sees the count.
  if (done_.fetch_add(1, std::memory_order_acq_rel) + 1 == n_) done_.notify_one();
  return true;
}

void ThreadPool::drain() {
  while (runOne()) {
  }
}

void ThreadPool::begin(int n, Fn fn, void* ctx) {
  // Every worker must have left the previous round before its fields are overwritten. This
  // wait is normally free: the workers check in right after the previous round's last item,
  // long before the next round (the serial backward pass runs in between).
  spinThenWait(pending_, [](int p) { return p == 0; });
  fn_ = fn;
  ctx_ = ctx;
  n_ = std::max(n, 0);
  next_.store(0, std::memory_order_relaxed);
  done_.store(0, std::memory_order_relaxed);
  if (workers_.empty() || n_ <= 1) return;  // the caller alone: no wake-up
  pending_.store(static_cast<int>(workers_.size()), std::memory_order_relaxed);
  generation_.fetch_add(1, std::memory_order_release);  // publishes fn_, ctx_, n_, next_, done_
  generation_.notify_all();
}

void ThreadPool::finish() {
  drain();
  // Wait for the items, not for the workers: a worker that was descheduled and never started
  // this round does not hold the caller back.
  const int n = n_;
  spinThenWait(done_, [n](int d) { return d == n; });
}

void ThreadPool::workerLoop() {
  int seen = 0;
  for (;;) {
    int spins = 0;
    int g = generation_.load(std::memory_order_acquire);
    while (g == seen) {
      if (++spins < kSpinIterations) {
        RUNTIME_CPU_RELAX();
      } else {
        generation_.wait(seen, std::memory_order_acquire);
      }
      g = generation_.load(std::memory_order_acquire);
    }
    seen = g;
    if (stop_.load(std::memory_order_relaxed)) return;
    drain();
    if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) pending_.notify_one();
  }
}

}  // namespace runtime
