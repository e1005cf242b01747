// The visual-servoing residual against ViSP 3.5 (an independent implementation of the same
// pinhole model): projection of world points (vpPoint::track), pixel conversion
// (vpMeterPixelConversion), the error e = s - s* (vpFeaturePoint::error) and the interaction
// matrix of a point feature (vpFeaturePoint::interaction, camera velocity [v; w] in the camera
// frame). The camera placement and a 6 x 6 identity camera Jacobian are written straight into
// the MultibodyData, so Rx's first columns are K L (K = diag(fx, fy) in pixels, I normalized).
#include <gtest/gtest.h>
#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpMeterPixelConversion.h>
#include <visp3/core/vpPoint.h>
#include <visp3/visual_features/vpFeaturePoint.h>

#include <Eigen/Geometry>
#include <random>

#include "runtime/multibody/residual_visual.hpp"

using namespace runtime;

namespace {

RobotBinding cameraOnly() {
  RobotBinding b;
  b.name = "camera";
  b.nq = b.nv = b.nu = 6;
  b.frames = {{"camera", nullptr, nullptr}};
  return b;
}

}  // namespace

TEST(VisualServoing, MatchesViSP) {
  const RobotBinding robot = cameraOnly();
  MultibodyData d(robot, 0);
  std::mt19937 g(9);
  std::uniform_real_distribution<double> U(-1, 1);
  const PinholeCamera cam;  // 640 x 480, fx = fy = 525, cx = 320, cy = 240
  const vpCameraParameters vcam(cam.fx, cam.fy, cam.cx, cam.cy);
  double worst_s = 0, worst_L = 0, worst_e = 0;
  for (int trial = 0; trial < 20; ++trial) {
    // camera placement in the world (W -> C), points 1-3 m in front of it
    const Eigen::Matrix3d R = Eigen::AngleAxisd(M_PI * U(g), Eigen::Vector3d(U(g), U(g), U(g)).normalized()).toRotationMatrix();
    const Eigen::Vector3d p(U(g), U(g), 1 + U(g));
    d.placements.head<3>() = p;
    Eigen::Map<Eigen::Matrix3d>(d.placements.data() + 3) = R;
    Eigen::Map<MatrixXd>(d.jac_local.data(), 6, 6).setIdentity();
    const int n = 3;
    Eigen::Matrix3Xd P(3, n);
    for (int i = 0; i < n; ++i) P.col(i) = p + R * Eigen::Vector3d(0.5 * U(g), 0.5 * U(g), 2 + U(g));
    VectorXd s_star(2 * n);
    for (int i = 0; i < 2 * n; ++i) s_star[i] = 300 + 100 * U(g);
    // ViSP: cMw = (wMc)^-1
    vpHomogeneousMatrix wMc;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) wMc[r][c] = R(r, c);
      wMc[r][3] = p[r];
    }
    const vpHomogeneousMatrix cMw = wMc.inverse();
    for (bool pixels : {true, false}) {
      ResidualVisualPoints res(0, P, pixels ? s_star : VectorXd(s_star / 1000.0), cam, pixels);
      VectorXd s(2 * n), e(2 * n);
      res.features(d, s);
      res.calc(d, VectorXd::Zero(12), VectorXd::Zero(6), e);
      MatrixXd Rx(2 * n, 12), Ru(2 * n, 6);
      res.calcDiff(d, VectorXd::Zero(12), VectorXd::Zero(6), Rx, Ru);
      for (int i = 0; i < n; ++i) {
        vpPoint pt(P(0, i), P(1, i), P(2, i));
        pt.track(cMw);
        double su = pt.get_x(), sv = pt.get_y();
        if (pixels) vpMeterPixelConversion::convertPoint(vcam, pt.get_x(), pt.get_y(), su, sv);
        worst_s = std::max({worst_s, std::abs(s[2 * i] - su), std::abs(s[2 * i + 1] - sv)});
        vpFeaturePoint f, f_star;
        f.buildFrom(pt.get_x(), pt.get_y(), pt.cP[2] / pt.cP[3]);
        const double k = pixels ? 1.0 : 1000.0;
        f_star.buildFrom(s_star[2 * i] / k, s_star[2 * i + 1] / k, 1.0);
        const vpMatrix L = f.interaction();
        if (!pixels) {
          const vpColVector err = f.error(f_star);
          worst_e = std::max({worst_e, std::abs(e[2 * i] - err[0]), std::abs(e[2 * i + 1] - err[1])});
        }
        for (int r = 0; r < 2; ++r)
          for (int c = 0; c < 6; ++c) {
            const double K = pixels ? (r == 0 ? cam.fx : cam.fy) : 1.0;
            worst_L = std::max(worst_L, std::abs(Rx(2 * i + r, c) - K * L[r][c]) / K);
          }
      }
      EXPECT_EQ(Rx.rightCols(6).norm(), 0.0);
      EXPECT_EQ(Ru.norm(), 0.0);
    }
  }
  std::printf("vs ViSP: features %.1e (px or normalized), error %.1e, interaction matrix %.1e\n", worst_s, worst_e, worst_L);
  EXPECT_LT(worst_s, 1e-9);
  EXPECT_LT(worst_e, 1e-12);
  EXPECT_LT(worst_L, 1e-12);
}
