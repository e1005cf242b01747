// DART 6.12 oracle: convention mapping between DART's generalized coordinates and ours.
//
// DART 6.12 facts this file relies on (checked at construction where possible):
// - The root FreeJoint has 6 positions [rotation vector (log of R_WB); p_WB] and 6 velocities that
//   are the body-frame spatial velocity [w_B; v_B] of the root link (its relative Jacobian is the
//   identity when the joint's parent/child offsets are identity, which DartLoader uses). Ours is
//   [v_B; w_B], so the velocity map is a constant permutation and M, g, bias permute the same way.
// - Generalized forces: DART's getMassMatrix(), getGravityForces() and
//   getCoriolisAndGravityForces() satisfy M ddq + C + g = tau, the same sign as ours.
// - Fixed joints stay as WeldJoint bodies without DoFs; continuous joints become RevoluteJoint.
#include "dart_oracle.hpp"

#include <dart/dynamics/BodyNode.hpp>
#include <dart/dynamics/DegreeOfFreedom.hpp>
#include <dart/dynamics/FreeJoint.hpp>
#include <dart/dynamics/Joint.hpp>
#include <dart/dynamics/Skeleton.hpp>
#include <dart/dynamics/WeldJoint.hpp>
#include <dart/utils/urdf/DartLoader.hpp>
#include <tinyxml2.h>

#include <set>
#include <stdexcept>

namespace talos::oracles {

struct DartOracle::Impl {
  std::shared_ptr<dart::dynamics::Skeleton> skeleton;
  std::vector<int> root_dofs;  // (6) DART indices of the FreeJoint's [rot; pos] positions
  Eigen::VectorXd q_dart;      // (nv) DART positions scratch
  Eigen::VectorXd v_dart;      // (nv) DART velocities scratch
};

namespace {

// Returns the URDF text with every <visual> and <collision> element removed (DART 6.12 aborts
// on the negative mesh scales of TALOS; dynamics never needs geometry).
std::string load_urdf_without_geometry(const std::string& urdf_path) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(urdf_path.c_str()) != tinyxml2::XML_SUCCESS) {
    throw std::runtime_error("DartOracle: cannot load URDF '" + urdf_path + "': " + doc.ErrorStr());
  }
  tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) {
    throw std::runtime_error("DartOracle: URDF '" + urdf_path + "' has no <robot> element");
  }
  for (tinyxml2::XMLElement* link = robot->FirstChildElement("link"); link != nullptr;
       link = link->NextSiblingElement("link")) {
    for (const char* tag : {"visual", "collision"}) {
      while (tinyxml2::XMLElement* e = link->FirstChildElement(tag)) link->DeleteChild(e);
    }
  }
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return std::string(printer.CStr());
}

}  // namespace

DartOracle::DartOracle(const std::string& urdf_path, bool free_flyer,
                       const std::vector<std::string>& joint_names)
    : impl_(std::make_unique<Impl>()), urdf_path_(urdf_path), free_flyer_(free_flyer) {
  std::shared_ptr<dart::dynamics::Skeleton>& skeleton = impl_->skeleton;
  const std::string urdf_text = load_urdf_without_geometry(urdf_path);

  // A link without <inertial> has zero mass (urdfdom / Pinocchio), not DART's default 1 kg.
  dart::utils::DartLoader::Options options(
      nullptr,
      free_flyer ? dart::utils::DartLoader::RootJointType::FLOATING
                 : dart::utils::DartLoader::RootJointType::FIXED,
      dart::dynamics::Inertia(0.0, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Zero()));
  dart::utils::DartLoader loader(options);
  skeleton = loader.parseSkeletonString(urdf_text, dart::common::Uri::createFromPath(urdf_path));
  if (!skeleton) {
    throw std::runtime_error("DartOracle: DART could not parse URDF '" + urdf_path + "'");
  }
  if (skeleton->getNumTrees() != 1) {
    throw std::runtime_error("DartOracle: URDF '" + urdf_path + "' does not form a single tree");
  }
  skeleton->setGravity(Eigen::Vector3d(0.0, 0.0, -9.81));

  const int nj = static_cast<int>(joint_names.size());
  nv_ = (free_flyer ? 6 : 0) + nj;
  nq_ = (free_flyer ? 7 : 0) + nj;
  if (static_cast<int>(skeleton->getNumDofs()) != nv_) {
    throw std::runtime_error("DartOracle: URDF '" + urdf_path + "' has " +
                             std::to_string(skeleton->getNumDofs()) + " DoFs in DART, but " +
                             std::to_string(nv_) + " expected from " + std::to_string(nj) +
                             " joint names" + (free_flyer ? " + free flyer" : ""));
  }

  dof_of_v_.assign(nv_, -1);
  dart::dynamics::Joint* root = skeleton->getRootJoint();
  if (free_flyer) {
    if (root->getType() != dart::dynamics::FreeJoint::getStaticType()) {
      throw std::runtime_error("DartOracle: root joint of '" + urdf_path + "' is " + root->getType() +
                               ", expected FreeJoint");
    }
    auto* free_joint = static_cast<dart::dynamics::FreeJoint*>(root);
    if (!free_joint->getTransformFromParentBodyNode().matrix().isIdentity(0.0) ||
        !free_joint->getTransformFromChildBodyNode().matrix().isIdentity(0.0)) {
      throw std::runtime_error("DartOracle: FreeJoint of '" + urdf_path +
                               "' has non-identity offsets; the velocity map would not be constant");
    }
    // Ours [v_B; w_B] <- DART [w_B; v_B].
    for (int k = 0; k < 3; ++k) {
      dof_of_v_[k] = static_cast<int>(free_joint->getDof(3 + k)->getIndexInSkeleton());
      dof_of_v_[3 + k] = static_cast<int>(free_joint->getDof(k)->getIndexInSkeleton());
    }
    for (int k = 0; k < 6; ++k) {
      impl_->root_dofs.push_back(static_cast<int>(free_joint->getDof(k)->getIndexInSkeleton()));
    }
    // DART 6.12: the FreeJoint's velocities ARE the body twist [w_B; v_B] (relative Jacobian = I).
    // Later DART versions changed FreeJoint to world-frame velocities; refuse to run on those.
    Eigen::Vector6d probe;
    probe << 0.3, -0.7, 1.1, 0.2, 0.5, -0.4;
    free_joint->setPositions(probe);
    const bool body_twist = free_joint->getRelativeJacobian().isIdentity(1e-12);
    free_joint->setPositions(Eigen::Vector6d::Zero());
    if (!body_twist) {
      throw std::runtime_error("DartOracle: this DART's FreeJoint velocities are not the body twist "
                               "(relative Jacobian != identity); the mapping assumes DART 6.12");
    }
  } else if (root->getNumDofs() != 0) {
    throw std::runtime_error("DartOracle: root joint of '" + urdf_path + "' is " + root->getType() +
                             ", expected a weld to the world");
  }

  std::set<std::string> seen;
  const int offset = free_flyer ? 6 : 0;
  for (int i = 0; i < nj; ++i) {
    const std::string& name = joint_names[i];
    if (!seen.insert(name).second) {
      throw std::runtime_error("DartOracle: joint '" + name + "' listed twice for '" + urdf_path + "'");
    }
    dart::dynamics::Joint* joint = skeleton->getJoint(name);
    if (joint == nullptr) {
      throw std::runtime_error("DartOracle: joint '" + name + "' not found in '" + urdf_path + "'");
    }
    if (joint->getNumDofs() != 1) {
      throw std::runtime_error("DartOracle: joint '" + name + "' of '" + urdf_path + "' has " +
                               std::to_string(joint->getNumDofs()) + " DoFs, expected 1");
    }
    dof_of_v_[offset + i] = static_cast<int>(joint->getDof(0)->getIndexInSkeleton());
  }
  // DoF count matched and names are unique 1-DoF joints, so dof_of_v_ is a permutation.

  impl_->q_dart.setZero(nv_);
  impl_->v_dart.setZero(nv_);
}

DartOracle::~DartOracle() = default;
DartOracle::DartOracle(DartOracle&&) noexcept = default;
DartOracle& DartOracle::operator=(DartOracle&&) noexcept = default;

const std::shared_ptr<dart::dynamics::Skeleton>& DartOracle::skeleton() const { return impl_->skeleton; }

void DartOracle::set_state_raw(const double* q_in, Eigen::Index nq, const double* v_in, Eigen::Index nv) {
  if (nq != nq_ || nv != nv_) {
    throw std::invalid_argument("DartOracle(" + urdf_path_ + "): q has size " + std::to_string(nq) +
                                " (expected " + std::to_string(nq_) + "), v has size " +
                                std::to_string(nv) + " (expected " + std::to_string(nv_) + ")");
  }
  const Eigen::Map<const Eigen::VectorXd> q(q_in, nq);  // caller's memory, read only
  const Eigen::Map<const Eigen::VectorXd> v(v_in, nv);
  Eigen::VectorXd& q_dart = impl_->q_dart;
  Eigen::VectorXd& v_dart = impl_->v_dart;
  int offset_q = 0;
  int offset_v = 0;
  if (free_flyer_) {
    // Base pose: DART positions [log(R_WB); p_WB] (the joint offsets are identity, checked above).
    const Eigen::Quaterniond quat_WB(q[6], q[3], q[4], q[5]);  // Eigen takes (w, x, y, z)
    Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
    X_WB.linear() = quat_WB.normalized().toRotationMatrix();
    X_WB.translation() = q.head<3>();
    const Eigen::Vector6d base = dart::dynamics::FreeJoint::convertToPositions(X_WB);
    for (int k = 0; k < 6; ++k) q_dart[impl_->root_dofs[k]] = base[k];
    offset_q = 7;
    offset_v = 6;
  }
  for (int i = offset_v; i < nv_; ++i) q_dart[dof_of_v_[i]] = q[offset_q + (i - offset_v)];
  for (int i = 0; i < nv_; ++i) v_dart[dof_of_v_[i]] = v[i];
  impl_->skeleton->setPositions(q_dart);
  impl_->skeleton->setVelocities(v_dart);
}

void DartOracle::compute_raw(const double* q, Eigen::Index nq, const double* v, Eigen::Index nv,
                             double* M_out, double* g_out, double* b_out) {
  set_state_raw(q, nq, v, nv);
  const auto& skeleton = impl_->skeleton;
  const Eigen::MatrixXd& M_dart = skeleton->getMassMatrix();                // (nv x nv)
  const Eigen::VectorXd& g_dart = skeleton->getGravityForces();             // (nv)
  const Eigen::VectorXd& b_dart = skeleton->getCoriolisAndGravityForces();  // (nv)
  Eigen::Map<Eigen::MatrixXd> M(M_out, nv_, nv_);  // caller's memory, written in place
  Eigen::Map<Eigen::VectorXd> g(g_out, nv_);
  Eigen::Map<Eigen::VectorXd> b(b_out, nv_);
  for (int i = 0; i < nv_; ++i) {
    g[i] = g_dart[dof_of_v_[i]];
    b[i] = b_dart[dof_of_v_[i]];
    for (int j = 0; j < nv_; ++j) M(i, j) = M_dart(dof_of_v_[i], dof_of_v_[j]);
  }
}

double DartOracle::total_mass() const { return impl_->skeleton->getMass(); }

}  // namespace talos::oracles
