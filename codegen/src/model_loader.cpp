// URDF (urdfdom) -> RobotModel: merges fixed and locked joints into their parent body,
// records every link as a potential frame, and validates what the algorithms rely on.
#include "codegen/model_loader.hpp"

#include <console_bridge/console.h>
#include <fmt/format.h>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace codegen {
namespace {

// urdfdom reports parse errors through console_bridge; collect them for our message.
class CapturingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) messages += (messages.empty() ? "" : "; ") + text;
  }
  std::string messages;
};

SE3<double> to_se3(const urdf::Pose& pose) {
  double x, y, z, w;
  pose.rotation.getQuaternion(x, y, z, w);
  const double n = std::sqrt(x * x + y * y + z * z + w * w);
  x /= n, y /= n, z /= n, w /= n;
  Mat3<double> R{1 - 2 * (y * y + z * z), 2 * (x * y - z * w),     2 * (x * z + y * w),
                 2 * (x * y + z * w),     1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
                 2 * (x * z - y * w),     2 * (y * z + x * w),     1 - 2 * (x * x + y * y)};
  return {R, {pose.position.x, pose.position.y, pose.position.z}};
}

// Rotation by `angle` about the unit `axis` (Rodrigues).
Mat3<double> axis_rotation(const Vec3<double>& axis, double angle) {
  const double c = std::cos(angle), s = std::sin(angle), t = 1 - c;
  const double x = axis[0], y = axis[1], z = axis[2];
  return {t * x * x + c,     t * x * y - s * z, t * x * z + s * y, t * x * y + s * z, t * y * y + c,
          t * y * z - s * x, t * x * z - s * y, t * y * z + s * x, t * z * z + c};
}

bool positive_definite(const Mat3<double>& I) {
  const double m1 = I[0], m2 = I[0] * I[4] - I[1] * I[3];
  const double m3 = I[0] * (I[4] * I[8] - I[5] * I[7]) - I[1] * (I[3] * I[8] - I[5] * I[6]) +
                    I[2] * (I[3] * I[7] - I[4] * I[6]);
  return m1 > 0 && m2 > 0 && m3 > 0;
}

class TreeBuilder {
 public:
  TreeBuilder(const std::string& path, const urdf::ModelInterface& urdf, const ModelOptions& options)
      : path_(path), urdf_(urdf), options_(options) {}

  RobotModel build() {
    for (const auto& [name, value] : options_.locked_joints) {
      auto joint = urdf_.getJoint(name);
      if (!joint) throw error(fmt::format("locked joint '{}' is not in the URDF", name));
    }
    auto root = urdf_.getRoot();
    model_.name = options_.robot_name;
    model_.free_flyer = options_.free_flyer;
    model_.root_link = root->name;
    visit_link(*root, -1, {identity3<double>(), {0, 0, 0}});
    for (const auto& [name, link] : urdf_.links_)
      if (!link_frames_.contains(name))
        throw error(fmt::format("link '{}' is not connected to the root link '{}' (a kinematic loop?)", name, root->name));
    check_masses();
    resolve_frames();
    return std::move(model_);
  }

 private:
  ModelError error(const std::string& what) const { return ModelError(fmt::format("{}: {}", path_, what)); }

  Inertia<double> link_inertia(const urdf::Link& link) const {
    Inertia<double> zero{0.0, {0, 0, 0}, {0, 0, 0, 0, 0, 0, 0, 0, 0}};
    if (!link.inertial) return zero;
    const auto& in = *link.inertial;
    Mat3<double> Ic{in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz};
    const bool all_zero = in.ixx == 0 && in.ixy == 0 && in.ixz == 0 && in.iyy == 0 && in.iyz == 0 && in.izz == 0;
    if (in.mass < 0 || (in.mass == 0 && !all_zero))
      throw error(fmt::format("link '{}': <inertial> has non-positive mass {}", link.name, in.mass));
    if (in.mass == 0) return zero;  // a massless frame link
    if (!all_zero && !positive_definite(Ic))  // all zero: a point mass
      throw error(fmt::format("link '{}': <inertia> is neither positive definite nor zero (a point mass)", link.name));
    // Inertia about the COM in the inertial frame -> about the link origin in link axes.
    Inertia<double> at_com{in.mass, {0, 0, 0}, Ic};
    return act(to_se3(in.origin), at_com);
  }

  // Adds `link` (reached through fixed joints at X_body_link from body `body`) and its subtree.
  void visit_link(const urdf::Link& link, int body, const SE3<double>& X_body_link) {
    if (link_frames_.contains(link.name))
      throw error(fmt::format("kinematic loop: link '{}' is reached twice (joint '{}' closes the loop)", link.name,
                              reaching_joint_));
    link_frames_[link.name] = {link.name, body, X_body_link};
    Inertia<double> inertia = act(X_body_link, link_inertia(link));
    Inertia<double>& target = body < 0 ? model_.root_inertia : model_.bodies[body].inertia;
    target = target + inertia;
    for (const auto& joint : link.child_joints) {
      auto child = urdf_.getLink(joint->child_link_name);
      if (!child) throw error(fmt::format("joint '{}': child link '{}' is missing", joint->name, joint->child_link_name));
      const SE3<double> X_joint = compose(X_body_link, to_se3(joint->parent_to_joint_origin_transform));
      reaching_joint_ = joint->name;
      visit_joint(*joint, *child, body, X_joint);
    }
  }

  void visit_joint(const urdf::Joint& joint, const urdf::Link& child, int body, const SE3<double>& X_body_joint) {
    Vec3<double> axis{joint.axis.x, joint.axis.y, joint.axis.z};
    const double norm = std::sqrt(dot(axis, axis));
    const bool moving = joint.type == urdf::Joint::REVOLUTE || joint.type == urdf::Joint::CONTINUOUS ||
                        joint.type == urdf::Joint::PRISMATIC;
    if (joint.type == urdf::Joint::FLOATING || joint.type == urdf::Joint::PLANAR || joint.type == urdf::Joint::UNKNOWN)
      throw error(fmt::format("joint '{}': type '{}' is not supported (only revolute, continuous, prismatic and "
                              "fixed joints below the root; the free-flyer base is an option)",
                              joint.name, joint.type == urdf::Joint::FLOATING ? "floating"
                                          : joint.type == urdf::Joint::PLANAR ? "planar" : "unknown"));
    if (moving && !(norm > 1e-9)) throw error(fmt::format("joint '{}': <axis> has zero length", joint.name));
    if (moving) axis = scale(1.0 / norm, axis);
    if (moving && joint.mimic) throw error(fmt::format("joint '{}': <mimic> on a moving joint is not supported", joint.name));

    if (!moving) return visit_link(child, body, X_body_joint);
    if (auto locked = options_.locked_joints.find(joint.name); locked != options_.locked_joints.end()) {
      if (joint.type != urdf::Joint::CONTINUOUS && joint.limits &&
          !(locked->second >= joint.limits->lower && locked->second <= joint.limits->upper))  // NaN too
        throw error(fmt::format("locked joint '{}': {} is outside its limits [{}, {}] (options)", joint.name,
                                locked->second, joint.limits->lower, joint.limits->upper));
      SE3<double> motion{identity3<double>(), {0, 0, 0}};
      if (joint.type == urdf::Joint::PRISMATIC) motion.p = scale(locked->second, axis);
      else motion.R = axis_rotation(axis, locked->second);
      return visit_link(child, body, compose(X_body_joint, motion));
    }

    Body b;
    b.joint_name = joint.name;
    b.link_name = child.name;
    b.type = joint.type == urdf::Joint::PRISMATIC ? JointType::Prismatic : JointType::Revolute;
    b.bounded = joint.type != urdf::Joint::CONTINUOUS;
    b.parent = body;
    b.axis = axis;
    b.placement = X_body_joint;
    b.inertia = {0.0, {0, 0, 0}, {0, 0, 0, 0, 0, 0, 0, 0, 0}};
    const int index = static_cast<int>(model_.bodies.size());
    b.idx_q = (model_.free_flyer ? 7 : 0) + index;
    b.idx_v = (model_.free_flyer ? 6 : 0) + index;
    if (joint.limits) {
      b.lower = joint.limits->lower, b.upper = joint.limits->upper;
      b.velocity_limit = joint.limits->velocity, b.effort_limit = joint.limits->effort;
    } else if (b.bounded) {
      throw error(fmt::format("joint '{}': a {} joint needs <limit>", joint.name,
                              b.type == JointType::Prismatic ? "prismatic" : "revolute"));
    }
    if (b.bounded && !(b.lower <= b.upper))
      throw error(fmt::format("joint '{}': <limit> lower {} > upper {}", joint.name, b.lower, b.upper));
    model_.bodies.push_back(b);
    visit_link(child, index, {identity3<double>(), {0, 0, 0}});
  }

  // A moving body whose whole subtree is massless makes the mass matrix singular.
  void check_masses() {
    std::vector<double> subtree(model_.bodies.size(), 0.0);
    for (int i = model_.nj() - 1; i >= 0; --i) {
      subtree[i] += model_.bodies[i].inertia.m;
      if (model_.bodies[i].parent >= 0) subtree[model_.bodies[i].parent] += subtree[i];
      if (!(subtree[i] > 0))
        throw error(fmt::format("joint '{}': link '{}' and everything below it are massless, so the mass matrix "
                                "is singular", model_.bodies[i].joint_name, model_.bodies[i].link_name));
    }
    if (model_.free_flyer && !(model_.total_mass() > 0)) throw error("the robot has no mass");
  }

  int add_frame(const std::string& name, const std::string& what) {
    if (int index = model_.frame_index(name); index >= 0) return index;
    auto it = link_frames_.find(name);
    if (it == link_frames_.end())
      throw error(fmt::format("{} '{}' is not a link of the URDF", what, name));
    model_.frames.push_back(it->second);
    return static_cast<int>(model_.frames.size()) - 1;
  }

  // A point fixed in a link: the link's frame moved by the translation, in the link's axes.
  void add_offset_frame(const FrameOption& f) {
    if (link_frames_.contains(f.name) || model_.frame_index(f.name) >= 0)
      throw error(fmt::format("frame '{}' is already a link or a frame", f.name));
    const auto parent = link_frames_.find(f.parent);
    if (parent == link_frames_.end())
      throw error(fmt::format("frame '{}': parent '{}' is not a link of the URDF", f.name, f.parent));
    Frame frame = parent->second;
    frame.name = f.name;
    frame.placement.p = frame.placement.p + mul(frame.placement.R, f.translation);
    model_.frames.push_back(frame);
  }

  void resolve_frames() {
    for (const auto& f : options_.frames) {
      if (f.parent.empty())
        add_frame(f.name, "frame");
      else
        add_offset_frame(f);
    }
    std::map<std::string, int> contact_index;
    for (const auto& c : options_.contacts) {
      if (contact_index.contains(c.name)) throw error(fmt::format("contact '{}' is defined twice", c.name));
      contact_index[c.name] = static_cast<int>(model_.contacts.size());
      model_.contacts.push_back({c.name, add_frame(c.frame, fmt::format("contact '{}': frame", c.name)), c.type});
    }
    for (const auto& s : options_.contact_sets) {
      ContactSet set{s.name, {}};
      for (const auto& c : s.contacts) {
        auto it = contact_index.find(c);
        if (it == contact_index.end())
          throw error(fmt::format("contact set '{}': contact '{}' is not defined", s.name, c));
        set.contacts.push_back(it->second);
      }
      model_.contact_sets.push_back(set);
    }
  }

  const std::string& path_;
  const urdf::ModelInterface& urdf_;
  const ModelOptions& options_;
  RobotModel model_;
  std::map<std::string, Frame> link_frames_;
  std::string reaching_joint_;  // the joint through which the link being visited was reached
};

}  // namespace

double RobotModel::total_mass() const {
  double m = free_flyer ? root_inertia.m : 0.0;
  for (const auto& b : bodies) m += b.inertia.m;
  return m;
}

int RobotModel::frame_index(const std::string& frame_name) const {
  for (std::size_t i = 0; i < frames.size(); ++i)
    if (frames[i].name == frame_name) return static_cast<int>(i);
  return -1;
}

RobotModel load_model(const std::string& urdf_path, const ModelOptions& options) {
  std::ifstream file(urdf_path);
  if (!std::filesystem::is_regular_file(urdf_path) || !file)
    throw ModelError(fmt::format("{}: URDF file not found or not readable", urdf_path));
  std::stringstream text;
  text << file.rdbuf();

  CapturingHandler handler;
  console_bridge::useOutputHandler(&handler);
  urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(text.str());
  console_bridge::restorePreviousOutputHandler();
  if (!urdf)
    throw ModelError(fmt::format("{}: not a valid URDF: {}", urdf_path,
                                 handler.messages.empty() ? "urdfdom rejected it" : handler.messages));
  return TreeBuilder(urdf_path, *urdf, options).build();
}

}  // namespace codegen
