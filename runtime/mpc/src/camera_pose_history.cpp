#include "mpc/camera_pose_history.hpp"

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
  s.q = Eigen::Quaterniond(R_WC);
  ++count_;
}

bool CameraPoseHistory::at(double t, Eigen::Vector3d& p_WC, Eigen::Matrix3d& R_WC) const {
  if (count_ == 0) return false;
  int k = 0;  // the first record after t
  while (k < count_ && fromOldest(k).t <= t) ++k;
  if (k == 0 || k == count_) {
    const Sample& s = fromOldest(k == 0 ? 0 : count_ - 1);
    p_WC = s.p;
    R_WC = s.q.toRotationMatrix();
    return true;
  }
  const Sample &a = fromOldest(k - 1), &b = fromOldest(k);
  const double s = (t - a.t) / (b.t - a.t);
  p_WC = a.p + s * (b.p - a.p);
  R_WC = a.q.slerp(s, b.q).toRotationMatrix();
  return true;
}

}  // namespace mpc
