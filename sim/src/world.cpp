#include "sim/world.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <mutex>
#include <stdexcept>

namespace sim {
namespace {

// Contact joints of one step, preallocated: TALOS standing at the table makes a few tens (up to 8
// per box pair). More is a simulation gone wrong, and an error rather than contacts dropped.
constexpr int kMaxContacts = 512;

std::once_flag g_ode_init;

void to_ode(const Eigen::Matrix3d& R, dMatrix3 out) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out[4 * i + j] = R(i, j);
    out[4 * i + 3] = 0.0;
  }
}

Eigen::Matrix3d from_ode(const dReal* R) {
  Eigen::Matrix3d M;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) M(i, j) = R[4 * i + j];
  return M;
}

// Distance from a point to a box (centre c, rotation R, half extents h); 0 inside.
double point_box_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& c, const Eigen::Matrix3d& R,
                          const Eigen::Vector3d& h) {
  const Eigen::Vector3d local = R.transpose() * (p - c);
  return (local.cwiseAbs() - h).cwiseMax(0.0).norm();
}

struct BoxPose {
  Eigen::Vector3d c, h;
  Eigen::Matrix3d R;
  Eigen::Vector3d vertex(int i) const {
    return c + R * Eigen::Vector3d(i & 1 ? h.x() : -h.x(), i & 2 ? h.y() : -h.y(), i & 4 ? h.z() : -h.z());
  }
};

BoxPose box_pose(dGeomID g) {
  dVector3 len;
  dGeomBoxGetLengths(g, len);
  const dReal* p = dGeomGetPosition(g);
  return {Eigen::Vector3d(p[0], p[1], p[2]), 0.5 * Eigen::Vector3d(len[0], len[1], len[2]), from_ode(dGeomGetRotation(g))};
}

// Each body's parent body (-1 for the base): its one parent hinge's.
std::vector<int> parent_bodies(const RobotDescription& robot) {
  std::vector<int> parent(robot.bodies.size(), -1);
  for (const Hinge& h : robot.hinges) parent[size_t(h.child)] = h.parent;
  return parent;
}

// Hinges on the tree path between bodies a and b.
int hinges_between(const std::vector<int>& parent, int a, int b) {
  auto depth = [&](int body) {
    int d = 0;
    for (; parent[size_t(body)] >= 0; body = parent[size_t(body)]) ++d;
    return d;
  };
  int da = depth(a), db = depth(b), n = 0;
  for (; da > db; --da, ++n) a = parent[size_t(a)];
  for (; db > da; --db, ++n) b = parent[size_t(b)];
  for (; a != b; n += 2) {
    a = parent[size_t(a)];
    b = parent[size_t(b)];
  }
  return n;
}

}  // namespace

World::World(const RobotDescription& robot, const CollisionBoxes& boxes, const Srdf* srdf, const WorldConfig& cfg,
             const std::vector<std::string>& joint_order)
    : robot_(robot), cfg_(cfg), nj_(int(joint_order.size())) {
  std::call_once(g_ode_init, [] { dInitODE2(0); });
  dAllocateODEDataForThread(dAllocateMaskAll);
  if (!dCheckConfiguration("ODE_double_precision"))
    throw std::runtime_error("sim::World: libode is not the double-precision build");
  map_joints(joint_order);
  create_world();
  create_bodies_and_hinges();
  create_robot_geometry(boxes, srdf);
  create_floor_and_table();
  feedback_.resize(kMaxContacts);
  robot_first_.resize(kMaxContacts);
  records_.reserve(kMaxContacts);
  scratch_.resize(size_t(cfg_.contact.max_points_per_pair));
}

void World::map_joints(const std::vector<std::string>& joint_order) {
  if (int(robot_.hinges.size()) != nj_)
    throw std::runtime_error(fmt::format("{}: {} hinges, but the state has {} joints (a URDF other than the one "
                                         "the kernels were generated from?)", robot_.source, robot_.hinges.size(), nj_));
  hinge_of_joint_.resize(size_t(nj_));
  joint_of_hinge_.assign(size_t(nj_), -1);
  for (int j = 0; j < nj_; ++j) {
    const int h = robot_.hinge_index(joint_order[size_t(j)]);
    if (h < 0) throw std::runtime_error(fmt::format("sim::World: joint '{}' is not a hinge of the robot", joint_order[size_t(j)]));
    hinge_of_joint_[size_t(j)] = h;
    joint_of_hinge_[size_t(h)] = j;
  }
}

void World::create_world() {
  world_ = dWorldCreate();
  dWorldSetGravity(world_, 0, 0, cfg_.gravity);
  dWorldSetERP(world_, cfg_.joint_erp);
  dWorldSetCFM(world_, 1e-10);  // joints nearly rigid; contacts get their own ERP/CFM
  dWorldSetAutoDisableFlag(world_, 0);
  dWorldSetQuickStepNumIterations(world_, 100);
  // A simple space (all-pairs AABB test, ~50 geoms): ODE's hash space allocates on every collide.
  space_ = dSimpleSpaceCreate(nullptr);
  contact_group_ = dJointGroupCreate(0);
  const auto soft_contact = [k = cfg_.contact.stiffness, h = cfg_.dt](double c, double& erp, double& cfm) {
    erp = h * k / (h * k + c);
    cfm = 1.0 / (h * k + c);
  };
  soft_contact(cfg_.contact.damping, erp_, cfm_);
  soft_contact(cfg_.contact.sole_damping, sole_erp_, sole_cfm_);
}

void World::create_bodies_and_hinges() {
  // Bodies at q = 0 (base at the origin, every joint at zero): the hinges take this as angle 0.
  std::vector<Eigen::Isometry3d> X(robot_.bodies.size(), Eigen::Isometry3d::Identity());
  for (const auto& hg : robot_.hinges) X[size_t(hg.child)] = X[size_t(hg.parent)] * hg.X_parent_child0;
  for (size_t b = 0; b < robot_.bodies.size(); ++b) {
    const Body& bd = robot_.bodies[b];
    dBodyID id = dBodyCreate(world_);
    dMass m;
    dMassSetParameters(&m, bd.mass, 0, 0, 0, bd.inertia(0, 0), bd.inertia(1, 1), bd.inertia(2, 2), bd.inertia(0, 1),
                       bd.inertia(0, 2), bd.inertia(1, 2));
    dBodySetMass(id, &m);
    const Eigen::Vector3d p = X[b] * bd.com;
    dBodySetPosition(id, p.x(), p.y(), p.z());
    dMatrix3 R;
    to_ode(X[b].linear(), R);
    dBodySetRotation(id, R);
    bodies_.push_back(id);
  }
  for (const auto& hg : robot_.hinges) {
    dJointID j = dJointCreateHinge(world_, nullptr);
    dJointAttach(j, bodies_[size_t(hg.child)], bodies_[size_t(hg.parent)]);  // angle: child w.r.t. parent
    const Eigen::Vector3d a = X[size_t(hg.child)].translation(), ax = X[size_t(hg.child)].linear() * hg.axis;
    dJointSetHingeAnchor(j, a.x(), a.y(), a.z());
    dJointSetHingeAxis(j, ax.x(), ax.y(), ax.z());
    if (cfg_.joint_limits) {
      dJointSetHingeParam(j, dParamLoStop, hg.lower);
      dJointSetHingeParam(j, dParamHiStop, hg.upper);
    }
    hinges_.push_back(j);
  }
}

void World::create_robot_geometry(const CollisionBoxes& boxes, const Srdf* srdf) {
  // Collision geometry: one box per link listed in the file, the soles' boxes instead of their
  // ankles' mesh boxes.
  std::vector<std::string> ankles;
  for (const auto& sole : cfg_.sole_links) {
    const std::string& ankle = robot_.bodies[size_t(robot_.link(sole).body)].name;
    const auto ov = boxes.box_variant_overrides.find(ankle);
    if (ov == boxes.box_variant_overrides.end())
      throw std::runtime_error(fmt::format("sim::World: collision boxes have no box_variant_overrides entry for '{}' (sole of '{}')", ankle, sole));
    const Eigen::Vector3d size = ov->second.max - ov->second.min;
    Eigen::Isometry3d X_sb = Eigen::Isometry3d::Identity();
    X_sb.translation() = Eigen::Vector3d(0.5 * (ov->second.min.x() + ov->second.max.x()),
                                         0.5 * (ov->second.min.y() + ov->second.max.y()), 0.5 * size.z());
    add_box(sole, ankle, X_sb, size);  // SRDF pairs name the ankle
    geom_info_.back()->sole = true;
    ankles.push_back(ankle);
  }
  for (const auto& [name, box] : boxes.links) {
    if (!robot_.links.count(name) || std::find(ankles.begin(), ankles.end(), name) != ankles.end()) continue;
    Eigen::Isometry3d X_lb = Eigen::Isometry3d::Identity();
    X_lb.translation() = 0.5 * (box.min + box.max);
    add_box(name, name, X_lb, box.max - box.min);
  }
  if (cfg_.self_collision && cfg_.self_collision_meshes) add_self_collision_meshes();
  // Self-collision permissions by link pair: not the SRDF's disabled pairs, nor kinematic
  // neighbours (see WorldConfig::self_collision_neighbours).
  const size_t nl = link_names_.size();
  const std::vector<int> parent = parent_bodies(robot_);
  self_ok_.assign(nl, std::vector<char>(nl, 0));
  for (size_t a = 0; a < nl; ++a)
    for (size_t b = 0; b < nl; ++b) {
      const int hinges = hinges_between(parent, robot_.link(link_names_[a]).body, robot_.link(link_names_[b]).body);
      self_ok_[a][b] = cfg_.self_collision && hinges > cfg_.self_collision_neighbours &&
                       !(srdf && srdf->collision_disabled(link_names_[a], link_names_[b]));
    }
}

void World::create_floor_and_table() {
  if (cfg_.floor) {
    dGeomID g = dCreatePlane(space_, 0, 0, 1, 0);
    geom_info_.push_back(std::make_unique<GeomInfo>(GeomInfo{-1, -1, Env::kFloor}));
    dGeomSetData(g, geom_info_.back().get());
    geoms_.push_back(g);
  }
  if (cfg_.table.enabled) {
    const auto& t = cfg_.table;
    const double thickness = std::min(t.top_thickness, t.top_height);
    dGeomID g = dCreateBox(space_, t.size_x, t.size_y, thickness);
    dGeomSetPosition(g, t.x, t.y, t.top_height - 0.5 * thickness);
    geom_info_.push_back(std::make_unique<GeomInfo>(GeomInfo{-1, -1, Env::kTable}));
    dGeomSetData(g, geom_info_.back().get());
    geoms_.push_back(g);
  }
}

World::~World() {
  dJointGroupDestroy(contact_group_);
  dSpaceDestroy(space_);  // destroys its geoms
  for (dTriMeshDataID d : mesh_data_) dGeomTriMeshDataDestroy(d);
  dWorldDestroy(world_);
}

void World::add_box(const std::string& link, const std::string& collision_name, const Eigen::Isometry3d& X_link_box,
                    const Eigen::Vector3d& size) {
  attach_geom(dCreateBox(space_, size.x(), size.y(), size.z()), link, collision_name, X_link_box);
}

std::vector<TriangleMesh> load_collision_meshes(const RobotDescription& robot) {
  std::vector<TriangleMesh> out;
  for (const CollisionMesh& cm : robot.collision_meshes) {
    try {
      out.push_back(load_stl(cm.file, cm.scale));
    } catch (const std::exception& e) {
      throw std::runtime_error(fmt::format("{}: link '{}': {}", robot.source, cm.link, e.what()));
    }
  }
  return out;
}

static_assert(sizeof(dTriIndex) == sizeof(uint32_t), "TriangleMesh's indices are ODE's");

void World::add_self_collision_meshes() {
  std::vector<TriangleMesh> loaded = load_collision_meshes(robot_);
  for (size_t i = 0; i < loaded.size(); ++i) {
    const CollisionMesh& cm = robot_.collision_meshes[i];
    meshes_.push_back(std::make_unique<TriangleMesh>(std::move(loaded[i])));
    const TriangleMesh& m = *meshes_.back();
    dTriMeshDataID data = dGeomTriMeshDataCreate();
    dGeomTriMeshDataBuildDouble(data, m.vertices.data(), 3 * sizeof(double), m.vertexCount(), m.triangles.data(),
                                int(m.triangles.size()), 3 * sizeof(uint32_t));
    mesh_data_.push_back(data);
    // The link's box keeps the floor and the table; its mesh takes the robot-robot contacts.
    for (auto& info : geom_info_)
      if (info->env == Env::kRobot && link_names_[size_t(info->link_index)] == cm.link) info->meets_robot = false;
    attach_geom(dCreateTriMesh(space_, data, nullptr, nullptr, nullptr), cm.link, cm.link, cm.X_link_mesh);
    geom_info_.back()->meets_env = false;
  }
}

void World::attach_geom(dGeomID g, const std::string& link, const std::string& collision_name,
                        const Eigen::Isometry3d& X_link_geom) {
  const int body = robot_.link(link).body;
  dGeomSetBody(g, bodies_[size_t(body)]);
  // Offsets are relative to the ODE body, which sits at the centre of mass with the body's axes.
  const Eigen::Isometry3d X_bg = robot_.link(link).X_body_link * X_link_geom;
  const Eigen::Vector3d off = X_bg.translation() - robot_.bodies[size_t(body)].com;
  dGeomSetOffsetPosition(g, off.x(), off.y(), off.z());
  dMatrix3 R;
  to_ode(X_bg.linear(), R);
  dGeomSetOffsetRotation(g, R);
  link_names_.push_back(collision_name);
  geom_info_.push_back(std::make_unique<GeomInfo>(GeomInfo{body, int(link_names_.size()) - 1, Env::kRobot}));
  dGeomSetData(g, geom_info_.back().get());
  geoms_.push_back(g);
}

void World::set_state(const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  if (q.size() != nq() || v.size() != nv())
    throw std::runtime_error(fmt::format("sim::World::set_state: q has {} (want {}), v {} (want {})", q.size(), nq(), v.size(), nv()));
  const size_t nb = robot_.bodies.size();
  std::vector<Eigen::Isometry3d> X(nb);
  std::vector<Eigen::Vector3d> w(nb), vo(nb);  // world angular velocity, world velocity of the body origin
  X[0] = Eigen::Isometry3d::Identity();
  X[0].linear() = Eigen::Quaterniond(q[6], q[3], q[4], q[5]).normalized().toRotationMatrix();
  X[0].translation() = q.head<3>();
  vo[0] = X[0].linear() * v.head<3>();
  w[0] = X[0].linear() * v.segment<3>(3);
  for (size_t h = 0; h < robot_.hinges.size(); ++h) {
    const Hinge& hg = robot_.hinges[h];
    const int j = joint_of_hinge_[h];
    const size_t c = size_t(hg.child), p = size_t(hg.parent);
    X[c] = X[p] * hg.X_parent_child0 * Eigen::AngleAxisd(q[7 + j], hg.axis);
    w[c] = w[p] + X[c].linear() * hg.axis * v[6 + j];
    vo[c] = vo[p] + w[p].cross(X[c].translation() - X[p].translation());
  }
  for (size_t b = 0; b < nb; ++b) {
    const Eigen::Vector3d rc = X[b].linear() * robot_.bodies[b].com;
    const Eigen::Vector3d pc = X[b].translation() + rc, vc = vo[b] + w[b].cross(rc);
    dBodySetPosition(bodies_[b], pc.x(), pc.y(), pc.z());
    dMatrix3 R;
    to_ode(X[b].linear(), R);
    dBodySetRotation(bodies_[b], R);
    dBodySetLinearVel(bodies_[b], vc.x(), vc.y(), vc.z());
    dBodySetAngularVel(bodies_[b], w[b].x(), w[b].y(), w[b].z());
  }
}

Eigen::Isometry3d World::body_pose(int body) const {
  dBodyID id = bodies_[size_t(body)];
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = from_ode(dBodyGetRotation(id));
  const dReal* p = dBodyGetPosition(id);
  X.translation() = Eigen::Vector3d(p[0], p[1], p[2]) - X.linear() * robot_.bodies[size_t(body)].com;
  return X;
}

Eigen::Isometry3d World::link_pose(const std::string& link) const {
  const LinkPlacement& lp = robot_.link(link);
  return body_pose(lp.body) * lp.X_body_link;
}

void World::get_state(Eigen::VectorXd& q, Eigen::VectorXd& v) const {
  const Eigen::Isometry3d X = body_pose(0);
  const Eigen::Matrix3d R = X.linear();
  const dReal* qa = dBodyGetQuaternion(bodies_[0]);  // w, x, y, z
  q.head<3>() = X.translation();
  Eigen::Vector4d quat(qa[1], qa[2], qa[3], qa[0]);
  if (quat[3] < 0) quat = -quat;  // one hemisphere, so logged quaternions are continuous
  q.segment<4>(3) = quat.normalized();
  const dReal* lv = dBodyGetLinearVel(bodies_[0]);
  const dReal* av = dBodyGetAngularVel(bodies_[0]);
  const Eigen::Vector3d vc(lv[0], lv[1], lv[2]), w(av[0], av[1], av[2]);
  const Eigen::Vector3d vo = vc + w.cross(X.translation() - Eigen::Vector3d(dBodyGetPosition(bodies_[0])[0],
                                                                           dBodyGetPosition(bodies_[0])[1],
                                                                           dBodyGetPosition(bodies_[0])[2]));
  v.head<3>() = R.transpose() * vo;
  v.segment<3>(3) = R.transpose() * w;
  for (int j = 0; j < nj_; ++j) {
    dJointID h = hinges_[size_t(hinge_of_joint_[size_t(j)])];
    q[7 + j] = dJointGetHingeAngle(h);
    v[6 + j] = dJointGetHingeAngleRate(h);
  }
}

TableClearance World::table_clearance(const std::vector<char>& skip) const {
  TableClearance out;
  const auto table = std::find_if(geoms_.begin(), geoms_.end(), [](dGeomID g) {
    return static_cast<const GeomInfo*>(dGeomGetData(g))->env == Env::kTable;
  });
  if (table == geoms_.end()) return out;
  const BoxPose slab = box_pose(*table);
  for (dGeomID g : geoms_) {
    const auto* info = static_cast<const GeomInfo*>(dGeomGetData(g));
    if (info->env != Env::kRobot || !info->meets_env || (size_t(info->body) < skip.size() && skip[size_t(info->body)]))
      continue;
    const BoxPose box = box_pose(g);
    double d = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 8; ++i)
      d = std::min({d, point_box_distance(box.vertex(i), slab.c, slab.R, slab.h),
                    point_box_distance(slab.vertex(i), box.c, box.R, box.h)});
    if (d < out.distance) out = {d, info->body};
  }
  return out;
}

std::vector<int> World::subtree_bodies(const std::string& link) const {
  std::vector<int> out{body_of_link(link)};
  for (const auto& hg : robot_.hinges)  // hinges are in depth-first order: parents come first
    for (size_t i = 0; i < out.size(); ++i)
      if (hg.parent == out[i]) {
        out.push_back(hg.child);
        break;
      }
  return out;
}

std::vector<std::pair<std::string, std::string>> World::disable_self_contacts_at_rest() {
  std::vector<std::pair<std::string, std::string>> pairs;
  dContactGeom probe;
  for (size_t i = 0; i < geoms_.size(); ++i)
    for (size_t j = i + 1; j < geoms_.size(); ++j) {
      const auto* a = static_cast<const GeomInfo*>(dGeomGetData(geoms_[i]));
      const auto* b = static_cast<const GeomInfo*>(dGeomGetData(geoms_[j]));
      if (a->env != Env::kRobot || b->env != Env::kRobot || a->body == b->body || !a->meets_robot || !b->meets_robot)
        continue;
      char& ok_ab = self_ok_[size_t(a->link_index)][size_t(b->link_index)];
      if (!ok_ab || dCollide(geoms_[i], geoms_[j], 1, &probe, sizeof(dContactGeom)) == 0) continue;
      ok_ab = self_ok_[size_t(b->link_index)][size_t(a->link_index)] = 0;
      pairs.emplace_back(link_names_[size_t(a->link_index)], link_names_[size_t(b->link_index)]);
    }
  return pairs;
}

void World::near_callback(void* self, dGeomID a, dGeomID b) { static_cast<World*>(self)->collide(a, b); }

void World::collide(dGeomID a, dGeomID b) {
  const auto* ia = static_cast<const GeomInfo*>(dGeomGetData(a));
  const auto* ib = static_cast<const GeomInfo*>(dGeomGetData(b));
  if (ia->env != Env::kRobot && ib->env != Env::kRobot) return;  // floor vs table
  if (ia->env == Env::kRobot && ib->env == Env::kRobot) {
    if (!ia->meets_robot || !ib->meets_robot) return;
    if (ia->body == ib->body || !self_ok_[size_t(ia->link_index)][size_t(ib->link_index)]) return;
    if (dAreConnectedExcluding(bodies_[size_t(ia->body)], bodies_[size_t(ib->body)], dJointTypeContact)) return;
  } else if (!(ia->env == Env::kRobot ? ia : ib)->meets_env) {
    return;
  }
  const int n = dCollide(a, b, int(scratch_.size()), &scratch_[0].geom, sizeof(dContact));
  if (records_.size() + size_t(n) > feedback_.size()) {
    contacts_overflowed_ = true;  // thrown by step(), not through ODE's collision callback
    return;
  }
  for (int i = 0; i < n; ++i) {
    dContact& c = scratch_[size_t(i)];
    c.surface.mode = dContactSoftERP | dContactSoftCFM | dContactApprox1;
    c.surface.mu = cfg_.contact.mu;
    const bool sole = ia->sole || ib->sole;
    c.surface.soft_erp = sole ? sole_erp_ : erp_;
    c.surface.soft_cfm = sole ? sole_cfm_ : cfm_;
    dJointID j = dJointCreateContact(world_, contact_group_, &c);
    dBodyID ba = ia->body >= 0 ? bodies_[size_t(ia->body)] : nullptr;
    dBodyID bb = ib->body >= 0 ? bodies_[size_t(ib->body)] : nullptr;
    dJointAttach(j, ba, bb);
    dJointFeedback* f = &feedback_[records_.size()];
    dJointSetFeedback(j, f);
    ContactRecord r;
    const bool a_robot = ia->env == Env::kRobot;
    r.body = a_robot ? ia->body : ib->body;
    r.env = a_robot ? ib->env : ia->env;
    r.other_body = r.env == Env::kRobot ? ib->body : -1;
    r.position = Eigen::Vector3d(c.geom.pos[0], c.geom.pos[1], c.geom.pos[2]);
    r.force_on_body.setZero();
    robot_first_[records_.size()] = a_robot;  // which side of the joint the robot body is
    records_.push_back(r);
  }
}

void World::step(const Eigen::VectorXd& tau, int push_body, const Eigen::Vector3d& push_force) {
  for (int j = 0; j < nj_; ++j) dJointAddHingeTorque(hinges_[size_t(hinge_of_joint_[size_t(j)])], tau[j]);
  if (push_body >= 0) dBodyAddForce(bodies_[size_t(push_body)], push_force.x(), push_force.y(), push_force.z());
  records_.clear();
  dSpaceCollide(space_, this, &World::near_callback);
  if (contacts_overflowed_)
    throw std::runtime_error(fmt::format("sim::World: more than {} contacts in one step", kMaxContacts));
  if (cfg_.quick_step)
    dWorldQuickStep(world_, cfg_.dt);
  else
    dWorldStep(world_, cfg_.dt);
  for (size_t i = 0; i < records_.size(); ++i) {
    const dJointFeedback& f = feedback_[i];
    records_[i].force_on_body = robot_first_[i] ? Eigen::Vector3d(f.f1[0], f.f1[1], f.f1[2]) : Eigen::Vector3d(f.f2[0], f.f2[1], f.f2[2]);
  }
  dJointGroupEmpty(contact_group_);
  t_ += cfg_.dt;
}

}  // namespace sim
