// Real-time set-up of the calling thread. Each call reports a status instead of throwing, so a
// program can run (with a clear warning) where the OS does not grant real-time scheduling.
#pragma once
#include <string>

namespace fb {

struct RtStatus {
  bool ok = false;
  std::string message;  // what was done, or why it was refused
};

RtStatus lock_memory();                        // mlockall(MCL_CURRENT | MCL_FUTURE)
RtStatus configure_sched_fifo(int priority);   // SCHED_FIFO for the calling thread
RtStatus set_thread_affinity(int cpu);         // pin the calling thread to one CPU

struct RtOptions {
  bool enable = true;
  int priority = 80;
  int cpu = 0;  // -1: no pinning
};
// Applies all three; prints one line per step to stderr ("warning: ..." where refused). Returns
// true if every requested step succeeded.
bool apply_realtime(const RtOptions& opt, const char* who);

}  // namespace fb
