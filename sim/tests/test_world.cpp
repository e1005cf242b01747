// The ODE world against the generated model: the same bodies (mass), the same kinematics
// (operational frames from the simulator's own forward kinematics vs the generated
// frame_placements) and an exact state round trip between the two conventions.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <string>

#include "robots/talos/kernels.hpp"
#include "sim_test_support.hpp"

namespace {

using namespace sim_test;
namespace rt = robots::talos;

TEST(World, BodiesCarryTheGeneratedModelsMass) {
  EXPECT_NEAR(inputs().robot.total_mass(), rt::total_mass, 1e-9);
  EXPECT_EQ(int(inputs().robot.hinges.size()), rt::nj);
}

// Body by body, as ODE places them: the robot's centre of mass against the generated
// center_of_mass, and the bodies' inertias about the base origin (base axes) against the
// angular block of the generated mass matrix (crba), at random configurations. A body's mass,
// centre of mass or inertia off in the simulator or in the generated code shows in one of them.
TEST(World, BodiesCarryTheGeneratedModelsMassDistribution) {
  auto world = make_world(free_floating(1e-3));
  const auto& bodies = inputs().robot.bodies;
  std::mt19937 rng(5);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd q, v;
    random_state(rng, q, v, 0.0);
    world->set_state(q, v);
    const Eigen::Isometry3d X_WB = world->body_pose(0);
    Eigen::Vector3d com_W = Eigen::Vector3d::Zero();
    Eigen::Matrix3d I_B = Eigen::Matrix3d::Zero();
    for (size_t b = 0; b < bodies.size(); ++b) {
      const Eigen::Isometry3d X_Bb = X_WB.inverse() * world->body_pose(int(b));
      const Eigen::Vector3d c = X_Bb * bodies[b].com;
      const Eigen::Matrix3d R = X_Bb.linear();
      com_W += bodies[b].mass * (X_WB * c);
      I_B += R * bodies[b].inertia * R.transpose() +
             bodies[b].mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
    }
    com_W /= rt::total_mass;
    Eigen::Vector3d com;
    Eigen::VectorXd Jcom(3 * rt::nv), M(rt::nv * rt::nv);
    rt::center_of_mass(q.data(), com.data(), Jcom.data());
    rt::crba(q.data(), M.data());
    const Eigen::Map<const Eigen::MatrixXd> Mq(M.data(), rt::nv, rt::nv);
    EXPECT_LT((com_W - com).norm(), 1e-12) << "trial " << trial;
    EXPECT_LT((I_B - Mq.block<3, 3>(3, 3)).norm(), 1e-10 * I_B.norm()) << "trial " << trial;
  }
}

TEST(World, StateRoundTripsThroughOde) {
  auto world = make_world(free_floating(1e-3));
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q, v, q2(rt::nq), v2(rt::nv);
    random_state(rng, q, v, 1.0);
    world->set_state(q, v);
    world->get_state(q2, v2);
    if (q2.segment<4>(3).dot(q.segment<4>(3)) < 0) q2.segment<4>(3) *= -1.0;
    EXPECT_LT((q2 - q).lpNorm<Eigen::Infinity>(), 1e-12);
    EXPECT_LT((v2 - v).lpNorm<Eigen::Infinity>(), 1e-12);
  }
}

// The hand's contact frame is where the simulated gripper touches a table under it: the lowest
// point (along -z of the tool frame, the gripper pointing down) of the gripper's collision boxes.
// 1.7 mm off, the gripper touched the table before the plan's impact, at the descent's speed.
TEST(World, GripperTipIsTheFingertipsLowestPoint) {
  auto world = make_world(free_floating(1e-3));
  world->set_state(inputs().half_sitting, Eigen::VectorXd::Zero(world->nv()));
  const Eigen::Isometry3d tool_inv = world->link_pose("wrist_right_ft_tool_link").inverse();
  double lowest = std::numeric_limits<double>::infinity();
  int boxes = 0;
  for (const auto& [link, box] : inputs().boxes.links) {
    if (link.rfind("gripper_right_", 0) != 0) continue;
    ++boxes;
    const Eigen::Isometry3d X = tool_inv * world->link_pose(link);
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d corner((c & 1 ? box.max : box.min).x(), (c & 2 ? box.max : box.min).y(),
                                   (c & 4 ? box.max : box.min).z());
      lowest = std::min(lowest, (X * corner).z());
    }
  }
  EXPECT_EQ(boxes, 8);
  const Eigen::Vector3d tip = sim::talos::point_in_frame("right_gripper_tip", "wrist_right_ft_tool_link");
  EXPECT_NEAR(tip.z(), lowest, 1e-4);  // options.yaml states it to 0.1 mm
  EXPECT_EQ(tip.head<2>(), Eigen::Vector2d::Zero());
}

TEST(World, FramePlacementsMatchTheGeneratedKinematics) {
  auto world = make_world(free_floating(1e-3));
  const Eigen::Vector3d tip = sim::talos::point_in_frame("right_gripper_tip", "wrist_right_ft_tool_link");
  std::mt19937 rng(5);
  double worst = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q, v;
    random_state(rng, q, v, 0.0);
    world->set_state(q, v);
    double X[12 * rt::n_frames];
    rt::frame_placements(q.data(), X);
    for (int f = 0; f < rt::n_frames; ++f) {
      const std::string name = rt::frame_names[size_t(f)];
      // The one point frame of models/talos/options.yaml: a fixed point of the right tool frame
      // (where, GripperTipIsTheFingertipsLowestPoint checks).
      const Eigen::Isometry3d P = name == "right_gripper_tip"
                                      ? world->link_pose("wrist_right_ft_tool_link") * Eigen::Translation3d(tip)
                                      : world->link_pose(name);
      const Eigen::Map<const Eigen::Vector3d> p(X + 12 * f);
      const Eigen::Map<const Eigen::Matrix3d> R(X + 12 * f + 3);
      worst = std::max({worst, (P.translation() - p).norm(), (P.linear() - R).norm()});
    }
  }
  EXPECT_LT(worst, 1e-12);
  EXPECT_EQ(sim::talos::contact_frame("right_hand"), "right_gripper_tip");
  EXPECT_THROW(sim::talos::contact_frame("left_hand"), std::runtime_error);
}

// The link boxes bound meshes: at half_sitting the shoulders' boxes overlap the torso's. Those
// pairs are disabled at the start, and no other pair is in contact.
TEST(World, SelfContactsAtRestAreDisabled) {
  sim::WorldConfig cfg = free_floating(1e-3);
  cfg.self_collision = true;
  auto world = make_world(cfg);
  world->set_state(inputs().half_sitting, Eigen::VectorXd::Zero(sim::talos::nv));
  const auto pairs = world->disable_self_contacts_at_rest();
  const auto has = [&](const std::string& a, const std::string& b) {
    return std::find(pairs.begin(), pairs.end(), std::make_pair(a, b)) != pairs.end() ||
           std::find(pairs.begin(), pairs.end(), std::make_pair(b, a)) != pairs.end();
  };
  EXPECT_TRUE(has("arm_left_2_link", "torso_2_link"));
  EXPECT_TRUE(has("arm_right_2_link", "torso_2_link"));
  EXPECT_TRUE(world->disable_self_contacts_at_rest().empty()) << "a second call finds nothing left";
}

// The pairs that touch at half_sitting with the hips rolled (leg_*_2_joint), self-collision on.
std::vector<std::pair<std::string, std::string>> touchingWithHipsRolled(sim::WorldConfig cfg, double left_roll,
                                                                        double right_roll) {
  cfg.self_collision = true;
  auto world = make_world(cfg);
  Eigen::VectorXd q = inputs().half_sitting;
  q[7 + 1] += left_roll;   // leg_left_2_joint
  q[7 + 7] += right_roll;  // leg_right_2_joint
  world->set_state(q, Eigen::VectorXd::Zero(sim::talos::nv));
  return world->disable_self_contacts_at_rest();
}

// WorldConfig::self_collision_neighbours: the pelvis's and a thigh's boxes (three hinges apart)
// touch when the hip rolls; with the rule they do not collide, the two thighs (six apart) still do.
TEST(World, SelfCollisionSkipsKinematicNeighbours) {
  const auto touching = [](int neighbours, double left_roll, double right_roll) {
    sim::WorldConfig cfg = free_floating(1e-3);
    cfg.self_collision_neighbours = neighbours;
    return touchingWithHipsRolled(cfg, left_roll, right_roll);
  };
  const auto has = [](const auto& pairs, const std::string& a, const std::string& b) {
    return std::find(pairs.begin(), pairs.end(), std::make_pair(a, b)) != pairs.end() ||
           std::find(pairs.begin(), pairs.end(), std::make_pair(b, a)) != pairs.end();
  };
  // Hips rolled 0.05 rad outwards: the thighs' boxes enter the pelvis's.
  EXPECT_TRUE(has(touching(0, 0.05, -0.05), "base_link", "leg_left_3_link"));
  EXPECT_FALSE(has(touching(3, 0.05, -0.05), "base_link", "leg_left_3_link"));
  EXPECT_FALSE(has(touching(3, 0.05, -0.05), "base_link", "leg_right_3_link"));
  // 0.05 rad inwards: the thighs' boxes touch each other, with or without the rule.
  EXPECT_TRUE(has(touching(0, -0.05, 0.05), "leg_left_3_link", "leg_right_3_link"));
  EXPECT_TRUE(has(touching(3, -0.05, 0.05), "leg_left_3_link", "leg_right_3_link"));
}

// WorldConfig::self_collision_meshes: where the boxes touch (above), the meshes need not. At
// half_sitting no pair touches; with the hips rolled 0.05 rad outwards the pelvis and the thighs
// stay apart, and rolled 0.05 rad inwards the thighs do, while the shins and feet, which then
// cross, meet: the meshes are seen.
TEST(World, OnTheMeshesThePelvisAndThighsStayApartWhereTheirBoxesTouch) {
  const auto touching = [](double left_roll, double right_roll) {
    sim::WorldConfig cfg = free_floating(1e-3);
    cfg.self_collision_meshes = true;
    std::string names;
    for (const auto& [a, b] : touchingWithHipsRolled(cfg, left_roll, right_roll)) names += a + "/" + b + " ";
    return names;
  };
  EXPECT_EQ(touching(0, 0), "");
  EXPECT_EQ(touching(0.05, -0.05), "");
  const std::string inwards = touching(-0.05, 0.05);
  EXPECT_EQ(inwards.find("_3_link/leg_"), std::string::npos) << inwards;
  EXPECT_NE(inwards.find("leg_left_6_link/leg_right_6_link"), std::string::npos) << inwards;
}

// A robot-robot contact names both bodies: the thighs rolled 0.05 rad inwards touch, and each of
// their contact points names the other thigh.
TEST(World, ASelfContactNamesBothBodies) {
  sim::WorldConfig cfg = free_floating(1e-3);
  cfg.self_collision = true;
  auto world = make_world(cfg);
  Eigen::VectorXd q = inputs().half_sitting;
  q[7 + 1] -= 0.05;  // leg_left_2_joint
  q[7 + 7] += 0.05;  // leg_right_2_joint
  world->set_state(q, Eigen::VectorXd::Zero(sim::talos::nv));
  world->step(Eigen::VectorXd::Zero(world->nj()));
  const int left = world->body_of_link("leg_left_3_link"), right = world->body_of_link("leg_right_3_link");
  int thigh_points = 0;
  for (const sim::ContactRecord& c : world->contacts()) {
    if (c.env != sim::Env::kRobot) {
      EXPECT_EQ(c.other_body, -1);
      continue;
    }
    EXPECT_GE(c.other_body, 0);
    EXPECT_NE(c.other_body, c.body);
    if (std::minmax(c.body, c.other_body) == std::minmax(left, right)) ++thigh_points;
  }
  EXPECT_GT(thigh_points, 0);
}

// ContactParams: the soles' contacts take sole_damping, every other body's damping. Dropped onto
// the floor at 0.2 m/s (only the soles touch), the floor's peak force over the first 20 ms
// depends on the first only.
TEST(World, SolesTakeTheirOwnContactDamping) {
  auto drop = [](double sole_damping, double damping) {
    sim::WorldConfig cfg = free_floating(5e-4);
    cfg.floor = true;
    cfg.contact.sole_damping = sole_damping;
    cfg.contact.damping = damping;
    auto world = make_world(cfg);
    Eigen::VectorXd q = inputs().half_sitting, v = Eigen::VectorXd::Zero(world->nv());
    q[2] -= sim::talos::sole_height(q);
    v[2] = -0.2;
    world->set_state(q, v);
    const Eigen::VectorXd tau = Eigen::VectorXd::Zero(world->nj());
    double peak = 0;
    for (int i = 0; i < 40; ++i) {
      world->step(tau);
      double fz = 0;
      for (const sim::ContactRecord& c : world->contacts()) fz += c.force_on_body.z();
      peak = std::max(peak, fz);
    }
    return peak;
  };
  const double peak = drop(3e3, 1e3);
  std::printf("[ figures ] drop at 0.2 m/s: floor force peak %.0f N (sole damping 3e3), %.0f N (1e4)\n", peak,
              drop(1e4, 1e3));
  EXPECT_EQ(drop(3e3, 1e4), peak) << "the other bodies' damping changed a drop on the soles";
  EXPECT_GT(drop(1e4, 1e3), 1.5 * peak) << "the soles' damping did not change it";
}

TEST(World, HalfSittingStandsOnTheSoles) {
  Eigen::VectorXd q = inputs().half_sitting;
  EXPECT_NEAR(sim::talos::sole_height(q), 0.0, 2e-3);  // the SRDF's base height puts the soles on z = 0
}

// A posture's errors name the SRDF file, the state and the joint.
TEST(World, SrdfPostureErrorsNameTheFileTheStateAndTheJoint) {
  const std::string path = testing::TempDir() + "posture_errors.srdf";
  {
    std::ofstream f(path);
    f << "<robot name='t'>\n"
         "  <group_state name='bent' group='all'><joint name='leg_left_4_joint' value='0.5'/></group_state>\n"
         "  <group_state name='typo' group='all'><joint name='leg_left_4_joint' value='0.5x'/></group_state>\n"
         "  <group_state name='short_root' group='all'><joint name='root_joint' value='0 0 1'/></group_state>\n"
         "</robot>\n";
  }
  const sim::Srdf srdf = sim::load_srdf(path);
  const Eigen::VectorXd q = sim::talos::srdf_posture(srdf, "bent");
  const auto names = sim::talos::joint_names();
  const auto knee = std::find(names.begin(), names.end(), "leg_left_4_joint") - names.begin();
  ASSERT_LT(knee, sim::talos::nj);
  EXPECT_EQ(q[7 + knee], 0.5);
  EXPECT_EQ(q[6], 1.0);      // the base's identity quaternion
  auto message = [&](const char* state) {
    try {
      sim::talos::srdf_posture(srdf, state);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("standing"), path + ": no group_state 'standing'");
  EXPECT_EQ(message("typo"), path + ": group_state 'typo': joint 'leg_left_4_joint': bad value '0.5x'");
  EXPECT_EQ(message("short_root"), path + ": group_state 'short_root': root_joint needs 7 values (x y z qx qy qz qw)");
}

// Under a slab over the whole robot the clearance is a vertex-to-face distance: the slab's
// underside less the highest vertex of the robot's boxes (computed here from the links' poses
// and the collision boxes file, not from ODE's geoms), and it follows the slab's height exactly.
TEST(World, TableClearanceIsTheGapUnderASlabOverTheRobot) {
  auto clearance_at = [](double top) {
    sim::WorldConfig cfg = free_floating(1e-3);
    cfg.table = {true, 0.0, 0.0, top, 4.0, 4.0, 0.04};
    auto world = make_world(cfg);
    world->set_state(inputs().half_sitting, Eigen::VectorXd::Zero(world->nv()));
    return std::make_pair(world->table_clearance({}), std::move(world));
  };
  const auto [c, world] = clearance_at(3.0);
  double highest = -std::numeric_limits<double>::infinity();
  std::string highest_link;
  for (const auto& [link, box] : inputs().boxes.links) {
    if (link.find("sole") != std::string::npos) continue;  // replaced by the sole boxes, at the bottom
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d corner((i & 1 ? box.max : box.min).x(), (i & 2 ? box.max : box.min).y(),
                                   (i & 4 ? box.max : box.min).z());
      const double z = (world->link_pose(link) * corner).z();
      if (z > highest) highest = z, highest_link = link;
    }
  }
  ASSERT_GT(highest, 1.5) << highest_link;
  EXPECT_NEAR(c.distance, 3.0 - 0.04 - highest, 1e-9) << highest_link;
  EXPECT_EQ(c.body, world->robot().link(highest_link).body) << highest_link;
  EXPECT_NEAR(clearance_at(3.1).first.distance, c.distance + 0.1, 1e-9);
  // Skipping that body leaves the next highest, lower.
  std::vector<char> skip(world->robot().bodies.size(), 0);
  skip[size_t(c.body)] = 1;
  EXPECT_GT(world->table_clearance(skip).distance, c.distance);
}

TEST(World, TableClearanceIsZeroThroughTheRobotAndInfiniteWithoutATable) {
  sim::WorldConfig cfg = free_floating(1e-3);
  cfg.table = {true, 0.0, 0.0, 1.0, 2.0, 2.0, 0.04};  // a slab through the torso
  auto world = make_world(cfg);
  world->set_state(inputs().half_sitting, Eigen::VectorXd::Zero(world->nv()));
  EXPECT_EQ(world->table_clearance({}).distance, 0.0);
  auto none = make_world(free_floating(1e-3));
  none->set_state(inputs().half_sitting, Eigen::VectorXd::Zero(none->nv()));
  EXPECT_TRUE(std::isinf(none->table_clearance({}).distance));
  EXPECT_EQ(none->table_clearance({}).body, -1);
}

}  // namespace
