// Proves that DartOracle reports DART's dynamics in our (Pinocchio's) conventions, using identities
// that do not go through DART's dynamics algorithms:
// - masses and inertias read independently with urdfdom;
// - velocity map: DART's body velocities equal finite differences of DART's placements along our
//   integrate(q, v) (base twist in the base frame, [linear; angular]);
// - M: 0.5 v^T M v equals the kinetic energy summed from urdfdom inertias and those velocities;
// - gravity: the gradient of the potential energy along our integrate;
// - bias: Lagrange (joints) / Euler-Poincare (base twist) equations from finite differences of M;
// - closed forms on tiny hand-written URDFs; the base wrench of the weight on the free flyers.
#include "dart_oracle.hpp"

#include <dart/dynamics/BodyNode.hpp>
#include <dart/dynamics/Skeleton.hpp>
#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <stdexcept>

namespace {

using talos::oracles::DartDynamics;
using talos::oracles::DartOracle;
using Eigen::MatrixXd;
using Eigen::Matrix3d;
using Eigen::Vector3d;
using Eigen::VectorXd;

constexpr double kG = 9.81;

// ---------------------------------------------------------------------------------------------
// Small helpers

double rel_err(const MatrixXd& a, const MatrixXd& b, double floor = 1.0) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(b.cwiseAbs().maxCoeff(), floor);
}

Matrix3d skew(const Vector3d& x) {
  Matrix3d s;
  s << 0, -x.z(), x.y(), x.z(), 0, -x.x(), -x.y(), x.x(), 0;
  return s;
}

// Largest error per identity over all robots, printed at the end for the report.
std::map<std::string, double>& worst() {
  static std::map<std::string, double> m;
  return m;
}
void record(const std::string& what, double err) {
  double& w = worst()[what];
  w = std::max(w, err);
}
class PrintWorst : public ::testing::Environment {
 public:
  void TearDown() override {
    for (const auto& [k, v] : worst()) std::cout << "[worst] " << k << " = " << v << "\n";
  }
};
[[maybe_unused]] const auto* const kPrintWorst = ::testing::AddGlobalTestEnvironment(new PrintWorst);

urdf::ModelInterfaceSharedPtr parse_urdf(const std::string& path) {
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(path);
  if (!model) throw std::runtime_error("urdfdom could not parse " + path);
  return model;
}

// Link inertia from urdfdom, in the link frame: mass, CoM c_L, rotational inertia about the CoM.
struct LinkInertia {
  double mass = 0.0;
  Vector3d com = Vector3d::Zero();
  Matrix3d inertia = Matrix3d::Zero();
};
std::map<std::string, LinkInertia> urdf_inertias(const urdf::ModelInterface& model) {
  std::map<std::string, LinkInertia> out;
  for (const auto& [name, link] : model.links_) {
    LinkInertia li;
    if (link->inertial) {
      const urdf::Inertial& in = *link->inertial;
      double x, y, z, w;
      in.origin.rotation.getQuaternion(x, y, z, w);
      const Matrix3d R_LI = Eigen::Quaterniond(w, x, y, z).toRotationMatrix();
      Matrix3d I;
      I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      li.mass = in.mass;
      li.com = Vector3d(in.origin.position.x, in.origin.position.y, in.origin.position.z);
      li.inertia = R_LI * I * R_LI.transpose();
    }
    out[name] = li;
  }
  return out;
}

double urdf_total_mass(const urdf::ModelInterface& model) {
  double m = 0.0;
  for (const auto& [name, li] : urdf_inertias(model)) m += li.mass;
  return m;
}

// Our Lie-group integrate, first order in translation (enough for derivatives at t = 0):
// p <- p + R v_lin dt, R <- R exp(w dt), joints <- joints + qdot dt.
VectorXd integrate(const VectorXd& q, const VectorXd& v, double dt, bool free_flyer) {
  VectorXd out = q;
  int oq = 0, ov = 0;
  if (free_flyer) {
    const Eigen::Quaterniond quat(q[6], q[3], q[4], q[5]);
    const Matrix3d R = quat.toRotationMatrix();
    out.head<3>() = q.head<3>() + R * v.head<3>() * dt;
    const Vector3d w = v.segment<3>(3) * dt;
    const Eigen::Quaterniond dquat(Eigen::AngleAxisd(w.norm(), w.norm() > 0 ? Vector3d(w.normalized()) : Vector3d::UnitX()));
    const Eigen::Quaterniond next = (quat * dquat).normalized();
    out.segment<4>(3) << next.x(), next.y(), next.z(), next.w();
    oq = 7;
    ov = 6;
  }
  out.tail(q.size() - oq) += v.tail(v.size() - ov) * dt;
  return out;
}

// ---------------------------------------------------------------------------------------------
// Robots under test

struct RobotCase {
  std::string name;
  std::string urdf;
  bool free_flyer;
  std::vector<std::string> joints;  // empty: every non-fixed joint from urdfdom, shuffled
};

void PrintTo(const RobotCase& rc, std::ostream* os) { *os << rc.name; }

std::vector<std::string> coordinate_joints(const urdf::ModelInterface& model) {
  std::vector<std::string> names;
  for (const auto& [name, joint] : model.joints_) {
    if (joint->type == urdf::Joint::REVOLUTE || joint->type == urdf::Joint::CONTINUOUS ||
        joint->type == urdf::Joint::PRISMATIC) {
      names.push_back(name);
    }
  }
  return names;
}

const std::vector<std::string> kArm7Joints = {
    "shoulder_pan_joint",  "shoulder_lift_joint", "upper_arm_roll_joint", "elbow_joint",
    "forearm_slide_joint", "wrist_pitch_joint",   "wrist_roll_joint"};
const std::vector<std::string> kQuadrupedJoints = {
    "lf_hip_abduction_joint", "lf_hip_flexion_joint", "lf_knee_joint", "lf_foot_slider_joint",
    "rf_hip_abduction_joint", "rf_hip_flexion_joint", "rf_knee_joint",
    "lh_hip_abduction_joint", "lh_hip_flexion_joint", "lh_knee_joint",
    "rh_hip_abduction_joint", "rh_hip_flexion_joint", "rh_knee_joint"};

std::vector<std::string> joints_of(const RobotCase& rc) {
  if (!rc.joints.empty()) return rc.joints;
  std::vector<std::string> names = coordinate_joints(*parse_urdf(rc.urdf));
  std::mt19937 rng(7);  // any order must work: shuffle urdfdom's alphabetical one
  std::shuffle(names.begin(), names.end(), rng);
  return names;
}

// Random state: joints within their limits (continuous in [-pi, pi]), any base pose and velocity.
struct State {
  VectorXd q, v;
};
State random_state(const urdf::ModelInterface& model, const std::vector<std::string>& joints,
                   bool free_flyer, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int nj = static_cast<int>(joints.size());
  State s;
  s.q.resize((free_flyer ? 7 : 0) + nj);
  s.v.resize((free_flyer ? 6 : 0) + nj);
  int oq = 0;
  if (free_flyer) {
    s.q.head<3>() << u(rng), u(rng), 1.0 + u(rng);
    Eigen::Vector4d quat(u(rng), u(rng), u(rng), u(rng));
    quat.normalize();
    s.q.segment<4>(3) = quat;
    oq = 7;
  }
  for (int i = 0; i < nj; ++i) {
    const urdf::JointConstSharedPtr j = model.getJoint(joints[i]);
    double lo = -M_PI, hi = M_PI;
    if (j->type != urdf::Joint::CONTINUOUS && j->limits) {
      lo = j->limits->lower;
      hi = j->limits->upper;
    }
    s.q[oq + i] = lo + 0.5 * (u(rng) + 1.0) * (hi - lo);
  }
  for (int i = 0; i < s.v.size(); ++i) s.v[i] = 2.0 * u(rng);
  return s;
}

// ---------------------------------------------------------------------------------------------
// Quantities computed outside DART's dynamics, from DART's forward kinematics only

struct Kin {
  std::vector<Eigen::Isometry3d> X_WL;  // per body node
  std::vector<Vector3d> v_WL;           // velocity of the body origin, world frame
  std::vector<Vector3d> w_WL;           // angular velocity, world frame
};
Kin kinematics(DartOracle& oracle, const VectorXd& q, const VectorXd& v) {
  oracle.set_state(q, v);
  const auto& skel = oracle.skeleton();
  Kin k;
  for (std::size_t b = 0; b < skel->getNumBodyNodes(); ++b) {
    const dart::dynamics::BodyNode* body = skel->getBodyNode(b);
    k.X_WL.push_back(body->getWorldTransform());
    k.v_WL.push_back(body->getLinearVelocity());
    k.w_WL.push_back(body->getAngularVelocity());
  }
  return k;
}

double potential_energy(DartOracle& oracle, const std::map<std::string, LinkInertia>& inertias,
                        const VectorXd& q) {
  const Kin k = kinematics(oracle, q, VectorXd::Zero(oracle.nv()));
  const auto& skel = oracle.skeleton();
  double U = 0.0;
  for (std::size_t b = 0; b < skel->getNumBodyNodes(); ++b) {
    const LinkInertia& li = inertias.at(skel->getBodyNode(b)->getName());
    U += li.mass * kG * (k.X_WL[b] * li.com).z();
  }
  return U;
}

double kinetic_energy(DartOracle& oracle, const std::map<std::string, LinkInertia>& inertias,
                      const VectorXd& q, const VectorXd& v) {
  const Kin k = kinematics(oracle, q, v);
  const auto& skel = oracle.skeleton();
  double T = 0.0;
  for (std::size_t b = 0; b < skel->getNumBodyNodes(); ++b) {
    const LinkInertia& li = inertias.at(skel->getBodyNode(b)->getName());
    const Matrix3d& R = k.X_WL[b].linear();
    const Vector3d v_com = k.v_WL[b] + k.w_WL[b].cross(R * li.com);
    const Vector3d w_L = R.transpose() * k.w_WL[b];
    T += 0.5 * li.mass * v_com.squaredNorm() + 0.5 * w_L.dot(li.inertia * w_L);
  }
  return T;
}

Vector3d total_com(DartOracle& oracle, const std::map<std::string, LinkInertia>& inertias,
                   const VectorXd& q) {
  const Kin k = kinematics(oracle, q, VectorXd::Zero(oracle.nv()));
  const auto& skel = oracle.skeleton();
  Vector3d mc = Vector3d::Zero();
  double m = 0.0;
  for (std::size_t b = 0; b < skel->getNumBodyNodes(); ++b) {
    const LinkInertia& li = inertias.at(skel->getBodyNode(b)->getName());
    mc += li.mass * (k.X_WL[b] * li.com);
    m += li.mass;
  }
  return mc / m;
}

// ---------------------------------------------------------------------------------------------
// Per-robot identities

class DartOracleRobot : public ::testing::TestWithParam<RobotCase> {
 protected:
  void SetUp() override {
    const RobotCase& rc = GetParam();
    model_ = parse_urdf(rc.urdf);
    inertias_ = urdf_inertias(*model_);
    joints_ = joints_of(rc);
    oracle_ = std::make_unique<DartOracle>(rc.urdf, rc.free_flyer, joints_);
    for (int i = 0; i < kStates; ++i) states_.push_back(random_state(*model_, joints_, rc.free_flyer, rng_));
  }
  std::string tag(const std::string& what) const { return GetParam().name + ": " + what; }

  static constexpr int kStates = 10;
  urdf::ModelInterfaceSharedPtr model_;
  std::map<std::string, LinkInertia> inertias_;
  std::vector<std::string> joints_;
  std::unique_ptr<DartOracle> oracle_;
  std::mt19937 rng_{42};
  std::vector<State> states_;
};

TEST_P(DartOracleRobot, DimensionsAndTotalMass) {
  const int nj = static_cast<int>(joints_.size());
  EXPECT_EQ(oracle_->nv(), (GetParam().free_flyer ? 6 : 0) + nj);
  EXPECT_EQ(oracle_->nq(), (GetParam().free_flyer ? 7 : 0) + nj);
  const double m_urdf = urdf_total_mass(*model_);
  record("total mass vs urdfdom (abs, kg)", std::abs(oracle_->total_mass() - m_urdf));
  EXPECT_NEAR(oracle_->total_mass(), m_urdf, 1e-9);
  std::cout << GetParam().name << ": nq = " << oracle_->nq() << ", nv = " << oracle_->nv()
            << ", total mass = " << oracle_->total_mass() << " kg\n";
}

TEST_P(DartOracleRobot, MassMatrixSymmetricPositiveDefinite) {
  for (const State& s : states_) {
    const MatrixXd M = oracle_->compute(s.q, s.v).mass_matrix;
    record(tag("M asymmetry (rel)"), rel_err(M, M.transpose()));
    EXPECT_LT(rel_err(M, M.transpose()), 1e-12);
    const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(0.5 * (M + M.transpose()));
    EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
  }
}

// DART's velocities after set_state are the time derivatives of its placements along our
// integrate(q, v): this fixes the base twist convention (frame, [lin; ang]) and the joint order.
TEST_P(DartOracleRobot, VelocityMapMatchesFiniteDifferencesOfPlacements) {
  const bool ff = GetParam().free_flyer;
  const double h = 1e-6;
  for (const State& s : states_) {
    const Kin k0 = kinematics(*oracle_, s.q, s.v);
    const Kin kp = kinematics(*oracle_, integrate(s.q, s.v, h, ff), VectorXd::Zero(s.v.size()));
    const Kin km = kinematics(*oracle_, integrate(s.q, s.v, -h, ff), VectorXd::Zero(s.v.size()));
    double err = 0.0, scale = 0.0;
    for (std::size_t b = 0; b < k0.X_WL.size(); ++b) {
      const Vector3d v_fd = (kp.X_WL[b].translation() - km.X_WL[b].translation()) / (2 * h);
      const Eigen::AngleAxisd dR(kp.X_WL[b].linear() * km.X_WL[b].linear().transpose());
      const Vector3d w_fd = dR.angle() * dR.axis() / (2 * h);
      err = std::max({err, (v_fd - k0.v_WL[b]).cwiseAbs().maxCoeff(), (w_fd - k0.w_WL[b]).cwiseAbs().maxCoeff()});
      scale = std::max({scale, k0.v_WL[b].cwiseAbs().maxCoeff(), k0.w_WL[b].cwiseAbs().maxCoeff()});
    }
    record(tag("body velocities vs FD of placements (rel)"), err / scale);
    EXPECT_LT(err / scale, 1e-7);
  }
}

TEST_P(DartOracleRobot, KineticEnergyMatchesUrdfInertias) {
  for (const State& s : states_) {
    const MatrixXd M = oracle_->compute(s.q, s.v).mass_matrix;
    const double T_M = 0.5 * s.v.dot(M * s.v);
    const double T_urdf = kinetic_energy(*oracle_, inertias_, s.q, s.v);
    record(tag("0.5 v'Mv vs urdfdom kinetic energy (rel)"), std::abs(T_M - T_urdf) / T_urdf);
    EXPECT_LT(std::abs(T_M - T_urdf) / T_urdf, 1e-12);
  }
  // Entry-wise by polarisation: T(e_i + e_j) - T(e_i) - T(e_j) = M(i, j).
  const State& s = states_.front();
  const MatrixXd M = oracle_->compute(s.q, s.v).mass_matrix;
  const int nv = oracle_->nv();
  MatrixXd M_urdf(nv, nv);
  std::vector<double> Ti(nv);
  for (int i = 0; i < nv; ++i) Ti[i] = kinetic_energy(*oracle_, inertias_, s.q, VectorXd::Unit(nv, i));
  for (int i = 0; i < nv; ++i) {
    for (int j = 0; j < nv; ++j) {
      const VectorXd e = VectorXd::Unit(nv, i) + VectorXd::Unit(nv, j);
      M_urdf(i, j) = i == j ? 2.0 * Ti[i] : kinetic_energy(*oracle_, inertias_, s.q, e) - Ti[i] - Ti[j];
    }
  }
  record(tag("M entries vs urdfdom kinetic energy (rel)"), rel_err(M, M_urdf, 1e-3));
  EXPECT_LT(rel_err(M, M_urdf, 1e-3), 1e-10);
}

TEST_P(DartOracleRobot, GravityIsGradientOfPotentialEnergy) {
  const bool ff = GetParam().free_flyer;
  const int nv = oracle_->nv();
  const double h = 1e-5;
  for (const State& s : states_) {
    const VectorXd g = oracle_->compute(s.q, VectorXd::Zero(nv)).gravity;
    VectorXd g_fd(nv);
    for (int i = 0; i < nv; ++i) {
      const VectorXd e = VectorXd::Unit(nv, i);
      g_fd[i] = (potential_energy(*oracle_, inertias_, integrate(s.q, e, h, ff)) -
                 potential_energy(*oracle_, inertias_, integrate(s.q, e, -h, ff))) / (2 * h);
    }
    record(tag("gravity vs FD of potential (rel)"), rel_err(g, g_fd));
    EXPECT_LT(rel_err(g, g_fd), 1e-7);
  }
}

// bias - gravity = c(q, v) from M alone. With m = M v:
//   joint i (true coordinate):      c_i = (Mdot v)_i - 0.5 v' dM/dq_i v
//   base twist [v_B; w_B] (Euler-Poincare, M does not depend on the base pose):
//                                   c_base = (Mdot v)_base + [w x m_lin; w x m_ang + v_B x m_lin]
// Mdot by central differences of M along integrate(q, v).
TEST_P(DartOracleRobot, BiasMatchesLagrangeEquationsFromMassMatrix) {
  const bool ff = GetParam().free_flyer;
  const int nv = oracle_->nv();
  const int ob = ff ? 6 : 0;
  const double h = 1e-5;
  auto M_at = [&](const VectorXd& q) { return oracle_->compute(q, VectorXd::Zero(nv)).mass_matrix; };
  for (const State& s : states_) {
    const DartDynamics d = oracle_->compute(s.q, s.v);
    const VectorXd c = d.bias - d.gravity;
    const MatrixXd Mdot = (M_at(integrate(s.q, s.v, h, ff)) - M_at(integrate(s.q, s.v, -h, ff))) / (2 * h);
    VectorXd c_ref = Mdot * s.v;
    for (int i = ob; i < nv; ++i) {
      const VectorXd e = VectorXd::Unit(nv, i);
      const MatrixXd dM = (M_at(integrate(s.q, e, h, ff)) - M_at(integrate(s.q, e, -h, ff))) / (2 * h);
      c_ref[i] -= 0.5 * s.v.dot(dM * s.v);
    }
    if (ff) {
      const VectorXd m = d.mass_matrix * s.v;
      const Vector3d vb = s.v.head<3>(), wb = s.v.segment<3>(3);
      c_ref.head<3>() += wb.cross(m.head<3>());
      c_ref.segment<3>(3) += wb.cross(m.segment<3>(3)) + vb.cross(m.head<3>());
      // M is independent of the base pose.
      VectorXd q2 = s.q;
      q2.head<7>() = states_.back().q.head<7>();
      record(tag("M base-pose invariance (rel)"), rel_err(M_at(q2), d.mass_matrix));
      EXPECT_LT(rel_err(M_at(q2), d.mass_matrix), 1e-12);
    }
    record(tag("bias - gravity vs Lagrange from FD of M (rel)"), rel_err(c, c_ref));
    EXPECT_LT(rel_err(c, c_ref), 1e-7);
  }
}

TEST_P(DartOracleRobot, BiasMinusGravityIsQuadraticInVelocity) {
  for (const State& s : states_) {
    const DartDynamics d1 = oracle_->compute(s.q, s.v);
    const DartDynamics d2 = oracle_->compute(s.q, 2.0 * s.v);
    const VectorXd c1 = d1.bias - d1.gravity, c2 = d2.bias - d2.gravity;
    record(tag("c(2v) vs 4 c(v) (rel)"), rel_err(c2, 4.0 * c1));
    EXPECT_LT(rel_err(c2, 4.0 * c1), 1e-12);
    EXPECT_GT(c1.cwiseAbs().maxCoeff(), 1e-3);  // not vacuous
    record(tag("gravity independent of v (rel)"), rel_err(d1.gravity, d2.gravity));
    EXPECT_LT(rel_err(d1.gravity, d2.gravity), 1e-14);
  }
}

// Free flyer: the weight's wrench about the base origin in the base frame; base block of M.
// Instantiated for the free-flyer robots only.
class DartOracleFreeFlyer : public DartOracleRobot {};

TEST_P(DartOracleFreeFlyer, BaseIdentities) {
  const int nv = oracle_->nv();
  const double m = urdf_total_mass(*model_);
  for (const State& s : states_) {
    const DartDynamics d = oracle_->compute(s.q, VectorXd::Zero(nv));
    const Matrix3d R_WB = Eigen::Quaterniond(s.q[6], s.q[3], s.q[4], s.q[5]).normalized().toRotationMatrix();
    const Vector3d p_WB = s.q.head<3>();
    const Vector3d c_W = total_com(*oracle_, inertias_, s.q);
    const Vector3d f_W(0, 0, m * kG);  // force that holds the robot up
    Eigen::Matrix<double, 6, 1> wrench;
    wrench << R_WB.transpose() * f_W, R_WB.transpose() * (c_W - p_WB).cross(f_W);
    record(tag("gravity base wrench (rel)"), rel_err(d.gravity.head<6>(), wrench));
    EXPECT_LT(rel_err(d.gravity.head<6>(), wrench), 1e-12);

    // Pure base translation: T = 0.5 m |v|^2.
    VectorXd v = VectorXd::Zero(nv);
    v.head<3>() = s.v.head<3>();
    const double T = 0.5 * v.dot(d.mass_matrix * v);
    record(tag("translation kinetic energy vs 0.5 m v^2 (rel)"), std::abs(T - 0.5 * m * v.squaredNorm()) / T);
    EXPECT_NEAR(T, 0.5 * m * v.squaredNorm(), 1e-12 * T);

    // M_base = [[m I, -m [c_B]x], [m [c_B]x, ...]], c_B = CoM in the base frame.
    const Vector3d c_B = R_WB.transpose() * (c_W - p_WB);
    MatrixXd top(3, 6);
    top << m * Matrix3d::Identity(), -m * skew(c_B);
    record(tag("M base rows vs m, m [c]x (rel)"), rel_err(d.mass_matrix.topLeftCorner(3, 6), top));
    EXPECT_LT(rel_err(d.mass_matrix.topLeftCorner(3, 6), top), 1e-12);
  }
}

// The caller's joint order is honoured: reversing it permutes every output accordingly.
TEST_P(DartOracleRobot, JointOrderFollowsCaller) {
  const RobotCase& rc = GetParam();
  std::vector<std::string> rev(joints_.rbegin(), joints_.rend());
  DartOracle reversed(rc.urdf, rc.free_flyer, rev);
  const int nj = static_cast<int>(joints_.size());
  const int ob = rc.free_flyer ? 6 : 0, oq = rc.free_flyer ? 7 : 0;
  Eigen::PermutationMatrix<Eigen::Dynamic> P(oracle_->nv());  // v_rev = P v
  for (int i = 0; i < ob; ++i) P.indices()[i] = i;
  for (int i = 0; i < nj; ++i) P.indices()[ob + i] = ob + (nj - 1 - i);
  for (const State& s : states_) {
    VectorXd q_rev = s.q;
    for (int i = 0; i < nj; ++i) q_rev[oq + (nj - 1 - i)] = s.q[oq + i];
    const DartDynamics a = oracle_->compute(s.q, s.v);
    const DartDynamics b = reversed.compute(q_rev, P * s.v);
    EXPECT_LT(rel_err(b.mass_matrix, P * a.mass_matrix * P.transpose()), 1e-14);
    EXPECT_LT(rel_err(b.bias, P * a.bias), 1e-14);
    EXPECT_LT(rel_err(b.gravity, P * a.gravity), 1e-14);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Robots, DartOracleRobot,
    ::testing::Values(RobotCase{"talos", TALOS_URDF_PATH, true, {}},
                      RobotCase{"talos_fixed", TALOS_URDF_PATH, false, {}},
                      RobotCase{"arm7", ARM7_URDF_PATH, false, kArm7Joints},
                      RobotCase{"quadruped", QUADRUPED_URDF_PATH, true, kQuadrupedJoints}),
    [](const ::testing::TestParamInfo<RobotCase>& info) { return info.param.name; });

INSTANTIATE_TEST_SUITE_P(
    FreeFlyers, DartOracleFreeFlyer,
    ::testing::Values(RobotCase{"talos", TALOS_URDF_PATH, true, {}},
                      RobotCase{"quadruped", QUADRUPED_URDF_PATH, true, kQuadrupedJoints}),
    [](const ::testing::TestParamInfo<RobotCase>& info) { return info.param.name; });

TEST(DartOracleTalos, TotalMassIs90272g) {
  const std::vector<std::string> joints = coordinate_joints(*parse_urdf(TALOS_URDF_PATH));
  EXPECT_EQ(joints.size(), 32u);
  DartOracle oracle(TALOS_URDF_PATH, true, joints);
  EXPECT_EQ(oracle.nq(), 39);
  EXPECT_EQ(oracle.nv(), 38);
  EXPECT_NEAR(oracle.total_mass(), 90.272, 5e-4);
}

// ---------------------------------------------------------------------------------------------
// Closed forms on tiny hand-written URDFs

class DartOracleClosedForm : public ::testing::Test {
 protected:
  std::string write(const std::string& name, const std::string& text) {
    const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "dart_oracle_test";
    std::filesystem::create_directories(dir);
    const std::filesystem::path path = dir / name;
    std::ofstream(path) << text;
    return path.string();
  }
};

std::string inertial_xml(double m, const Vector3d& c, const Matrix3d& I) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "<inertial><origin xyz=\"%.17g %.17g %.17g\" rpy=\"0 0 0\"/><mass value=\"%.17g\"/>"
                "<inertia ixx=\"%.17g\" ixy=\"%.17g\" ixz=\"%.17g\" iyy=\"%.17g\" iyz=\"%.17g\" izz=\"%.17g\"/></inertial>",
                c.x(), c.y(), c.z(), m, I(0, 0), I(0, 1), I(0, 2), I(1, 1), I(1, 2), I(2, 2));
  return buf;
}

// Planar double pendulum in the x-z plane, joints about +y (first continuous, second revolute);
// links point along +x at q = 0. The products of inertia do not enter the planar dynamics.
TEST_F(DartOracleClosedForm, DoublePendulum) {
  const double m1 = 1.3, m2 = 0.7, l1 = 0.45, lc1 = 0.2, lc2 = 0.15;
  Matrix3d I1, I2;
  I1 << 0.010, 0.001, -0.002, 0.001, 0.020, 0.0015, -0.002, 0.0015, 0.015;
  I2 << 0.004, -0.0005, 0.0008, -0.0005, 0.006, 0.0004, 0.0008, 0.0004, 0.005;
  const std::string urdf = write("double_pendulum.urdf",
      "<robot name=\"dp\"><link name=\"base\"/>"
      "<joint name=\"j1\" type=\"continuous\"><parent link=\"base\"/><child link=\"l1\"/>"
      "<origin xyz=\"0 0 1\" rpy=\"0 0 0\"/><axis xyz=\"0 1 0\"/></joint>"
      "<link name=\"l1\">" + inertial_xml(m1, Vector3d(lc1, 0, 0), I1) + "</link>"
      "<joint name=\"j2\" type=\"revolute\"><parent link=\"l1\"/><child link=\"l2\"/>"
      "<origin xyz=\"" + std::to_string(l1) + " 0 0\" rpy=\"0 0 0\"/><axis xyz=\"0 1 0\"/>"
      "<limit lower=\"-3\" upper=\"3\" effort=\"10\" velocity=\"10\"/></joint>"
      "<link name=\"l2\">" + inertial_xml(m2, Vector3d(lc2, 0, 0), I2) + "</link></robot>");
  DartOracle oracle(urdf, false, {"j1", "j2"});
  DartOracle reversed(urdf, false, {"j2", "j1"});
  EXPECT_NEAR(oracle.total_mass(), m1 + m2, 1e-15);
  const double Iy1 = I1(1, 1), Iy2 = I2(1, 1);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int k = 0; k < 10; ++k) {
    const double q1 = u(rng), q2 = u(rng), v1 = u(rng), v2 = u(rng);
    Eigen::Matrix2d M;
    M(0, 0) = Iy1 + Iy2 + m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2 * l1 * lc2 * std::cos(q2));
    M(0, 1) = M(1, 0) = Iy2 + m2 * (lc2 * lc2 + l1 * lc2 * std::cos(q2));
    M(1, 1) = Iy2 + m2 * lc2 * lc2;
    // Rotation about +y maps x to (cos q, 0, -sin q): heights -lc1 sin q1, -l1 sin q1 - lc2 sin(q1 + q2).
    Eigen::Vector2d g;
    g[0] = -kG * ((m1 * lc1 + m2 * l1) * std::cos(q1) + m2 * lc2 * std::cos(q1 + q2));
    g[1] = -kG * m2 * lc2 * std::cos(q1 + q2);
    const double hh = -m2 * l1 * lc2 * std::sin(q2);
    Eigen::Vector2d c(hh * (2 * v1 * v2 + v2 * v2), -hh * v1 * v1);
    const DartDynamics d = oracle.compute(Eigen::Vector2d(q1, q2), Eigen::Vector2d(v1, v2));
    record("closed form double pendulum M (rel)", rel_err(d.mass_matrix, M));
    record("closed form double pendulum gravity (rel)", rel_err(d.gravity, g));
    record("closed form double pendulum bias (rel)", rel_err(d.bias, g + c));
    EXPECT_LT(rel_err(d.mass_matrix, M), 1e-13);
    EXPECT_LT(rel_err(d.gravity, g), 1e-13);
    EXPECT_LT(rel_err(d.bias, g + c), 1e-13);
    const DartDynamics r = reversed.compute(Eigen::Vector2d(q2, q1), Eigen::Vector2d(v2, v1));
    EXPECT_NEAR(r.mass_matrix(0, 0), M(1, 1), 1e-14);
    EXPECT_NEAR(r.gravity[0], g[1], 1e-13);
    EXPECT_NEAR(r.bias[1], g[0] + c[0], 1e-13);
  }
}

// One free rigid body: M, gravity and bias (body-frame Newton-Euler) in closed form.
TEST_F(DartOracleClosedForm, FreeRigidBody) {
  const double m = 2.5;
  const Vector3d c(0.1, -0.05, 0.2);
  Matrix3d Ic;
  Ic << 0.05, 0.004, -0.003, 0.004, 0.07, 0.006, -0.003, 0.006, 0.06;
  const std::string urdf = write("free_body.urdf",
      "<robot name=\"fb\"><link name=\"body\">" + inertial_xml(m, c, Ic) + "</link></robot>");
  DartOracle oracle(urdf, true, {});
  EXPECT_EQ(oracle.nq(), 7);
  EXPECT_EQ(oracle.nv(), 6);
  MatrixXd M(6, 6);
  M << m * Matrix3d::Identity(), -m * skew(c), m * skew(c), Ic - m * skew(c) * skew(c);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 10; ++k) {
    VectorXd q(7), v(6);
    Eigen::Quaterniond quat(u(rng), u(rng), u(rng), u(rng));
    quat.normalize();
    q << u(rng), u(rng), u(rng), quat.x(), quat.y(), quat.z(), quat.w();
    for (int i = 0; i < 6; ++i) v[i] = 3.0 * u(rng);
    const Matrix3d R = quat.toRotationMatrix();
    const Vector3d f_B = R.transpose() * Vector3d(0, 0, m * kG);
    VectorXd g(6);
    g << f_B, c.cross(f_B);
    const VectorXd h = M * v;  // spatial momentum about the body origin, body frame [lin; ang]
    const Vector3d vl = v.head<3>(), w = v.tail<3>();
    VectorXd b(6);
    b << w.cross(h.head<3>()), w.cross(h.tail<3>()) + vl.cross(h.head<3>());
    b += g;
    const DartDynamics d = oracle.compute(q, v);
    record("closed form free body M (rel)", rel_err(d.mass_matrix, M));
    record("closed form free body gravity (rel)", rel_err(d.gravity, g));
    record("closed form free body bias (rel)", rel_err(d.bias, b));
    EXPECT_LT(rel_err(d.mass_matrix, M), 1e-13);
    EXPECT_LT(rel_err(d.gravity, g), 1e-13);
    EXPECT_LT(rel_err(d.bias, b), 1e-13);
  }
}

// Revolute about z, then a prismatic slider (point mass) along the tilted unit axis a = (0, 0.6, 0.8):
// T = 0.5 m sdot^2 + 0.5 (I0_zz + m s^2 a_y^2) yawdot^2, U = m g s a_z + const.
TEST_F(DartOracleClosedForm, TiltedPrismaticOnTurntable) {
  const double m0 = 1.0, m = 0.8;
  const Vector3d a(0, 0.6, 0.8);
  Matrix3d I0 = Matrix3d::Identity() * 0.01;
  const Matrix3d I = Matrix3d::Zero();  // slider: point mass (DART warns about the zero inertia)
  I0(0, 1) = I0(1, 0) = 0.001;
  const std::string urdf = write("turntable.urdf",
      "<robot name=\"tt\"><link name=\"base\"/>"
      "<joint name=\"yaw\" type=\"continuous\"><parent link=\"base\"/><child link=\"table\"/>"
      "<origin xyz=\"0 0 0.5\" rpy=\"0 0 0\"/><axis xyz=\"0 0 1\"/></joint>"
      "<link name=\"table\">" + inertial_xml(m0, Vector3d::Zero(), I0) + "</link>"
      "<joint name=\"slide\" type=\"prismatic\"><parent link=\"table\"/><child link=\"slider\"/>"
      "<origin xyz=\"0 0 0\" rpy=\"0 0 0\"/><axis xyz=\"0 0.6 0.8\"/>"
      "<limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"10\"/></joint>"
      "<link name=\"slider\">" + inertial_xml(m, Vector3d::Zero(), I) + "</link></robot>");
  DartOracle oracle(urdf, false, {"slide", "yaw"});  // deliberately not the tree order
  for (double s : {-0.4, 0.0, 0.3, 0.9}) {
    for (double yaw : {0.0, 1.1}) {
      const double r2 = s * s * a.y() * a.y();  // squared distance of the slider from the z axis
      const double sd = 0.7, yd = -1.3;
      Eigen::Matrix2d M;  // order (slide, yaw); sdot a is orthogonal to yawdot z x (s a): no coupling
      M << m, 0, 0, I0(2, 2) + m * r2;
      Eigen::Vector2d g(m * kG * a.z(), 0.0);
      // Centrifugal along the slide: -m yd^2 s a_y^2; Coriolis on yaw: 2 m s a_y^2 sd yd.
      Eigen::Vector2d c(-m * yd * yd * s * a.y() * a.y(), 2 * m * s * a.y() * a.y() * sd * yd);
      const DartDynamics d = oracle.compute(Eigen::Vector2d(s, yaw), Eigen::Vector2d(sd, yd));
      record("closed form tilted prismatic M (rel)", rel_err(d.mass_matrix, M));
      record("closed form tilted prismatic bias (rel)", rel_err(d.bias, g + c));
      EXPECT_LT(rel_err(d.mass_matrix, M), 1e-13);
      EXPECT_LT(rel_err(d.gravity, g), 1e-13);
      EXPECT_LT(rel_err(d.bias, g + c), 1e-13);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Errors

TEST_F(DartOracleClosedForm, ErrorsNameTheFileOrJoint) {
  const std::string missing = "/nonexistent/robot.urdf";
  try {
    DartOracle o(missing, false, {});
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  const std::string bad = write("malformed.urdf", "<robot name=\"x\"><link name=\"a\"></robot>");
  try {
    DartOracle o(bad, false, {});
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
  }
  try {
    DartOracle o(ARM7_URDF_PATH, false, {"shoulder_pan_joint", "no_such_joint", "elbow_joint", "upper_arm_roll_joint",
                                         "forearm_slide_joint", "wrist_pitch_joint", "wrist_roll_joint"});
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_joint"), std::string::npos) << e.what();
  }
  EXPECT_THROW(DartOracle(ARM7_URDF_PATH, false, {"shoulder_pan_joint"}), std::runtime_error);
  DartOracle arm(ARM7_URDF_PATH, false, kArm7Joints);
  EXPECT_THROW(arm.compute(VectorXd::Zero(6), VectorXd::Zero(7)), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Our test robots are well formed for urdfdom and have the features the generator must handle.

void expect_physical_inertias(const urdf::ModelInterface& model) {
  for (const auto& [name, link] : model.links_) {
    ASSERT_TRUE(link->inertial) << name << " has no <inertial>";
    const urdf::Inertial& in = *link->inertial;
    EXPECT_GT(in.mass, 0.0) << name;
    Matrix3d I;
    I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    const Vector3d e = Eigen::SelfAdjointEigenSolver<Matrix3d>(I).eigenvalues();  // ascending
    EXPECT_GT(e[0], 0.0) << name;
    EXPECT_GE(e[0] + e[1], e[2]) << name << ": triangle inequality";
    EXPECT_NE(in.ixy, 0.0) << name;
    EXPECT_NE(in.ixz, 0.0) << name;
    EXPECT_NE(in.iyz, 0.0) << name;
  }
}

void expect_limits(const urdf::ModelInterface& model) {
  for (const auto& [name, joint] : model.joints_) {
    if (joint->type == urdf::Joint::REVOLUTE || joint->type == urdf::Joint::PRISMATIC) {
      ASSERT_TRUE(joint->limits) << name;
      EXPECT_LT(joint->limits->lower, joint->limits->upper) << name;
      EXPECT_GT(joint->limits->effort, 0.0) << name;
      EXPECT_GT(joint->limits->velocity, 0.0) << name;
    }
  }
}

int count_type(const urdf::ModelInterface& model, int type) {
  int n = 0;
  for (const auto& [name, joint] : model.joints_) n += joint->type == type;
  return n;
}

TEST(TestRobots, Arm7IsWellFormed) {
  const auto model = parse_urdf(ARM7_URDF_PATH);
  EXPECT_EQ(model->getRoot()->name, "base_link");
  ASSERT_TRUE(model->getLink("tool_link"));
  EXPECT_EQ(model->getLink("tool_link")->parent_joint->type, urdf::Joint::FIXED);
  EXPECT_EQ(coordinate_joints(*model).size(), 7u);
  EXPECT_GE(count_type(*model, urdf::Joint::PRISMATIC), 1);
  EXPECT_GE(count_type(*model, urdf::Joint::CONTINUOUS), 1);
  int tilted = 0;
  for (const auto& [name, joint] : model->joints_) {
    const urdf::Vector3& ax = joint->axis;
    if (joint->type != urdf::Joint::FIXED) {
      EXPECT_NEAR(ax.x * ax.x + ax.y * ax.y + ax.z * ax.z, 1.0, 1e-6) << name << " axis not unit";
      tilted += (std::abs(ax.x) != 1.0 && std::abs(ax.y) != 1.0 && std::abs(ax.z) != 1.0);
    }
  }
  EXPECT_GE(tilted, 1);
  expect_physical_inertias(*model);
  expect_limits(*model);
}

TEST(TestRobots, QuadrupedIsWellFormed) {
  const auto model = parse_urdf(QUADRUPED_URDF_PATH);
  EXPECT_EQ(model->getRoot()->name, "base_link");
  for (const char* foot : {"lf_foot", "rf_foot", "lh_foot", "rh_foot"}) {
    ASSERT_TRUE(model->getLink(foot)) << foot;
    EXPECT_EQ(model->getLink(foot)->parent_joint->type, urdf::Joint::FIXED) << foot;
  }
  ASSERT_TRUE(model->getLink("imu_link"));
  EXPECT_EQ(model->getLink("imu_link")->parent_joint->type, urdf::Joint::FIXED);
  EXPECT_GT(model->getLink("imu_link")->inertial->mass, 0.0);
  EXPECT_NEAR(model->getLink("base_link")->inertial->mass, 10.0, 1e-12);
  EXPECT_EQ(coordinate_joints(*model).size(), 13u);
  EXPECT_EQ(model->getJoint("rh_knee_joint")->type, urdf::Joint::CONTINUOUS);
  EXPECT_EQ(model->getJoint("lf_foot_slider_joint")->type, urdf::Joint::PRISMATIC);
  expect_physical_inertias(*model);
  expect_limits(*model);
}

}  // namespace
