// The ODE world (double precision): the robot's bodies and hinges from a RobotDescription,
// per-link collision boxes, the soles as boxes, a floor plane and a table box.
//
// State in the generated kernels' conventions (docs/codegen.md): q = [p, quat xyzw, joints],
// v = [base linear, base angular (base frame), joints], joints in the order given at
// construction. ODE bodies sit at their centres of mass; the conversions live here only.
//
// Contacts: ODE soft contacts (ERP/CFM per contact from a stated stiffness and damping at the
// step size: erp = dt k / (dt k + c), cfm = 1 / (dt k + c)), Coulomb friction with ODE's
// pyramid approximation (dContactApprox1). Self-collision between robot bodies unless they are
// the same body, a pair the SRDF disables, a pair already touching at rest, or (with
// self_collision_neighbours N > 0) at most N hinges apart; between the boxes, or with
// self_collision_meshes between the links' collision meshes.
#pragma once
#include <ode/ode.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "sim/collision_boxes.hpp"
#include "sim/robot_description.hpp"
#include "sim/srdf.hpp"
#include "sim/stl_mesh.hpp"

namespace sim {

struct ContactParams {
  double mu = 0.8;             // Coulomb friction coefficient (floor, table, self)
  double stiffness = 3.0e5;    // N/m per contact point
  // Damping per contact point, N s/m. The soles' (rubber pads): 0.8 of critical for the robot's
  // 90 kg on their 8 corner points. The other bodies' (the gripper on the table, self-contacts):
  // about critical for an arm's tip, the ~8 kg it weighs on a table spread over 4 to 8 points.
  // (At the soles' value the gripper's contact damped 24 kN s/m: 400 N in the first 0.5 ms of a
  // touch-down at 2 cm/s.)
  double sole_damping = 3.0e3;
  double damping = 1.0e3;
  int max_points_per_pair = 8;
};

// The table top: upper face at top_height, centred at (x, y), axis-aligned.
struct TableParams {
  bool enabled = true;
  double x = 0.75, y = -0.15;      // m, centre in the world
  double top_height = 0.75;        // m
  double size_x = 0.6, size_y = 1.0;  // m
  // The top is a slab of this thickness; the legs are not modelled, so knees and feet can go
  // under the top as under a real table (a box down to the floor would stop the knees).
  double top_thickness = 0.04;     // m
};

struct WorldConfig {
  double dt = 0.0005;          // s
  double gravity = -9.81;      // m/s^2 along world z
  bool floor = true;
  TableParams table;
  ContactParams contact;
  bool self_collision = true;
  // Links at most this many hinges apart never collide with each other (0: the SRDF's pairs
  // only). Their boxes bound meshes that the joint limits keep apart, but the boxes overlap in
  // ordinary motion: with 3, the pelvis's box and a thigh's no longer touch when the hip rolls
  // 0.03 rad (60 to 85 N in the paper scenario from 0.33 s). Not the default yet: docs/journal/sim.md.
  int self_collision_neighbours = 0;
  // Robot-robot contacts on the URDF's collision meshes (ODE trimesh) instead of their bounding
  // boxes; the boxes still meet the floor and the table. Off by default: docs/journal/sim.md.
  bool self_collision_meshes = false;
  bool joint_limits = true;
  // ODE's world ERP (the hinges' and their limit stops'): the share of their drift corrected at
  // each step. The correction is a velocity bias of the order ERP times the constraints'
  // curvature terms, whatever the step, and hid 4e-4 of the acceleration in the short-horizon
  // dynamics check, which sets 0.
  double joint_erp = 0.2;
  bool quick_step = false;     // dWorldQuickStep (iterative) instead of dWorldStep (exact LCP)
  // Soles: a box of the ankle's box_variant_overrides size (x, y, thickness) whose bottom face is
  // the sole frame's xy plane; it replaces the mesh box of the sole's body (the ankle link).
  std::vector<std::string> sole_links{"left_sole_link", "right_sole_link"};
};

enum class Env : int { kRobot = -1, kFloor = 0, kTable = 1 };

// The robot's collision meshes (RobotDescription::collision_meshes), scaled, in their order.
// Throws std::runtime_error naming the URDF, the link and the file.
std::vector<TriangleMesh> load_collision_meshes(const RobotDescription& robot);

// The robot's closest approach to the table slab: the least distance from a vertex of one box
// to the other box, both ways. For separated boxes it bounds their distance from above and equals
// it unless two edges are closest; 0 when a vertex is inside.
struct TableClearance {
  double distance = std::numeric_limits<double>::infinity();  // m; infinite without a table
  int body = -1;                                              // robot body of that box
};

struct ContactRecord {
  int body = -1;          // robot body touched (body index)
  Env env = Env::kRobot;  // what the body touches
  int other_body = -1;    // env kRobot: the other robot body
  Eigen::Vector3d position, force_on_body;  // world; force after the step
};

class World {
 public:
  // joint_order: hinge names in the state's joint order (the kernels' joint_names).
  World(const RobotDescription& robot, const CollisionBoxes& boxes, const Srdf* srdf, const WorldConfig& cfg,
        const std::vector<std::string>& joint_order);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  int nq() const { return 7 + nj_; }
  int nv() const { return 6 + nj_; }
  int nj() const { return nj_; }
  double time() const { return t_; }
  const RobotDescription& robot() const { return robot_; }

  void set_state(const Eigen::VectorXd& q, const Eigen::VectorXd& v);
  void get_state(Eigen::VectorXd& q, Eigen::VectorXd& v) const;
  // Disables self-collision between the links whose boxes touch in the current state and returns
  // those pairs. The boxes bound meshes, so neighbours overlap where the meshes do not (the
  // shoulders and the torso at half_sitting); call it on the start posture.
  std::vector<std::pair<std::string, std::string>> disable_self_contacts_at_rest();
  // One step of dt with joint torques tau (nj, state order) and an optional external force
  // (world, N) at a body's centre of mass. Allocation-free after the first steps.
  void step(const Eigen::VectorXd& tau, int push_body = -1, const Eigen::Vector3d& push_force = Eigen::Vector3d::Zero());

  Eigen::Isometry3d link_pose(const std::string& link) const;
  Eigen::Isometry3d body_pose(int body) const;  // body (root link) frame in the world
  int body_of_link(const std::string& link) const { return robot_.link(link).body; }
  // Bodies in the subtree of a link's body (e.g. the right hand: arm_right_7_link and below).
  std::vector<int> subtree_bodies(const std::string& link) const;
  // Over the robot's boxes but those of the bodies with skip[body] != 0 (e.g. the feet and hand).
  TableClearance table_clearance(const std::vector<char>& skip) const;
  // Contacts of the last step, forces filled.
  const std::vector<ContactRecord>& contacts() const { return records_; }

 private:
  struct GeomInfo {
    int body;
    int link_index;  // into link_names_
    Env env;
    bool sole = false;
    bool meets_env = true, meets_robot = true;  // with self_collision_meshes: boxes env only, meshes robot only
  };
  // The constructor's parts, in order.
  void map_joints(const std::vector<std::string>& joint_order);  // the state's joints to the URDF's hinges
  void create_world();             // ODE's world, space and contact parameters
  void create_bodies_and_hinges();  // at q = 0
  void create_robot_geometry(const CollisionBoxes& boxes, const Srdf* srdf);  // boxes, self-collision pairs
  void create_floor_and_table();
  static void near_callback(void* self, dGeomID a, dGeomID b);
  void collide(dGeomID a, dGeomID b);
  // A box placed in link's frame; collision_name is the link the SRDF's pairs refer to.
  void add_box(const std::string& link, const std::string& collision_name, const Eigen::Isometry3d& X_link_box,
               const Eigen::Vector3d& size);
  void add_self_collision_meshes();
  // Attaches g to link's body at X_link_geom and registers it under collision_name.
  void attach_geom(dGeomID g, const std::string& link, const std::string& collision_name,
                   const Eigen::Isometry3d& X_link_geom);

  RobotDescription robot_;
  WorldConfig cfg_;
  int nj_ = 0;
  std::vector<int> hinge_of_joint_;   // state joint -> hinge index
  std::vector<int> joint_of_hinge_;
  dWorldID world_ = nullptr;
  dSpaceID space_ = nullptr;
  dJointGroupID contact_group_ = nullptr;
  std::vector<dBodyID> bodies_;
  std::vector<dJointID> hinges_;
  std::vector<dGeomID> geoms_;
  std::vector<std::unique_ptr<GeomInfo>> geom_info_;
  std::vector<std::unique_ptr<TriangleMesh>> meshes_;  // the trimesh geoms' vertices and triangles
  std::vector<dTriMeshDataID> mesh_data_;
  std::vector<std::string> link_names_;  // per robot geom: its collision (SRDF) link name
  std::vector<std::vector<char>> self_ok_;  // [link_index a][link_index b]: collide allowed
  std::vector<dJointFeedback> feedback_;
  std::vector<ContactRecord> records_;
  bool contacts_overflowed_ = false;  // collide() found more contacts than records_ can hold
  std::vector<char> robot_first_;  // per record: the robot body is the contact joint's first body
  std::vector<dContact> scratch_;
  double erp_ = 0.2, cfm_ = 1e-5, sole_erp_ = 0.2, sole_cfm_ = 1e-5;  // ODE's soft contact from stiffness and damping
  double t_ = 0.0;
};

}  // namespace sim
