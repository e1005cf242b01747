#include "mpc/target_shift_fit.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

namespace mpc {

namespace {
constexpr int kMaxIterations = 20;
constexpr double kStepTolerance = 1e-10;  // m
constexpr double kMinDepth = 0.05;        // m, in front of the optical centre
}  // namespace

TargetShiftFit fitTargetShift(const CameraSpec& camera, const Eigen::Vector3d& p_WC, const Eigen::Matrix3d& R_WC,
                              const Eigen::Matrix<double, 3, 4>& pattern_W, const runtime::io::ImageFeatures& features,
                              const Eigen::Vector3d& shift0) {
  TargetShiftFit fit;
  fit.shift = shift0;
  const int n = std::min(features.n_points, 4);
  for (int i = 0; i < n; ++i) fit.points += features.points[i].seen ? 1 : 0;
  if (fit.points < 2) return fit;  // one point leaves its depth free
  for (int it = 0; it < kMaxIterations; ++it) {
    Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
    Eigen::Vector3d Jtr = Eigen::Vector3d::Zero();
    double sq = 0;
    for (int i = 0; i < n; ++i) {
      if (!features.points[i].seen) continue;
      const Eigen::Vector3d p_C = R_WC.transpose() * (pattern_W.col(i) + fit.shift - p_WC);
      if (p_C.z() < kMinDepth) return fit;  // behind the camera: no projection to fit
      const double iz = 1.0 / p_C.z();
      const Eigen::Vector2d r(camera.fx * p_C.x() * iz + camera.cx - features.points[i].u,
                              camera.fy * p_C.y() * iz + camera.cy - features.points[i].v);
      Eigen::Matrix<double, 2, 3> d_pix_d_pC;
      d_pix_d_pC << camera.fx * iz, 0, -camera.fx * p_C.x() * iz * iz,  //
          0, camera.fy * iz, -camera.fy * p_C.y() * iz * iz;
      const Eigen::Matrix<double, 2, 3> J = d_pix_d_pC * R_WC.transpose();  // d p_C / d shift = R_WC^T
      JtJ.noalias() += J.transpose() * J;
      Jtr.noalias() += J.transpose() * r;
      sq += r.squaredNorm();
    }
    fit.rms_px = std::sqrt(sq / fit.points);
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(JtJ);
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return fit;
    const Eigen::Vector3d step = -ldlt.solve(Jtr);
    if (!step.allFinite()) return fit;
    fit.shift += step;
    if (step.norm() < kStepTolerance) {
      fit.ok = true;
      return fit;
    }
  }
  return fit;
}

}  // namespace mpc
