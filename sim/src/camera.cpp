#include "sim/camera.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace sim {

bool project_point(const CameraConfig& cfg, const Eigen::Vector3d& p_C, double& u, double& v) {
  if (!(p_C.z() > cfg.min_depth)) return false;
  u = cfg.cx + cfg.fx * p_C.x() / p_C.z();
  v = cfg.cy + cfg.fy * p_C.y() / p_C.z();
  return u >= 0.0 && u < double(cfg.width) && v >= 0.0 && v < double(cfg.height);
}

double image_error_px(const CameraConfig& cfg, const Eigen::Isometry3d& X_CW, const Eigen::Vector3d& p_W,
                      const Eigen::Vector2d& desired, bool& seen) {
  double u = 0, v = 0;
  const Eigen::Vector3d p_C = X_CW * p_W;
  seen = project_point(cfg, p_C, u, v);
  if (!(p_C.z() > cfg.min_depth)) return 1e4;
  return (Eigen::Vector2d(u, v) - desired).norm();
}

Camera::Camera(const CameraConfig& cfg, const std::vector<Eigen::Vector3d>& points_W)
    : cfg_(cfg), points_W_(points_W), rng_(cfg.seed) {
  auto bad = [](const char* field, const std::string& why) {
    throw std::invalid_argument(fmt::format("camera: {} {}", field, why));
  };
  if (cfg.width <= 0 || cfg.height <= 0) bad("width/height", "must be positive");
  if (!(cfg.fx > 0) || !(cfg.fy > 0)) bad("fx/fy", "must be positive");
  if (!(cfg.rate_hz > 0)) bad("rate_hz", "must be positive");
  if (!(cfg.pixel_noise_px >= 0)) bad("pixel_noise_px", "must be >= 0");
  if (cfg.latency_frames < 0 || cfg.latency_frames > kMaxLatencyFrames)
    bad("latency_frames", fmt::format("must be in [0, {}]", kMaxLatencyFrames));
  if (!(cfg.drop_rate >= 0 && cfg.drop_rate < 1)) bad("drop_rate", "must be in [0, 1)");
  if (points_W.size() > size_t(runtime::io::kMaxFeaturePoints))
    bad("points", fmt::format("at most {} points", runtime::io::kMaxFeaturePoints));
}

void Camera::project_all(const Eigen::Isometry3d& X_WC, runtime::io::ImageFeatures& out) const noexcept {
  const Eigen::Isometry3d X_CW = X_WC.inverse();
  out.n_points = int(points_W_.size());
  for (size_t i = 0; i < points_W_.size(); ++i) {
    auto& p = out.points[i];
    p.seen = project_point(cfg_, X_CW * points_W_[i], p.u, p.v);
  }
}

void Camera::update(double t, const Eigen::Isometry3d& X_WC) noexcept {
  const double period = 1.0 / cfg_.rate_hz;
  if (t + 1e-9 >= double(next_id_) * period) {  // capture times k / rate, no accumulated rounding
    runtime::io::ImageFeatures f;
    f.stamp = t;
    f.frame_id = next_id_++;
    project_all(X_WC, f);
    if (cfg_.pixel_noise_px > 0) {
      for (int i = 0; i < f.n_points; ++i) {
        auto& p = f.points[size_t(i)];
        p.u += cfg_.pixel_noise_px * noise_(rng_);
        p.v += cfg_.pixel_noise_px * noise_(rng_);
        // Noise may push a point over the border: then the tracker loses it.
        p.seen = p.seen && p.u >= 0 && p.u < cfg_.width && p.v >= 0 && p.v < cfg_.height;
      }
    }
    if (cfg_.drop_rate > 0 && uniform_(rng_) < cfg_.drop_rate) {
      ++dropped_;
    } else if (count_ <= kMaxLatencyFrames) {
      const int slot = (head_ + count_) % int(queue_.size());
      queue_[size_t(slot)] = f;
      due_[size_t(slot)] = t + cfg_.latency_frames * period;
      ++count_;
    }
  }
  while (count_ > 0 && t + 1e-9 >= due_[size_t(head_)]) {
    delivered_ = queue_[size_t(head_)];
    fresh_ = true;
    head_ = (head_ + 1) % int(queue_.size());
    --count_;
  }
}

bool Camera::poll(runtime::io::ImageFeatures& out) noexcept {
  if (!fresh_) return false;
  out = delivered_;
  fresh_ = false;
  return true;
}

}  // namespace sim
