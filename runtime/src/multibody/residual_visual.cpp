#include "runtime/multibody/residual_visual.hpp"

#include <algorithm>
#include <stdexcept>

#include "so3.hpp"

namespace runtime {

ResidualVisualPoints::ResidualVisualPoints(int camera_frame, const Eigen::Matrix3Xd& points_W, const VectorXd& s_star,
                                           const PinholeCamera& camera, bool pixels)
    : Residual("visual_points", 2 * static_cast<int>(points_W.cols())),
      frame_(camera_frame),
      P_(points_W),
      cam_(camera),
      pixels_(pixels) {
  if (camera_frame < 0 || camera_frame >= 32) throw std::invalid_argument("ResidualVisualPoints: bad frame index");
  if (points_W.cols() == 0) throw std::invalid_argument("ResidualVisualPoints: no points");
  if (!(cam_.fx > 0 && cam_.fy > 0)) throw std::invalid_argument("ResidualVisualPoints: focal lengths must be positive");
  setDesiredFeatures(s_star);
}

void ResidualVisualPoints::setPoints(const Eigen::Matrix3Xd& points_W) {
  if (points_W.cols() != P_.cols()) throw std::invalid_argument("ResidualVisualPoints::setPoints: point count changed");
  P_ = points_W;
}

void ResidualVisualPoints::setDesiredFeatures(ConstVecRef s_star) {
  if (s_star.size() != nr())
    throw std::invalid_argument("ResidualVisualPoints: s_star has " + std::to_string(s_star.size()) + " entries, expected " +
                                std::to_string(nr()));
  s_star_ = s_star;
}

namespace {
// The point in the camera frame (unclamped) and its depth for the projection (clamped).
Eigen::Vector3d inCamera(const MultibodyData& d, int f, const Eigen::Vector3d& P, double& Zc) {
  const Eigen::Vector3d pc = d.frameRotation(f).transpose() * (P - d.framePosition(f));
  Zc = std::max(pc.z(), ResidualVisualPoints::kMinDepth);
  return pc;
}
}  // namespace

void ResidualVisualPoints::features(const MultibodyData& d, VecRef s) const {
  for (Eigen::Index i = 0; i < P_.cols(); ++i) {
    double Zc;
    const Eigen::Vector3d pc = inCamera(d, frame_, P_.col(i), Zc);
    const double x = pc.x() / Zc, y = pc.y() / Zc;
    s[2 * i] = pixels_ ? cam_.cx + cam_.fx * x : x;
    s[2 * i + 1] = pixels_ ? cam_.cy + cam_.fy * y : y;
  }
}

void ResidualVisualPoints::calc(const MultibodyData& d, ConstVecRef, ConstVecRef, VecRef r) const {
  features(d, r);
  r -= s_star_;
}

void ResidualVisualPoints::calcDiff(const MultibodyData& d, ConstVecRef, ConstVecRef, MatRef Rx, MatRef Ru) const {
  // e_i' = K L(x, y, Z) v_C with v_C = J_C dq the camera's [v; w] in its own axes (eq. 21-23)
  const auto J = d.frameJacobian(frame_);
  const double kx = pixels_ ? cam_.fx : 1.0, ky = pixels_ ? cam_.fy : 1.0;
  for (Eigen::Index i = 0; i < P_.cols(); ++i) {
    double Zc;
    const Eigen::Vector3d pc = inCamera(d, frame_, P_.col(i), Zc);
    const double x = pc.x() / Zc, y = pc.y() / Zc;
    const bool clamped = pc.z() < kMinDepth;
    // A fixed world point seen from a camera moving with [v; w]: p_C' = -v + p_C x w, and
    // (x, y)' = [[1, 0, -x], [0, 1, -y]] p_C' / Z (the depth term drops when Z is clamped).
    // For Z > kMinDepth this is L of eq. 22: [[-1/Z, 0, x/Z, xy, -(1+x^2), y], [0, -1/Z, y/Z, 1+y^2, -xy, -x]].
    Eigen::Matrix<double, 3, 6> dp;
    dp << -Eigen::Matrix3d::Identity(), so3::skew(pc);
    Eigen::Matrix<double, 2, 3> P;
    P << 1, 0, clamped ? 0 : -x, 0, 1, clamped ? 0 : -y;
    Eigen::Matrix<double, 2, 6> L = P * dp / Zc;
    L.row(0) *= kx;
    L.row(1) *= ky;
    Rx.middleRows(2 * i, 2).leftCols(d.nv).noalias() = L * J;
  }
  Rx.rightCols(d.nv).setZero();
  Ru.setZero();
}

}  // namespace runtime
