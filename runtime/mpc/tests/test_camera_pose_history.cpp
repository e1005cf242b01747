// The camera pose history interpolates between its records, clamps outside them, forgets the
// oldest beyond its capacity and starts again when time goes back.
#include <gtest/gtest.h>

#include <cmath>

#include "mpc/camera_pose_history.hpp"

namespace {

Eigen::Matrix3d yaw(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

TEST(CameraPoseHistory, InterpolatesBetweenRecordsAndClampsOutsideThem) {
  mpc::CameraPoseHistory h;
  Eigen::Vector3d p;
  Eigen::Matrix3d R;
  EXPECT_FALSE(h.at(0.0, p, R));
  h.add(1.0, Eigen::Vector3d(0, 0, 1), yaw(0.0));
  h.add(2.0, Eigen::Vector3d(1, 0, 1), yaw(0.4));
  ASSERT_TRUE(h.at(1.25, p, R));
  EXPECT_LT((p - Eigen::Vector3d(0.25, 0, 1)).norm(), 1e-12);
  EXPECT_LT((R - yaw(0.1)).norm(), 1e-12);
  h.at(0.5, p, R);
  EXPECT_LT((p - Eigen::Vector3d(0, 0, 1)).norm(), 1e-12) << "before the oldest record";
  h.at(3.0, p, R);
  EXPECT_LT((R - yaw(0.4)).norm(), 1e-12) << "after the newest record";
}

TEST(CameraPoseHistory, KeepsTheNewestRecordsAndRestartsWhenTimeGoesBack) {
  mpc::CameraPoseHistory h;
  const int n = mpc::CameraPoseHistory::kCapacity + 5;
  for (int k = 0; k < n; ++k) h.add(k, Eigen::Vector3d(k, 0, 0), yaw(0.0));
  Eigen::Vector3d p;
  Eigen::Matrix3d R;
  h.at(0.0, p, R);
  EXPECT_EQ(p.x(), n - mpc::CameraPoseHistory::kCapacity) << "the oldest record kept";
  h.at(n - 1.5, p, R);
  EXPECT_NEAR(p.x(), n - 1.5, 1e-12);
  h.add(2.0, Eigen::Vector3d(-1, 0, 0), yaw(0.0));  // a new run
  h.at(n - 1.5, p, R);
  EXPECT_EQ(p.x(), -1.0) << "the old run's records are gone";
}

}  // namespace
