// DART 6.12 as an independent rigid-body dynamics oracle for the tests (never linked into the
// runtime). Loads a URDF with DART's own parser and reports the joint-space mass matrix, gravity
// and bias forces in OUR (Pinocchio's) conventions:
//   free-flyer  q = [p_WB (3), quat_WB (x, y, z, w) (4), joints (nj)]                 nq = 7 + nj
//               v = [v_B linear, base frame (3), w_B angular, base frame (3), joints] nv = 6 + nj
//   fixed base  q = joints, v = joint velocities                                       nq = nv = nj
// Joint coordinates follow the caller's joint_names order. Gravity is (0, 0, -9.81) in the world.
// tau = M(q) a + bias(q, v); gravity(q) = bias(q, 0). URDF damping and friction are ignored.
//
// ABI note (why this header holds no DART type and allocates outputs inline): Debian's DART is
// built for baseline x86-64, where Eigen aligns heap arrays to 16 bytes with plain malloc. Code
// built with AVX (-march=x86-64-v3, our default) allocates Eigen heap arrays with Eigen's
// hand-made 32-byte allocator, so an Eigen object allocated on one side and freed on the other
// crashes, and DART's classes change layout. Hence: the oracle is a shared library built without
// AVX whose symbols are hidden except this class; compute() and set_state() are inline, so the
// outputs are allocated in the caller's Eigen configuration and only raw doubles cross over.
// Include DART headers (e.g. to use skeleton()) only from code built without AVX, as
// dart_oracle_test is.
#pragma once

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace dart::dynamics {
class Skeleton;
}

namespace talos::oracles {

struct DartDynamics {
  Eigen::MatrixXd mass_matrix;  // (nv x nv) M(q)
  Eigen::VectorXd gravity;      // (nv) generalized gravity force g(q) = RNEA(q, 0, 0)
  Eigen::VectorXd bias;         // (nv) Coriolis + centrifugal + gravity = RNEA(q, v, 0)
};

class __attribute__((visibility("default"))) DartOracle {
 public:
  // \param[in] urdf_path    URDF file; <visual>/<collision> are stripped before DART parses it
  //                         (DART 6.12 asserts on the mirrored meshes of TALOS).
  // \param[in] free_flyer   true: the root link gets a free joint; false: it is welded to the world.
  // \param[in] joint_names  every revolute/continuous/prismatic joint of the URDF exactly once,
  //                         in the order of our coordinates.
  // Throws std::runtime_error naming the file (unreadable, malformed, DART refuses it) or the
  // joint (unknown, duplicate, not 1-DoF, missing from joint_names).
  DartOracle(const std::string& urdf_path, bool free_flyer, const std::vector<std::string>& joint_names);
  ~DartOracle();
  DartOracle(DartOracle&&) noexcept;
  DartOracle& operator=(DartOracle&&) noexcept;

  // \param[in] q  configuration (dim nq); the quaternion is normalised here
  // \param[in] v  velocity (dim nv)
  // Throws std::invalid_argument on a size mismatch.
  DartDynamics compute(const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
    DartDynamics out;
    out.mass_matrix.resize(nv_, nv_);
    out.gravity.resize(nv_);
    out.bias.resize(nv_);
    compute_raw(q.data(), q.size(), v.data(), v.size(), out.mass_matrix.data(), out.gravity.data(),
                out.bias.data());
    return out;
  }

  double total_mass() const;
  int nq() const { return nq_; }
  int nv() const { return nv_; }
  bool free_flyer() const { return free_flyer_; }

  // Test helpers: put (q, v), in our conventions, into the DART skeleton, and expose the skeleton
  // to query frames, CoM, body velocities (see the ABI note above).
  void set_state(const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
    set_state_raw(q.data(), q.size(), v.data(), v.size());
  }
  const std::shared_ptr<dart::dynamics::Skeleton>& skeleton() const;
  // DART DoF index of each of our velocity coordinates (dim nv).
  const std::vector<int>& dart_dof_of_v() const { return dof_of_v_; }

  // Raw-array forms of set_state / compute. M is column-major (nv x nv); g, b have dim nv.
  void set_state_raw(const double* q, Eigen::Index nq, const double* v, Eigen::Index nv);
  void compute_raw(const double* q, Eigen::Index nq, const double* v, Eigen::Index nv, double* M,
                   double* g, double* b);

 private:
  struct Impl;  // DART skeleton and scratch, built in the oracle's own Eigen configuration
  std::unique_ptr<Impl> impl_;
  std::string urdf_path_;
  bool free_flyer_ = false;
  int nq_ = 0;
  int nv_ = 0;
  std::vector<int> dof_of_v_;  // (nv) DART DoF index of our v(i)
};

}  // namespace talos::oracles
