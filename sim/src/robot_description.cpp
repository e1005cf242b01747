#include "sim/robot_description.hpp"

#include <fmt/format.h>
#include <urdf_parser/urdf_parser.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>

namespace sim {
namespace {

Eigen::Isometry3d to_iso(const urdf::Pose& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).toRotationMatrix();
  X.translation() << p.position.x, p.position.y, p.position.z;
  return X;
}

// A <collision> mesh's file: see CollisionMesh.
std::string resolve_mesh(const std::string& urdf_path, const std::string& uri) {
  const std::filesystem::path dir = std::filesystem::path(urdf_path).parent_path();
  if (uri.rfind("package://", 0) == 0) {
    const size_t at = uri.rfind("meshes/");
    if (at == std::string::npos)
      throw std::runtime_error(fmt::format("{}: mesh '{}' has no 'meshes/' folder to map below the URDF's", urdf_path, uri));
    return (dir / uri.substr(at)).string();
  }
  if (uri.rfind("file://", 0) == 0) return uri.substr(7);
  return (dir / uri).string();
}

// Adds a link's inertial (expressed in the link frame) to a body, the link sitting at X_bl.
void add_inertial(Body& b, const urdf::Link& link, const Eigen::Isometry3d& X_bl) {
  if (!link.inertial || link.inertial->mass <= 0.0) return;
  const auto& in = *link.inertial;
  const Eigen::Isometry3d X_bi = X_bl * to_iso(in.origin);
  Eigen::Matrix3d I_i;
  I_i << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  const Eigen::Matrix3d R = X_bi.linear();
  const double m1 = b.mass, m2 = in.mass, m = m1 + m2;
  const Eigen::Vector3d c1 = b.com, c2 = X_bi.translation(), c = (m1 * c1 + m2 * c2) / m;
  auto shift = [](double mass, const Eigen::Vector3d& d) {
    return Eigen::Matrix3d(mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose()));
  };
  b.inertia = b.inertia + shift(m1, c1 - c) + R * I_i * R.transpose() + shift(m2, c2 - c);
  b.com = c;
  b.mass = m;
}

}  // namespace

double RobotDescription::total_mass() const {
  double m = 0.0;
  for (const auto& b : bodies) m += b.mass;
  return m;
}

int RobotDescription::hinge_index(const std::string& joint_name) const {
  for (size_t i = 0; i < hinges.size(); ++i)
    if (hinges[i].name == joint_name) return int(i);
  return -1;
}

const LinkPlacement& RobotDescription::link(const std::string& name) const {
  auto it = links.find(name);
  if (it == links.end()) throw std::runtime_error(fmt::format("robot description: no link '{}'", name));
  return it->second;
}

RobotDescription load_robot_description(const std::string& urdf_path) {
  std::ifstream in(urdf_path);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot open URDF", urdf_path));
  std::stringstream ss;
  ss << in.rdbuf();
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(ss.str());
  if (!model) throw std::runtime_error(fmt::format("{}: urdfdom could not parse it (reason above)", urdf_path));

  RobotDescription d;
  d.source = urdf_path;
  // Depth-first from the root: a fixed joint extends the current body, a revolute one starts one.
  std::function<void(const urdf::Link&, int, const Eigen::Isometry3d&)> visit =
      [&](const urdf::Link& link, int body, const Eigen::Isometry3d& X_bl) {
        d.links[link.name] = {body, X_bl};
        for (const auto& c : link.collision_array) {
          if (!c->geometry || c->geometry->type != urdf::Geometry::MESH) continue;
          const auto& mesh = static_cast<const urdf::Mesh&>(*c->geometry);
          d.collision_meshes.push_back({link.name, resolve_mesh(urdf_path, mesh.filename),
                                        Eigen::Vector3d(mesh.scale.x, mesh.scale.y, mesh.scale.z), to_iso(c->origin)});
        }
        add_inertial(d.bodies[size_t(body)], link, X_bl);
        for (const auto& child : link.child_links) {
          const urdf::Joint& j = *child->parent_joint;
          const Eigen::Isometry3d X_lc = to_iso(j.parent_to_joint_origin_transform);
          if (j.type == urdf::Joint::FIXED) {
            visit(*child, body, X_bl * X_lc);
          } else if (j.type == urdf::Joint::REVOLUTE) {
            if (!j.limits)
              throw std::runtime_error(fmt::format("{}: joint '{}' has no <limit>", urdf_path, j.name));
            Hinge h;
            h.name = j.name;
            h.parent = body;
            h.X_parent_child0 = X_bl * X_lc;
            h.axis = Eigen::Vector3d(j.axis.x, j.axis.y, j.axis.z).normalized();
            h.lower = j.limits->lower;
            h.upper = j.limits->upper;
            h.effort = j.limits->effort;
            h.velocity = j.limits->velocity;
            d.bodies.push_back({child->name, 0.0, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Zero()});
            h.child = int(d.bodies.size()) - 1;
            d.hinges.push_back(h);
            visit(*child, h.child, Eigen::Isometry3d::Identity());
          } else {
            throw std::runtime_error(fmt::format(
                "{}: joint '{}': only revolute and fixed joints are simulated", urdf_path, j.name));
          }
        }
      };
  const urdf::Link& root = *model->getRoot();
  d.bodies.push_back({root.name, 0.0, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Zero()});
  visit(root, 0, Eigen::Isometry3d::Identity());
  for (const auto& b : d.bodies)
    if (b.mass <= 0.0)
      throw std::runtime_error(fmt::format("{}: body '{}' has no mass (cannot simulate it)", urdf_path, b.name));
  return d;
}

}  // namespace sim
