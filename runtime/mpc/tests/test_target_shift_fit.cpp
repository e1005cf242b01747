// The target pattern's shift is recovered from one frame (its depth too, which a back-projection
// at the last estimate's depth leaves where it was), needs two points, and stays within
// millimetres under the camera variant's pixel noise.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

#include "mpc/target_shift_fit.hpp"

namespace {

struct View {
  mpc::Task task = mpc::loadTask(std::filesystem::path(MPC_TASKS_DIR) / "paper.yaml");
  Eigen::Matrix<double, 3, 4> pattern;
  // The pose the task's desired image positions were computed from (paper.yaml): optical centre
  // at (0.25, -0.15, 1.40) m, pitched 0.75 rad down, x axis along -y_W.
  Eigen::Vector3d p_WC{0.25, -0.15, 1.40};
  Eigen::Matrix3d R_WC;

  View() {
    for (int i = 0; i < 4; ++i) pattern.col(i) = task.visual.points_W[i];
    const Eigen::Vector3d z(std::cos(0.75), 0, -std::sin(0.75)), x(0, -1, 0);
    R_WC << x, z.cross(x), z;
  }
  Eigen::Vector2d project(const Eigen::Vector3d& p_W) const {
    const Eigen::Vector3d p = R_WC.transpose() * (p_W - p_WC);
    const auto& c = task.camera;
    return {c.fx * p.x() / p.z() + c.cx, c.fy * p.y() / p.z() + c.cy};
  }
  runtime::io::ImageFeatures featuresOf(const Eigen::Vector3d& shift) const {
    runtime::io::ImageFeatures f;
    f.n_points = 4;
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector2d s = project(pattern.col(i) + shift);
      f.points[i] = {s.x(), s.y(), true};
    }
    return f;
  }
  // The old estimate: each measured ray at the depth of the unshifted point.
  double backProjectionError(const runtime::io::ImageFeatures& f, const Eigen::Vector3d& shift) const {
    double worst = 0;
    for (int i = 0; i < 4; ++i) {
      const auto& c = task.camera;
      const double depth = (R_WC.transpose() * (pattern.col(i) - p_WC)).z();
      const Eigen::Vector3d ray((f.points[i].u - c.cx) / c.fx, (f.points[i].v - c.cy) / c.fy, 1.0);
      worst = std::max(worst, (p_WC + R_WC * (depth * ray) - pattern.col(i) - shift).norm());
    }
    return worst;
  }
};

TEST(TargetShiftFit, RecoversTheShiftAndItsDepthFromOneFrame) {
  const View v;
  const std::array<Eigen::Vector3d, 5> shifts{Eigen::Vector3d(0.10, 0, 0), Eigen::Vector3d(-0.10, 0, 0),
                                              Eigen::Vector3d(0, 0.10, 0), Eigen::Vector3d(0, -0.10, 0),
                                              Eigen::Vector3d(0.05, -0.04, 0.03)};
  for (const Eigen::Vector3d& shift : shifts) {
    const runtime::io::ImageFeatures f = v.featuresOf(shift);
    const mpc::TargetShiftFit fit = mpc::fitTargetShift(v.task.camera, v.p_WC, v.R_WC, v.pattern, f, Eigen::Vector3d::Zero());
    ASSERT_TRUE(fit.ok);
    EXPECT_EQ(fit.points, 4);
    EXPECT_LT((fit.shift - shift).norm(), 1e-9) << shift.transpose();
    EXPECT_LT(fit.rms_px, 1e-6);
    const double old_error = v.backProjectionError(f, shift);
    std::printf("[ shift %+.2f %+.2f %+.2f m ] fit error %.1e m; back-projection at the old depth %.3f m off\n",
                shift.x(), shift.y(), shift.z(), (fit.shift - shift).norm(), old_error);
    if (shift.y() == 0) {  // the optical axis is 43 degrees off x: most of an x shift is depth
      EXPECT_GT(old_error, 0.05) << shift.transpose();
    }
  }
}

TEST(TargetShiftFit, NeedsTwoPointsInFrontOfTheCamera) {
  const View v;
  const Eigen::Vector3d shift(-0.10, 0.02, 0);
  runtime::io::ImageFeatures f = v.featuresOf(shift);
  f.points[0].seen = f.points[1].seen = false;
  mpc::TargetShiftFit fit = mpc::fitTargetShift(v.task.camera, v.p_WC, v.R_WC, v.pattern, f, Eigen::Vector3d::Zero());
  ASSERT_TRUE(fit.ok) << "points 2 and 3";
  EXPECT_LT((fit.shift - shift).norm(), 1e-9);
  f.points[2].seen = false;
  fit = mpc::fitTargetShift(v.task.camera, v.p_WC, v.R_WC, v.pattern, f, Eigen::Vector3d::Zero());
  EXPECT_FALSE(fit.ok) << "one point leaves its depth free";
  EXPECT_EQ(fit.points, 1);
  EXPECT_EQ(fit.shift, Eigen::Vector3d::Zero()) << "the start is kept";
  const Eigen::Vector3d behind = -1.0 * (v.R_WC.col(2)) - v.pattern.col(0) + v.p_WC;  // point 0 1 m behind
  fit = mpc::fitTargetShift(v.task.camera, v.p_WC, v.R_WC, v.pattern, v.featuresOf(Eigen::Vector3d::Zero()), behind);
  EXPECT_FALSE(fit.ok) << "started with a point behind the camera";
}

TEST(TargetShiftFit, StaysWithinMillimetresUnderHalfAPixelOfNoise) {
  const View v;
  const Eigen::Vector3d shift(-0.10, 0, 0);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.5);
  double worst = 0, sum = 0;
  const int n = 200;
  for (int k = 0; k < n; ++k) {
    runtime::io::ImageFeatures f = v.featuresOf(shift);
    for (int i = 0; i < 4; ++i) {
      f.points[i].u += noise(rng);
      f.points[i].v += noise(rng);
    }
    const mpc::TargetShiftFit fit = mpc::fitTargetShift(v.task.camera, v.p_WC, v.R_WC, v.pattern, f, Eigen::Vector3d::Zero());
    ASSERT_TRUE(fit.ok);
    const double e = (fit.shift - shift).norm();
    worst = std::max(worst, e);
    sum += e;
  }
  std::printf("[ 0.5 px noise ] shift error mean %.2f mm, worst %.2f mm over %d frames\n", 1e3 * sum / n, 1e3 * worst, n);
  EXPECT_LT(worst, 0.015);
}

}  // namespace
