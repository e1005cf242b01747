#pragma once
// A persistent fork-join pool for the per-node passes (calc, calcDiff).
//
// The worker threads are created once, in the constructor; parallelFor() neither creates threads
// nor allocates. The calling thread takes part in the work, so ThreadPool(2) is the caller plus
// one worker, and ThreadPool(1) runs everything inline.
//
// Scheme: a generation counter published with release semantics wakes the workers (a short spin,
// then a futex wait through std::atomic<int>::wait); items are handed out by an atomic counter
// (fetch_add), a done-items counter tells the caller that the round is over (it does not wait
// for a worker that was not scheduled in time), and a pending-workers counter, checked at the
// start of the next round, keeps a late worker from seeing that round's fields change. Which
// thread evaluates which node varies from round to round, but every node's result is computed
// by the same code from the same inputs into its own data, so results are bit-identical to a
// serial run as long as the per-item function writes only to item-owned memory. Reductions (the
// total cost) are done afterwards by the caller in node order.
#include <atomic>
#include <thread>
#include <vector>

namespace runtime {

class ThreadPool {
 public:
  explicit ThreadPool(int n_threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }

  /// Calls f(i) for i in [0, n), spread over the threads; returns when all calls are done.
  /// Not reentrant; one caller at a time.
  template <class F>
  void parallelFor(int n, F& f) {
    start(n, f);
    finish();
  }

  /// parallelFor in three steps, for a caller that interleaves its own work with the items (the
  /// solver's backward pass consumes node derivatives as they complete): start() hands f(0..n-1)
  /// to the workers, runOne() runs the next unclaimed item on the caller (false when none is
  /// left), finish() runs what is left and waits until every item is done. Items are claimed in
  /// increasing order. Without workers the caller runs every item itself.
  template <class F>
  void start(int n, F& f) {
    begin(n, &ThreadPool::trampoline<F>, static_cast<void*>(&f));
  }
  bool runOne();
  void finish();
  /// Runs items on the caller until done() holds, pausing while all of them are claimed (the one
  /// the caller waits for is running on a worker).
  template <class Pred>
  void helpUntil(Pred done) {
    while (!done())
      if (!runOne()) pause();
  }

 private:
  using Fn = void (*)(void*, int);
  template <class F>
  static void trampoline(void* ctx, int i) {
    (*static_cast<F*>(ctx))(i);
  }
  void begin(int n, Fn fn, void* ctx);
  static void pause();  // one spin-wait pause
  void workerLoop();
  void drain();

  std::vector<std::thread> workers_;
  Fn fn_ = nullptr;
  void* ctx_ = nullptr;
  int n_ = 0;
  alignas(64) std::atomic<int> generation_{0};
  alignas(64) std::atomic<int> next_{0};
  alignas(64) std::atomic<int> done_{0};     // items finished in this round
  alignas(64) std::atomic<int> pending_{0};  // workers not yet checked in for this round
  std::atomic<bool> stop_{false};
};

}  // namespace runtime
