// Image point features of one camera frame, and where they come from.
//
// Pixel coordinates of the task's target points in the image of the camera frame
// (rgbd_rgb_optical_frame: z forward, x right, y down; u along x, v along y, origin top-left).
// A point outside the image, behind the camera or lost by the tracker has seen = false and its
// u, v are meaningless. Fixed capacity, so frames copy without allocation and map onto a DDS
// topic of bounded size later.
#pragma once
#include <array>
#include <cstdint>

namespace runtime::io {

inline constexpr int kMaxFeaturePoints = 16;

struct FeaturePoint {
  double u = 0.0, v = 0.0;  // px
  bool seen = false;
};

struct ImageFeatures {
  double stamp = 0.0;       // s, exposure time of the frame (same clock as MeasuredState::t)
  uint64_t frame_id = 0;    // increases by one per frame the camera produced (gaps = dropped frames)
  int n_points = 0;         // <= kMaxFeaturePoints, in the task's point order
  std::array<FeaturePoint, kMaxFeaturePoints> points{};
};

// The newest delivered camera frame: the simulated camera today, a vision node over DDS later.
class FeatureSource {
 public:
  virtual ~FeatureSource() = default;
  // Copies the newest delivered frame into out and returns true if it is newer than the one the
  // previous call returned; false (out untouched) if nothing new arrived. Never blocks.
  virtual bool poll(ImageFeatures& out) noexcept = 0;
};

}  // namespace runtime::io
