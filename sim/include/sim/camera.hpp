// Pinhole camera on a robot frame (rgbd_rgb_optical_frame: z forward, x right, y down) that
// projects world points at a frame rate, with optional Gaussian pixel noise, a latency of whole
// frames and randomly dropped frames. Defaults (team-wide): 640 x 480 px, fx = fy = 525 px,
// cx = 320, cy = 240 px, 30 Hz, no noise, no latency, no drops.
#pragma once
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "runtime/io/image_features.hpp"

namespace sim {

struct CameraConfig {
  int width = 640, height = 480;              // px
  double fx = 525.0, fy = 525.0, cx = 320.0, cy = 240.0;  // px
  double rate_hz = 30.0;
  double pixel_noise_px = 0.0;                // standard deviation, per coordinate
  int latency_frames = 0;                     // a frame captured at t is delivered at t + latency / rate
  double drop_rate = 0.0;                     // probability that a frame is never delivered
  double min_depth = 0.01;                    // m: closer points (or behind) are not seen
  uint64_t seed = 1;
};

// Projection of p_C (camera frame) into pixels; false if behind the camera or outside the image.
bool project_point(const CameraConfig& cfg, const Eigen::Vector3d& p_C, double& u, double& v);

// Image error of the world point p_W seen from the camera pose X_CW (world to camera):
// |projection - desired| in px, with no noise; a point not in front of the camera (depth at
// most min_depth) counts as 1e4 px.
// seen: in front of the camera and inside the image.
double image_error_px(const CameraConfig& cfg, const Eigen::Isometry3d& X_CW, const Eigen::Vector3d& p_W,
                      const Eigen::Vector2d& desired, bool& seen);

class Camera final : public runtime::io::FeatureSource {
 public:
  static constexpr int kMaxLatencyFrames = 15;

  // Throws std::invalid_argument naming the field on a bad config or too many points.
  Camera(const CameraConfig& cfg, const std::vector<Eigen::Vector3d>& points_W);

  // Advances to sim time t with the camera's world pose; captures a frame when one is due.
  void update(double t, const Eigen::Isometry3d& X_WC) noexcept;
  bool poll(runtime::io::ImageFeatures& out) noexcept override;

  // The noiseless projection at a pose (for the metrics: the true visual error).
  void project_all(const Eigen::Isometry3d& X_WC, runtime::io::ImageFeatures& out) const noexcept;
  const CameraConfig& config() const { return cfg_; }
  uint64_t frames_captured() const { return next_id_; }
  uint64_t frames_dropped() const { return dropped_; }

 private:
  CameraConfig cfg_;
  std::vector<Eigen::Vector3d> points_W_;
  std::array<runtime::io::ImageFeatures, kMaxLatencyFrames + 1> queue_{};  // ring of frames in flight
  std::array<double, kMaxLatencyFrames + 1> due_{};
  int head_ = 0, count_ = 0;
  runtime::io::ImageFeatures delivered_{};
  bool fresh_ = false;
  uint64_t next_id_ = 0, dropped_ = 0;
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
};

}  // namespace sim
