#include "mpc/camera_pose_history.hpp"

#include <algorithm>

namespace mpc {

void CameraPoseHistory::add(double t, const Eigen::Vector3d& p_WC, const Eigen::Matrix3d& R_WC) {
  if (count_ > 0 && t <= fromOldest(count_ - 1).t) count_ = 0;
  if (count_ == kCapacity) {
    head_ = (head_ + 1) % kCapacity;
    --count_;
  }
  Sample& s = samples_[(head_ + count_) % kCapacity];
  s.t = t;
  s.p = p_WC;
  s.R = R_WC;
  ++count_;
}

bool CameraPoseHistory::at(double t, Eigen::Vector3d& p_WC, Eigen::Matrix3d& R_WC) const {
  if (count_ == 0) return false;
  int k = 0;  // the first record after t
  while (k < count_ && fromOldest(k).t <= t) ++k;
  const Sample& before = fromOldest(std::max(k - 1, 0));
  if (k == 0 || k == count_ || before.t == t) {  // the record itself, to the bit
    p_WC = before.p;
    R_WC = before.R;
    return true;
  }
  const Sample& after = fromOldest(k);
  const double s = (t - before.t) / (after.t - before.t);
  p_WC = before.p + s * (after.p - before.p);
  R_WC = Eigen::Quaterniond(before.R).slerp(s, Eigen::Quaterniond(after.R)).toRotationMatrix();
  return true;
}

}  // namespace mpc
