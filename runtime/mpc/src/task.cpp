#include "mpc/task.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>
#include <stdexcept>

namespace mpc {
namespace {

// Field access with errors of the form "<file>: <path>: <what>".
struct Reader {
  std::string file;

  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    throw std::runtime_error(fmt::format("{}: {}: {}", file, path, what));
  }
  YAML::Node need(const YAML::Node& n, const std::string& key, const std::string& path) const {
    const YAML::Node v = n[key];
    if (!v) fail(path + "." + key, "missing");
    return v;
  }
  void keys(const YAML::Node& n, const std::string& path, const std::set<std::string>& allowed) const {
    if (!n.IsMap()) fail(path, "expected a map");
    for (const auto& kv : n) {
      const std::string k = kv.first.as<std::string>();
      if (!allowed.count(k)) fail(path + "." + k, "unknown field");
    }
  }
  double num(const YAML::Node& n, const std::string& key, const std::string& path) const {
    const YAML::Node v = need(n, key, path);
    double x = 0;
    try {
      x = v.as<double>();
    } catch (const YAML::Exception&) {
      fail(path + "." + key, "expected a number");
    }
    if (!std::isfinite(x)) fail(path + "." + key, "not finite");
    return x;
  }
  double positive(const YAML::Node& n, const std::string& key, const std::string& path) const {
    const double x = num(n, key, path);
    if (x <= 0) fail(path + "." + key, fmt::format("must be > 0 (got {})", x));
    return x;
  }
  double nonneg(const YAML::Node& n, const std::string& key, const std::string& path) const {
    const double x = num(n, key, path);
    if (x < 0) fail(path + "." + key, fmt::format("must be >= 0 (got {})", x));
    return x;
  }
  int pixels(const YAML::Node& n, const std::string& key, const std::string& path) const {
    const double x = positive(n, key, path);
    if (x != std::floor(x) || x > 1e6) fail(path + "." + key, fmt::format("must be a whole number of pixels (got {})", x));
    return static_cast<int>(x);
  }
  std::string str(const YAML::Node& n, const std::string& key, const std::string& path) const {
    const YAML::Node v = need(n, key, path);
    if (!v.IsScalar()) fail(path + "." + key, "expected a string");
    return v.as<std::string>();
  }
  bool flag(const YAML::Node& n, const std::string& key, const std::string& path) const {
    if (!n[key]) return false;
    try {
      return n[key].as<bool>();
    } catch (const YAML::Exception&) {
      fail(path + "." + key, "expected true or false");
    }
  }
  template <int N>
  Eigen::Matrix<double, N, 1> vec(const YAML::Node& v, const std::string& path) const {
    if (!v || !v.IsSequence() || static_cast<int>(v.size()) != N)
      fail(path, fmt::format("expected a list of {} numbers", N));
    Eigen::Matrix<double, N, 1> x;
    for (int i = 0; i < N; ++i) {
      try {
        x[i] = v[i].as<double>();
      } catch (const YAML::Exception&) {
        fail(fmt::format("{}[{}]", path, i), "expected a number");
      }
      if (!std::isfinite(x[i])) fail(fmt::format("{}[{}]", path, i), "not finite");
    }
    return x;
  }
};

CameraSpec readCamera(const Reader& r, const YAML::Node& n) {
  r.keys(n, "camera", {"frame", "width", "height", "fx", "fy", "cx", "cy"});
  CameraSpec c;
  c.frame = r.str(n, "frame", "camera");
  c.width = r.pixels(n, "width", "camera");
  c.height = r.pixels(n, "height", "camera");
  c.fx = r.positive(n, "fx", "camera");
  c.fy = r.positive(n, "fy", "camera");
  c.cx = r.num(n, "cx", "camera");
  c.cy = r.num(n, "cy", "camera");
  return c;
}

WeightSpec readWeights(const Reader& r, const YAML::Node& n) {
  // Each weight once: its key, its member, and whether the task must give it (else the member's
  // default stands). The key set of r.keys comes from the same table.
  struct Field {
    const char* key;
    double WeightSpec::*member;
    bool required;
  };
  static constexpr Field kFields[] = {
      {"com", &WeightSpec::com, true},
      {"foot", &WeightSpec::foot, true},
      {"foot_impact_velocity", &WeightSpec::foot_impact_velocity, true},
      {"hand", &WeightSpec::hand, true},
      {"hand_hold", &WeightSpec::hand_hold, true},
      {"hand_impact", &WeightSpec::hand_impact, true},
      {"hand_orientation", &WeightSpec::hand_orientation, false},
      {"hand_angular_velocity", &WeightSpec::hand_angular_velocity, false},
      {"hand_angular_velocity_on_table", &WeightSpec::hand_angular_velocity_on_table, false},
      {"hand_above_table", &WeightSpec::hand_above_table, false},
      {"hand_contact", &WeightSpec::hand_contact, false},
      {"hand_load_ramp", &WeightSpec::hand_load_ramp, false},
      {"hand_force", &WeightSpec::hand_force, false},
      {"arm_touchdown_velocity", &WeightSpec::arm_touchdown_velocity, false},
      {"posture_base", &WeightSpec::posture_base, true},
      {"posture_legs", &WeightSpec::posture_legs, true},
      {"posture_torso", &WeightSpec::posture_torso, true},
      {"posture_arms", &WeightSpec::posture_arms, true},
      {"posture_head", &WeightSpec::posture_head, true},
      {"velocity", &WeightSpec::velocity, true},
      {"control", &WeightSpec::control, true},
      {"torque_limits", &WeightSpec::torque_limits, true},
      {"joint_limits", &WeightSpec::joint_limits, true},
      {"friction", &WeightSpec::friction, true},
      {"center_of_pressure", &WeightSpec::center_of_pressure, true},
      {"yaw_moment", &WeightSpec::yaw_moment, false},
      {"visual", &WeightSpec::visual, true},
      {"terminal", &WeightSpec::terminal, false},
      {"plan_tracking", &WeightSpec::plan_tracking, false},
  };
  const std::string p = "weights";
  std::set<std::string> allowed;
  for (const Field& f : kFields) allowed.insert(f.key);
  r.keys(n, p, allowed);
  WeightSpec w;
  for (const Field& f : kFields)
    if (f.required || n[f.key]) w.*f.member = r.nonneg(n, f.key, p);
  if (!n["hand_angular_velocity_on_table"]) w.hand_angular_velocity_on_table = w.hand_angular_velocity;
  return w;
}

PhaseSpec readPhase(const Reader& r, const YAML::Node& n, const std::string& p) {
  r.keys(n, p, {"name", "duration", "contacts", "com", "swing", "hand_reach", "visual", "impact_at_end"});
  PhaseSpec ph;
  ph.name = r.str(n, "name", p);
  ph.duration = r.positive(n, "duration", p);
  ph.contacts = r.str(n, "contacts", p);
  if (const YAML::Node c = n["com"]) {
    const std::string pc = p + ".com";
    r.keys(c, pc, {"over", "offset"});
    ph.com.set = true;
    ph.com.over = r.str(c, "over", pc);
    if (ph.com.over != "left_foot" && ph.com.over != "right_foot" && ph.com.over != "feet")
      r.fail(pc + ".over", fmt::format("'{}' is not one of left_foot, right_foot, feet", ph.com.over));
    if (c["offset"]) ph.com.offset = r.vec<3>(c["offset"], pc + ".offset");
  }
  if (const YAML::Node s = n["swing"]) {
    const std::string ps = p + ".swing";
    r.keys(s, ps, {"contact", "step", "apex"});
    ph.swing.set = true;
    ph.swing.contact = r.str(s, "contact", ps);
    if (ph.swing.contact != "left_foot" && ph.swing.contact != "right_foot")
      r.fail(ps + ".contact", fmt::format("'{}' is not one of left_foot, right_foot", ph.swing.contact));
    ph.swing.step = r.vec<3>(r.need(s, "step", ps), ps + ".step");
    ph.swing.apex = r.nonneg(s, "apex", ps);
  }
  ph.hand_reach = r.flag(n, "hand_reach", p);
  ph.visual = r.flag(n, "visual", p);
  ph.impact_at_end = r.flag(n, "impact_at_end", p);
  return ph;
}

// integrator: optional, semi-implicit Euler by default.
runtime::Integrator readIntegrator(const Reader& r, const YAML::Node& root) {
  if (!root["integrator"]) return runtime::Integrator::SemiImplicitEuler;
  const std::string name = r.str(root, "integrator", "task");
  if (name == "semi_implicit_euler") return runtime::Integrator::SemiImplicitEuler;
  if (name == "rk4") return runtime::Integrator::RK4;
  r.fail("task.integrator", fmt::format("unknown integrator '{}' (semi_implicit_euler or rk4)", name));
}

// robot: the SRDF (relative to the task file) and the start posture.
void readRobot(const Reader& r, const YAML::Node& robot, Task& t) {
  r.keys(robot, "robot", {"srdf", "posture"});
  t.srdf = t.file.parent_path() / r.str(robot, "srdf", "robot");
  t.srdf = t.srdf.lexically_normal();
  if (!std::filesystem::exists(t.srdf)) r.fail("robot.srdf", fmt::format("{} does not exist", t.srdf.string()));
  t.posture = r.str(robot, "posture", "robot");
}

// table: its top's height, centre and extents.
TableSpec readTable(const Reader& r, const YAML::Node& table) {
  r.keys(table, "table", {"top_height", "center", "size"});
  TableSpec s;
  s.top_height = r.positive(table, "top_height", "table");
  s.center = r.vec<2>(r.need(table, "center", "table"), "table.center");
  s.size = r.vec<2>(r.need(table, "size", "table"), "table.size");
  if ((s.size.array() <= 0).any()) r.fail("table.size", "extents must be > 0");
  return s;
}

// hand_contact, after the table: its point is on the table's top.
void readHandContact(const Reader& r, const YAML::Node& hand, Task& t) {
  r.keys(hand, "hand_contact", {"contact", "point", "clearance", "up_axis", "arm_joints"});
  t.hand_contact_name = r.str(hand, "contact", "hand_contact");
  t.hand_clearance = r.nonneg(hand, "clearance", "hand_contact");
  t.hand_contact_W = r.vec<3>(r.need(hand, "point", "hand_contact"), "hand_contact.point");
  if (const YAML::Node joints = hand["arm_joints"]) {
    if (!joints.IsSequence()) r.fail("hand_contact.arm_joints", "expected a list of joint names");
    for (std::size_t i = 0; i < joints.size(); ++i) {
      if (!joints[i].IsScalar()) r.fail(fmt::format("hand_contact.arm_joints[{}]", i), "expected a joint name");
      t.hand_arm_joints.push_back(joints[i].as<std::string>());
    }
  }
  if (hand["up_axis"]) {
    t.hand_up_axis = r.vec<3>(hand["up_axis"], "hand_contact.up_axis");
    if (!(t.hand_up_axis.norm() > 0)) r.fail("hand_contact.up_axis", "must be a non-zero vector");
    t.hand_up_axis.normalize();
  }
  if (std::abs(t.hand_contact_W.z() - t.table.top_height) > 1e-9)
    r.fail("hand_contact.point", fmt::format("z = {} is not on the table top (top_height = {})",
                                             t.hand_contact_W.z(), t.table.top_height));
  if (!t.table.covers(t.hand_contact_W.head<2>()))
    r.fail("hand_contact.point", "the point's xy is outside the table top");
}

// visual_targets, after the camera: the desired positions are in its image.
void readVisualTargets(const Reader& r, const YAML::Node& vis, Task& t) {
  r.keys(vis, "visual_targets", {"points", "desired_px"});
  const YAML::Node pts = r.need(vis, "points", "visual_targets");
  const YAML::Node px = r.need(vis, "desired_px", "visual_targets");
  if (!pts.IsSequence() || pts.size() != 4) r.fail("visual_targets.points", "expected 4 points");
  if (!px.IsSequence() || px.size() != 4) r.fail("visual_targets.desired_px", "expected 4 image positions");
  for (int i = 0; i < 4; ++i) {
    t.visual.points_W[i] = r.vec<3>(pts[i], fmt::format("visual_targets.points[{}]", i));
    t.visual.desired_px[i] = r.vec<2>(px[i], fmt::format("visual_targets.desired_px[{}]", i));
    const Eigen::Vector2d& s = t.visual.desired_px[i];
    if (s.x() < 0 || s.y() < 0 || s.x() > t.camera.width || s.y() > t.camera.height)
      r.fail(fmt::format("visual_targets.desired_px[{}]", i), "outside the image");
  }
}

// contacts: the contact stabilisation gains, friction and the soles' CoP region.
void readContacts(const Reader& r, const YAML::Node& c, Task& t) {
  r.keys(c, "contacts", {"baumgarte_kp", "baumgarte_kd", "friction_mu", "foot_support"});
  t.baumgarte_kp = r.nonneg(c, "baumgarte_kp", "contacts");
  t.baumgarte_kd = r.nonneg(c, "baumgarte_kd", "contacts");
  t.friction_mu = r.positive(c, "friction_mu", "contacts");
  t.foot_support = r.vec<2>(r.need(c, "foot_support", "contacts"), "contacts.foot_support");
  if (!(t.foot_support.minCoeff() > 0)) r.fail("contacts.foot_support", "half sizes must be positive");
}

// phases, after dt: each lasts whole nodes, and the last has no impact to end on.
void readPhases(const Reader& r, const YAML::Node& phases, Task& t) {
  if (!phases.IsSequence() || phases.size() == 0) r.fail("phases", "expected a non-empty list");
  for (std::size_t i = 0; i < phases.size(); ++i)
    t.phases.push_back(readPhase(r, phases[i], fmt::format("phases[{}]", i)));
  if (t.phases.back().impact_at_end) r.fail(fmt::format("phases[{}].impact_at_end", t.phases.size() - 1),
                                            "the last phase has no next contact set to impact into");
  for (std::size_t i = 0; i < t.phases.size(); ++i) {
    const double n = t.phases[i].duration / t.dt;
    if (std::abs(n - std::round(n)) > 1e-6)
      r.fail(fmt::format("phases[{}].duration", i), fmt::format("{} s is not a multiple of dt = {} s",
                                                                 t.phases[i].duration, t.dt));
  }
}

}  // namespace

double Task::duration() const {
  double d = 0;
  for (const auto& p : phases) d += p.duration;
  return d;
}

Task loadTask(const std::filesystem::path& file) {
  Reader r{file.string()};
  if (std::filesystem::is_directory(file))  // it would reach yaml-cpp's stream as an ios_failure
    throw std::runtime_error(fmt::format("{}: cannot open the task file", file.string()));
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::BadFile&) {
    throw std::runtime_error(fmt::format("{}: cannot open the task file", file.string()));
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(fmt::format("{}: line {}: {}", file.string(), e.mark.line + 1, e.msg));
  }
  r.keys(root, "task",
         {"robot", "dt", "integrator", "camera", "table", "hand_contact", "visual_targets", "weights", "contacts",
          "phases"});
  Task t;
  t.file = std::filesystem::absolute(file);
  readRobot(r, r.need(root, "robot", "task"), t);
  t.dt = r.positive(root, "dt", "task");
  t.integrator = readIntegrator(r, root);
  t.camera = readCamera(r, r.need(root, "camera", "task"));
  t.table = readTable(r, r.need(root, "table", "task"));
  readHandContact(r, r.need(root, "hand_contact", "task"), t);
  readVisualTargets(r, r.need(root, "visual_targets", "task"), t);
  t.weights = readWeights(r, r.need(root, "weights", "task"));
  if (t.weights.arm_touchdown_velocity > 0 && t.hand_arm_joints.empty())
    r.fail("weights.arm_touchdown_velocity", "needs the arm's joints in hand_contact.arm_joints");
  readContacts(r, r.need(root, "contacts", "task"), t);
  readPhases(r, r.need(root, "phases", "task"), t);
  return t;
}

Task withTargetsShifted(const Task& task, const Eigen::Vector3d& shift) {
  Task moved = task;
  for (Eigen::Vector3d& p : moved.visual.points_W) p += shift;
  return moved;
}

}  // namespace mpc
