// The pinhole camera: projection against the pinhole identities, points behind or outside,
// frame rate, latency in whole frames, drops and noise statistics.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/camera.hpp"

namespace {

using sim::Camera;
using sim::CameraConfig;

TEST(Camera, ProjectsThroughThePinholeAndRejectsPointsBehindOrOutside) {
  const CameraConfig cfg;  // 640 x 480, f = 525, c = (320, 240)
  double u = 0, v = 0;
  ASSERT_TRUE(sim::project_point(cfg, {0.0, 0.0, 2.0}, u, v));
  EXPECT_DOUBLE_EQ(u, 320.0);
  EXPECT_DOUBLE_EQ(v, 240.0);
  ASSERT_TRUE(sim::project_point(cfg, {0.2, -0.1, 1.5}, u, v));  // x right, y down
  EXPECT_NEAR(u, 320.0 + 525.0 * 0.2 / 1.5, 1e-12);
  EXPECT_NEAR(v, 240.0 - 525.0 * 0.1 / 1.5, 1e-12);
  EXPECT_FALSE(sim::project_point(cfg, {0.0, 0.0, -1.0}, u, v));  // behind
  EXPECT_FALSE(sim::project_point(cfg, {2.0, 0.0, 1.0}, u, v));   // u = 1370 > 640
  EXPECT_FALSE(sim::project_point(cfg, {0.0, -1.0, 1.0}, u, v));  // v < 0
}

TEST(Camera, PoseMovesTheImage) {
  const CameraConfig cfg;
  Camera cam(cfg, {{0.0, 0.0, 1.0}});
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.translation() = Eigen::Vector3d(0.1, 0.0, 0.0);  // camera right of the point -> point left
  runtime::io::ImageFeatures f;
  cam.project_all(X_WC, f);
  ASSERT_TRUE(f.points[0].seen);
  EXPECT_NEAR(f.points[0].u, 320.0 - 52.5, 1e-9);
}

TEST(Camera, ImageErrorIsThePixelDistanceAtTheTruePose) {
  const CameraConfig cfg;
  Eigen::Isometry3d X_CW = Eigen::Isometry3d::Identity();
  X_CW.translation() = Eigen::Vector3d(0.0, 0.0, 1.0);  // world points 1 m further along z
  bool seen = false;
  // (0.1, 0.2, 1) in the world is (0.1, 0.2, 2) in the camera: (346.25, 292.5) px.
  const double e = sim::image_error_px(cfg, X_CW, {0.1, 0.2, 1.0}, {340.25, 300.5}, seen);
  EXPECT_TRUE(seen);
  EXPECT_NEAR(e, 10.0, 1e-12);  // a (6, -8) px offset
  // Outside the image, still measured; behind the camera, the 1e4 px sentinel.
  EXPECT_NEAR(sim::image_error_px(cfg, X_CW, {2.0, 0.0, 0.0}, {320.0 + 1050.0, 240.0}, seen), 0.0, 1e-9);
  EXPECT_FALSE(seen);
  EXPECT_EQ(sim::image_error_px(cfg, X_CW, {0.0, 0.0, -1.5}, {320.0, 240.0}, seen), 1e4);
  EXPECT_FALSE(seen);
}

TEST(Camera, FrameRateLatencyAndDrops) {
  CameraConfig cfg;
  cfg.rate_hz = 30.0;
  cfg.latency_frames = 2;
  Camera cam(cfg, {{0.0, 0.0, 1.0}});
  runtime::io::ImageFeatures f;
  int delivered = 0;
  double first_delivery = -1.0;
  for (int k = 0; k <= 1010; ++k) {  // 1.01 s at 1 kHz
    const double t = k * 1e-3;
    cam.update(t, Eigen::Isometry3d::Identity());
    if (cam.poll(f)) {
      if (delivered == 0) first_delivery = t;
      EXPECT_EQ(f.frame_id, uint64_t(delivered));
      EXPECT_NEAR(t - f.stamp, 2.0 / 30.0, 1.5e-3);  // two frame periods late (1 ms tick)
      ++delivered;
    }
  }
  EXPECT_EQ(cam.frames_captured(), 31u);  // t = 0, 1/30, ..., 30/30
  EXPECT_EQ(delivered, 31 - 2);  // the last two are still in flight
  EXPECT_NEAR(first_delivery, 2.0 / 30.0, 1.5e-3);

  cfg.latency_frames = 0;
  cfg.drop_rate = 0.3;
  Camera lossy(cfg, {{0.0, 0.0, 1.0}});
  int got = 0;
  uint64_t last_id = 0;
  bool gap = false;
  for (int k = 0; k < 100000; ++k) {
    lossy.update(k * 1e-3, Eigen::Isometry3d::Identity());
    if (lossy.poll(f)) {
      gap = gap || (got > 0 && f.frame_id > last_id + 1);
      last_id = f.frame_id;
      ++got;
    }
  }
  const double rate = double(lossy.frames_dropped()) / double(lossy.frames_captured());
  EXPECT_NEAR(rate, 0.3, 0.03);
  EXPECT_EQ(uint64_t(got) + lossy.frames_dropped(), lossy.frames_captured());
  EXPECT_TRUE(gap);  // drops show as frame-id gaps
}

TEST(Camera, PixelNoiseHasTheConfiguredSpread) {
  CameraConfig cfg;
  cfg.pixel_noise_px = 2.0;
  cfg.rate_hz = 1000.0;
  Camera cam(cfg, {{0.0, 0.0, 1.0}});
  runtime::io::ImageFeatures f;
  double s = 0, s2 = 0;
  int n = 0;
  for (int k = 0; k < 20000; ++k) {
    cam.update(k * 1e-3, Eigen::Isometry3d::Identity());
    if (cam.poll(f)) {
      const double e = f.points[0].u - 320.0;
      s += e;
      s2 += e * e;
      ++n;
    }
  }
  ASSERT_GT(n, 19000);
  EXPECT_NEAR(s / n, 0.0, 0.1);
  EXPECT_NEAR(std::sqrt(s2 / n), 2.0, 0.1);
}

TEST(Camera, RejectsBadConfigNamingTheField) {
  CameraConfig cfg;
  cfg.latency_frames = 99;
  try {
    Camera cam(cfg, {});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("latency_frames"), std::string::npos);
  }
}

}  // namespace
