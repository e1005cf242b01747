#include "controller_thread.hpp"

#include <chrono>

#include "stopwatch.hpp"

namespace sim::talos {

namespace io = runtime::io;

ControllerThread::ControllerThread(io::Controller& controller, const io::MeasuredState& x,
                                   const io::ImageFeatures& features, const io::Policy& initial, size_t max_replans)
    : controller_(controller), requests_(Request{x, features}), policies_(initial) {
  replans_.reserve(max_replans);
  thread_ = std::thread([this] { loop(); });
}

ControllerThread::~ControllerThread() {
  if (thread_.joinable()) stop();
}

void ControllerThread::loop() {
  while (!stop_.load(std::memory_order_acquire)) {
    if (!requests_.update()) {
      std::this_thread::sleep_for(std::chrono::microseconds(200));
      continue;
    }
    const Request& r = requests_.read();
    const auto t0 = Clock::now();
    io::Policy& out = policies_.writer();
    const io::ReplanStatus st = controller_.replan(r.x, r.features, out);
    const double ms = ms_since(t0);
    replans_.push_back({r.x.t, ms, r.features.frame_id, int(st), controller_.last_report()});
    if (st != io::ReplanStatus::kFailed) policies_.publish();
  }
}

void ControllerThread::request(const io::MeasuredState& x, const io::ImageFeatures& features) {
  Request& r = requests_.writer();
  r.x = x;
  r.features = features;
  requests_.publish();
}

const io::Policy* ControllerThread::newest_policy() { return policies_.update() ? &policies_.read() : nullptr; }

std::vector<RunLog::Replan> ControllerThread::stop() {
  stop_.store(true, std::memory_order_release);
  thread_.join();
  return std::move(replans_);
}

}  // namespace sim::talos
