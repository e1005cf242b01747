#include "sim/joint_drivers.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "firmware_bridge/protocol.hpp"

namespace sim {

JointDriverBank::JointDriverBank(const fb::BridgeConfig& config, const std::vector<std::string>& joint_names)
    : model_(fb::BridgeModel::from_config(config)) {
  bus_joints_.resize(size_t(model_.n_buses));
  for (size_t j = 0; j < joint_names.size(); ++j) {
    const int c = config.joint_index(joint_names[j]);
    if (c < 0)
      throw std::runtime_error(fmt::format("{}: joint '{}' has no bus entry", config.source, joint_names[j]));
    config_index_.push_back(c);
    drivers_.emplace_back(model_.driver_config(c));
    bus_joints_[size_t(model_.joints[size_t(c)].bus)].push_back(int(j));
  }
}

void JointDriverBank::deliver(int bus, const fb::CanFrame& f, uint64_t now_us) noexcept {
  for (int j : bus_joints_[size_t(bus)]) drivers_[size_t(j)].on_frame(f, now_us);
}

void JointDriverBank::enable(uint64_t now_us) {
  for (int b = 0; b < model_.n_buses; ++b) {
    fb::make_command(frame_, model_.buses[size_t(b)].mode, 0, fb::Command::kEnable);
    deliver(b, frame_, now_us);
  }
}

std::vector<fb::JointLimits> JointDriverBank::joint_limits() const {
  std::vector<fb::JointLimits> out;
  for (int j = 0; j < size(); ++j) out.push_back(limits(j));
  return out;
}

void JointDriverBank::send(double t, std::span<const fb::Setpoint> setpoints) noexcept {
  const uint64_t now_us = uint64_t(std::llround(t * 1e6));
  ++seq_;
  for (int b = 0; b < model_.n_buses; ++b) {
    const fb::BusModel& bus = model_.buses[size_t(b)];
    if (bus.mode == fb::BusMode::kFd) {
      for (int g = 0; g < bus.n_groups; ++g) {
        fb::begin_group(frame_, bus.groups[size_t(g)], seq_, uint32_t(now_us));
        for (int j : bus_joints_[size_t(b)]) {
          const fb::JointModel& jm = model_.joints[size_t(config_index_[size_t(j)])];
          if (fb::group_of(jm.node_id) != bus.groups[size_t(g)]) continue;
          fb::encode_setpoint_slot(jm.ranges, setpoints[size_t(j)], uint8_t(seq_ & 0xF),
                                   fb::group_slot(frame_, fb::slot_of(jm.node_id)));
        }
        deliver(b, frame_, now_us);
      }
    } else {
      for (int j : bus_joints_[size_t(b)]) {
        const fb::JointModel& jm = model_.joints[size_t(config_index_[size_t(j)])];
        frame_ = fb::CanFrame{};
        frame_.id = fb::can_id::kSetpoint + uint32_t(jm.node_id);
        frame_.len = fb::kSlotLen;
        fb::encode_setpoint_slot(jm.ranges, setpoints[size_t(j)], uint8_t(seq_ & 0xF), frame_.data);
        deliver(b, frame_, now_us);
      }
    }
  }
}

void JointDriverBank::step(uint64_t now_us, const Eigen::Ref<const Eigen::VectorXd>& q,
                           const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> tau) noexcept {
  for (size_t j = 0; j < drivers_.size(); ++j)
    tau[Eigen::Index(j)] = drivers_[j].step(now_us, float(q[Eigen::Index(j)]), float(v[Eigen::Index(j)]));
}

}  // namespace sim
