#include "firmware_bridge/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace fb {

RtStatus lock_memory() {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) return {true, "memory locked (mlockall)"};
  return {false, std::string("mlockall failed: ") + std::strerror(errno) + " (raise RLIMIT_MEMLOCK or run as root)"};
}

RtStatus configure_sched_fifo(int priority) {
  sched_param p{};
  p.sched_priority = priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
  if (rc == 0) return {true, "SCHED_FIFO priority " + std::to_string(priority)};
  return {false, std::string("SCHED_FIFO refused: ") + std::strerror(rc) +
                     " (needs CAP_SYS_NICE or RLIMIT_RTPRIO); running SCHED_OTHER, expect ms-scale jitter"};
}

RtStatus set_thread_affinity(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  const int rc = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
  if (rc == 0) return {true, "pinned to CPU " + std::to_string(cpu)};
  return {false, std::string("CPU pinning to ") + std::to_string(cpu) + " refused: " + std::strerror(rc)};
}

bool apply_realtime(const RtOptions& opt, const char* who) {
  if (!opt.enable) {
    std::fprintf(stderr, "%s: real-time scheduling not requested (SCHED_OTHER)\n", who);
    return true;
  }
  bool all = true;
  for (const RtStatus& s : {lock_memory(), configure_sched_fifo(opt.priority),
                            opt.cpu >= 0 ? set_thread_affinity(opt.cpu) : RtStatus{true, "no CPU pinning"}}) {
    std::fprintf(stderr, "%s: %s%s\n", who, s.ok ? "" : "warning: ", s.message.c_str());
    all &= s.ok;
  }
  return all;
}

}  // namespace fb
