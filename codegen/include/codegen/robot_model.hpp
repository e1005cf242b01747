// The kinematic tree the generator and the reference algorithms work on: bodies joined by
// one-degree-of-freedom joints (fixed joints merged, locked joints frozen), an optional
// free-flyer root, the operational frames and the contact sets of the options file.
#pragma once

#include <string>
#include <vector>

#include "codegen/spatial.hpp"

namespace codegen {

enum class JointType { Revolute, Prismatic };
enum class ContactType { Surface6D, Point3D };

// The body behind joint i: its joint sits at `placement` (in the parent body's frame at
// q = 0) and moves about/along `axis` (unit, in the joint frame, which is the body frame).
struct Body {
  std::string joint_name;
  std::string link_name;
  JointType type = JointType::Revolute;
  bool bounded = true;       // false for URDF `continuous`
  int parent = -1;           // parent body index; -1 is the root body
  Vec3<double> axis{0, 0, 1};
  SE3<double> placement{identity3<double>(), {0, 0, 0}};
  Inertia<double> inertia{};  // merged with fixed-joint children, about the body origin
  int idx_q = 0;             // coordinate index in q
  int idx_v = 0;             // coordinate index in v
  double lower = 0, upper = 0, velocity_limit = 0, effort_limit = 0;
};

// An operational frame rigidly attached to a body (-1: the root body).
struct Frame {
  std::string name;
  int body = -1;
  SE3<double> placement{identity3<double>(), {0, 0, 0}};  // in the body's frame
};

struct Contact {
  std::string name;
  int frame = 0;  // index into RobotModel::frames
  ContactType type = ContactType::Surface6D;
  int dim() const { return type == ContactType::Surface6D ? 6 : 3; }
};

struct ContactSet {
  std::string name;
  std::vector<int> contacts;  // indices into RobotModel::contacts
};

struct RobotModel {
  std::string name;
  bool free_flyer = false;
  std::string root_link;
  Inertia<double> root_inertia{};  // the free-flyer body, merged; unused on a fixed base
  std::vector<Body> bodies;        // topological order: parent index < own index
  std::vector<Frame> frames;       // the operational frames of the options, in their order
  std::vector<Contact> contacts;
  std::vector<ContactSet> contact_sets;
  Vec3<double> gravity{0, 0, -9.81};

  int nq() const { return (free_flyer ? 7 : 0) + static_cast<int>(bodies.size()); }
  int nv() const { return (free_flyer ? 6 : 0) + static_cast<int>(bodies.size()); }
  int nj() const { return static_cast<int>(bodies.size()); }
  int base_dofs() const { return free_flyer ? 6 : 0; }
  int contact_dim(const ContactSet& set) const {
    int n = 0;
    for (int c : set.contacts) n += contacts[c].dim();
    return n;
  }
  double total_mass() const;
  int frame_index(const std::string& name) const;  // -1 if absent
};

}  // namespace codegen
