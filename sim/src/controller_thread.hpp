// Wall-clock mode's controller: replan() on a thread of its own, handed the newest state and
// features and handing back the newest policy through LatestBox (no locks, no allocation on the
// sim's 1 kHz path). Requests that arrive while it replans are replaced by newer ones.
#pragma once
#include <atomic>
#include <thread>
#include <vector>

#include "runtime/io/controller.hpp"
#include "runtime/io/policy.hpp"
#include "sim/closed_loop.hpp"

namespace sim::talos {

class ControllerThread {
 public:
  // Starts the thread. initial: the policy in force until the first replan publishes;
  // max_replans: the log's capacity (reserved here).
  ControllerThread(runtime::io::Controller& controller, const runtime::io::MeasuredState& x,
                   const runtime::io::ImageFeatures& features, const runtime::io::Policy& initial, size_t max_replans);
  ~ControllerThread();
  ControllerThread(const ControllerThread&) = delete;
  ControllerThread& operator=(const ControllerThread&) = delete;

  void request(const runtime::io::MeasuredState& x, const runtime::io::ImageFeatures& features);
  // The newest published policy, or nullptr if none has been since the last call.
  const runtime::io::Policy* newest_policy();
  // Joins the thread and returns its replans; once (the destructor calls it if it was not).
  std::vector<RunLog::Replan> stop();

 private:
  struct Request {
    runtime::io::MeasuredState x;
    runtime::io::ImageFeatures features;
  };
  void loop();

  runtime::io::Controller& controller_;
  runtime::io::LatestBox<Request> requests_;
  runtime::io::PolicyBox policies_;
  std::atomic<bool> stop_{false};
  std::vector<RunLog::Replan> replans_;  // written by the thread only, until it is joined
  std::thread thread_;
};

}  // namespace sim::talos
