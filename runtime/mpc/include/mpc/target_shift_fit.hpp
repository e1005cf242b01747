#pragma once
// The visual targets' world position from one camera frame: the task's four points are a rigid
// pattern of known shape (a marker of known size), so a frame that sees two or more of them fixes
// where the pattern is, its depth included. Back-projecting each point at the depth of its last
// estimate (the method before the twelfth session) leaves the error along each ray unobserved
// until the camera moves across it. The fit is on the pattern's translation: its orientation is
// the task's (a rotation would add three unknowns to the same Gauss-Newton). No allocation.
#include <Eigen/Core>

#include "mpc/task.hpp"
#include "runtime/io/image_features.hpp"

namespace mpc {

struct TargetShiftFit {
  bool ok = false;       // false: fewer than two points seen in front of the camera, or no convergence
  int points = 0;        // seen points used
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();  // m, world, of the task's points
  double rms_px = 0;     // image residual at the fit
};

/// Gauss-Newton on the image residuals of the seen points over the shift (world, m) of the
/// pattern pattern_W (3 x 4, the task's points), from shift0, for a camera at (p_WC, R_WC).
TargetShiftFit fitTargetShift(const CameraSpec& camera, const Eigen::Vector3d& p_WC, const Eigen::Matrix3d& R_WC,
                              const Eigen::Matrix<double, 3, 4>& pattern_W, const runtime::io::ImageFeatures& features,
                              const Eigen::Vector3d& shift0);

}  // namespace mpc
