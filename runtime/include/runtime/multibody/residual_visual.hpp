#pragma once
// Image-based visual servoing (seed paper eq. 19-25): n world points P_i, seen by a pinhole
// camera on the camera frame C (optical axes: z forward, x right, y down), features
//   s_i = (x_i, y_i) = (X/Z, Y/Z) of p_C = R_WC^T (P_i - p_WC)    (normalized coordinates), or
//   s_i = (cx + fx x_i, cy + fy y_i)                              (pixels, default),
// residual e = s - s* (2n), s* given in the same units.
// Jacobian: de/dq = K L(x, y, Z) J_C (J_C: the camera's local 6 x nv Jacobian, camera velocity
// [v; w] in its own axes; L the 2 x 6 interaction matrix of a point per eq. 22; K = diag(fx, fy)
// in pixels, I in normalized units), de/dv = 0, de/du = 0. (Eq. 24 of the paper writes Le Jc in
// the velocity columns; the feature depends on q, so it belongs in the configuration columns.)
#include <vector>

#include "runtime/multibody/residual.hpp"

namespace runtime {

struct PinholeCamera {
  double width = 640, height = 480;  // pixels
  double fx = 525, fy = 525;         // pixels
  double cx = 320, cy = 240;         // pixels
};

class ResidualVisualPoints final : public Residual {
 public:
  /// points_W: 3 x n (m, world); s_star: 2n ([x0, y0, x1, y1, ...]), pixels unless !pixels.
  ResidualVisualPoints(int camera_frame, const Eigen::Matrix3Xd& points_W, const VectorXd& s_star,
                       const PinholeCamera& camera = {}, bool pixels = true);
  void setPoints(const Eigen::Matrix3Xd& points_W);  // same n
  void setDesiredFeatures(ConstVecRef s_star);        // (2n)
  const Eigen::Matrix3Xd& points() const { return P_; }
  const VectorXd& desiredFeatures() const { return s_star_; }
  const PinholeCamera& camera() const { return cam_; }
  bool pixels() const { return pixels_; }
  int frame() const { return frame_; }
  /// Current features s (2n) at d's camera placement; points behind the camera (Z <= z_min)
  /// are clamped to Z = z_min so the residual stays finite.
  void features(const MultibodyData& d, VecRef s) const;
  Needs needs() const override { return {1u << frame_, false, false}; }
  Depends depends() const override { return Depends::Q; }
  void calc(const MultibodyData& d, ConstVecRef x, ConstVecRef u, VecRef r) const override;
  void calcDiff(const MultibodyData& d, ConstVecRef x, ConstVecRef u, MatRef Rx, MatRef Ru) const override;

  static constexpr double kMinDepth = 1e-3;  // m

 private:
  int frame_;
  Eigen::Matrix3Xd P_;
  VectorXd s_star_;
  PinholeCamera cam_;
  bool pixels_;
};

}  // namespace runtime
