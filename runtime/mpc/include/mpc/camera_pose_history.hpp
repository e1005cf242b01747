#pragma once
// The camera's world pose at the last measured states, so that a frame's features are
// back-projected from where the camera was at the frame's exposure, not from where it is when
// they arrive: with one frame of latency, the camera's motion during the reach put the target
// estimates so far off that the window's visual cost rose from 65 to 8750. Fixed capacity, no
// allocation.
#include <Eigen/Geometry>
#include <array>

namespace mpc {

class CameraPoseHistory {
 public:
  static constexpr int kCapacity = 16;  // half a second of replans at 30 Hz

  void clear() { count_ = 0; }
  /// Records the pose at time t. A time not after the newest record's starts a new history.
  void add(double t, const Eigen::Vector3d& p_WC, const Eigen::Matrix3d& R_WC);
  /// The pose at time t: interpolated between the records around t (the rotation by slerp), the
  /// oldest or newest record's outside them. False, outputs untouched, if there is no record.
  bool at(double t, Eigen::Vector3d& p_WC, Eigen::Matrix3d& R_WC) const;

 private:
  struct Sample {
    double t = 0;
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // as measured: a pose at a record's time is its own
  };
  const Sample& fromOldest(int k) const { return samples_[(head_ + k) % kCapacity]; }

  std::array<Sample, kCapacity> samples_{};
  int head_ = 0;   // the oldest record
  int count_ = 0;
};

}  // namespace mpc
