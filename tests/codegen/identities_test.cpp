// Independent identities of rigid-body dynamics that the generated kernels must satisfy.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "codegen/lie_group.hpp"
#include "robot_fixture.hpp"

namespace {

using test::call;
using test::MatrixXd;
using test::VectorXd;
constexpr int nv = robot::nv;
constexpr int kStates = 50;

VectorXd rnea(const VectorXd& q, const VectorXd& v, const VectorXd& a) {
  VectorXd tau(nv);
  call("rnea", {q.data(), v.data(), a.data()}, {tau.data()});
  return tau;
}

MatrixXd mass_matrix(const VectorXd& q) {
  MatrixXd M(nv, nv);
  call("crba", {q.data()}, {M.data()});
  return M;
}

TEST(Identities, InverseOfForwardDynamicsIsTheTorque) {
  test::States s(21);
  for (int t = 0; t < kStates; ++t) {
    const VectorXd q = s.q(), v = s.v(), tau = s.tau();
    VectorXd a(nv);
    call("forward_dynamics", {q.data(), v.data(), tau.data()}, {a.data()});
    EXPECT_LE(test::relative_error(rnea(q, v, a), tau, 1.0), 1e-10);
  }
}

TEST(Identities, MassMatrixIsSymmetricPositiveDefiniteAndMatchesRnea) {
  test::States s(22);
  const VectorXd zero = VectorXd::Zero(nv);
  for (int t = 0; t < kStates; ++t) {
    const VectorXd q = s.q();
    const MatrixXd M = mass_matrix(q);
    // Symmetric to rounding (the compiler may fuse multiply-adds differently in the two triangles).
    EXPECT_LE((M - M.transpose()).lpNorm<Eigen::Infinity>(), 1e-14 * M.lpNorm<Eigen::Infinity>());
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<MatrixXd>(M).eigenvalues().minCoeff(), 0.0);
    const VectorXd g = rnea(q, zero, zero);
    VectorXd g_kernel(nv);
    call("gravity", {q.data()}, {g_kernel.data()});
    EXPECT_LE(test::relative_error(g_kernel, g, 1.0), 1e-12);
    for (int k = 0; k < nv; ++k)  // column k = RNEA(q, 0, e_k) - g(q)
      EXPECT_LE(test::relative_error(M.col(k), rnea(q, zero, VectorXd::Unit(nv, k)) - g, 1.0), 1e-10) << "column " << k;
    // The tree-sparse factors solve M x = b.
    VectorXd H(nv * nv), x(nv);
    const VectorXd b = s.vector(nv);
    call("mass_factor", {q.data()}, {H.data()});
    call("mass_solve", {H.data(), b.data()}, {x.data()});
    EXPECT_LE(test::relative_error(M * x, b, 1.0), 1e-9);
  }
}

TEST(Identities, BiasIsRneaAtZeroAcceleration) {
  test::States s(23);
  for (int t = 0; t < kStates; ++t) {
    const VectorXd q = s.q(), v = s.v();
    VectorXd b(nv);
    call("bias", {q.data(), v.data()}, {b.data()});
    EXPECT_LE(test::relative_error(b, rnea(q, v, VectorXd::Zero(nv)), 1.0), 1e-12);
  }
}

TEST(Identities, CentroidalMomentumMatchesCenterOfMass) {
  test::States s(24);
  for (int t = 0; t < kStates; ++t) {
    const VectorXd q = s.q();
    VectorXd Ag(6 * nv), com(3), Jcom(3 * nv);
    call("centroidal_momentum_matrix", {q.data()}, {Ag.data()});
    call("center_of_mass", {q.data()}, {com.data(), Jcom.data()});
    const MatrixXd A = test::matrix(Ag, 6, nv);
    // Linear momentum = total mass x CoM velocity.
    EXPECT_LE((A.topRows(3) - robot::total_mass * test::matrix(Jcom, 3, nv)).lpNorm<Eigen::Infinity>(), 1e-10);
    // Kinetic energy bounds the momentum: for any v, h_G = A_g v and 1/2 v^T M v >= |h_lin|^2 / (2 m).
    const VectorXd v = s.v();
    const double energy = 0.5 * v.dot(mass_matrix(q) * v);
    EXPECT_GE(energy + 1e-9, (A.topRows(3) * v).squaredNorm() / (2 * robot::total_mass));
    if (robot::free_flyer) {
      // The base rows of M are the whole robot's momentum at the base origin, base axes;
      // moved to the CoM in world axes they are A_g.
      const codegen::lie::Pose X = codegen::lie::base_pose(q.data());
      const MatrixXd Mb = mass_matrix(q).topRows(6);
      MatrixXd moved(6, nv);
      moved.topRows(3) = X.R * Mb.topRows(3);
      const Eigen::Vector3d r = X.p - com;  // base origin relative to the CoM
      for (int k = 0; k < nv; ++k)
        moved.col(k).tail<3>() = X.R * Mb.col(k).tail<3>() + r.cross(Eigen::Vector3d(moved.col(k).head<3>()));
      EXPECT_LE((moved - A).lpNorm<Eigen::Infinity>(), 1e-10);
    }
  }
}

// Local frame acceleration of contact frames from forward_kinematics (classical linear).
template <class Set>
void check_contact_identities(test::States& s) {
  constexpr int nc = Set::nc;
  const VectorXd gains = (VectorXd(2) << 30.0, 8.0).finished();
  for (int t = 0; t < 20; ++t) {
    const VectorXd q = s.q(), v = s.v(), tau = s.tau();
    VectorXd X(12 * robot::n_frames);
    call("frame_placements", {q.data()}, {X.data()});
    // References: the current placements shifted a little, so the Baumgarte terms are active.
    VectorXd ref(Set::n_ref);
    int r = 0;
    for (const auto& c : Set::contacts) {
      ref.segment(r, 3) = X.segment(12 * c.frame, 3) + s.vector(3, 0.01);
      if (c.dim == 6) ref.segment(r + 3, 9) = X.segment(12 * c.frame + 3, 9);
      r += c.dim == 6 ? 12 : 3;
    }
    VectorXd a(nv), lambda(nc), J(nc * nv);
    call(std::string("contact_dynamics_") + Set::name, {q.data(), v.data(), tau.data(), gains.data(), ref.data()},
         {a.data(), lambda.data()});
    call(std::string("contact_jacobian_") + Set::name, {q.data()}, {J.data()});
    const MatrixXd Jc = test::matrix(J, nc, nv);
    // RNEA(q, v, a) = tau + J^T lambda
    EXPECT_LE(test::relative_error(rnea(q, v, a), tau + Jc.transpose() * lambda, 1.0), 1e-9) << Set::name;
    // Constraint: frame acceleration = -kd velocity - kp error (6D: spatial; 3D: classical linear).
    VectorXd P(12 * robot::n_frames), V(6 * robot::n_frames), A(6 * robot::n_frames);
    call("forward_kinematics", {q.data(), v.data(), a.data()}, {P.data(), V.data(), A.data()});
    int row = 0;
    r = 0;
    for (const auto& c : Set::contacts) {
      const Eigen::Vector3d p = P.segment<3>(12 * c.frame), vlin = V.segment<3>(6 * c.frame),
                            w = V.segment<3>(6 * c.frame + 3);
      const Eigen::Map<const Eigen::Matrix3d> R(P.data() + 12 * c.frame + 3);
      const Eigen::Vector3d e_lin = R.transpose() * (p - ref.segment<3>(r));
      Eigen::Vector3d acc_lin = A.segment<3>(6 * c.frame);  // classical
      if (c.dim == 6) acc_lin -= w.cross(vlin);  // spatial linear for a surface contact
      EXPECT_LE((acc_lin + gains[1] * vlin + gains[0] * e_lin).norm(), 1e-8) << Set::name << " contact " << c.name;
      if (c.dim == 6) {
        const Eigen::Map<const Eigen::Matrix3d> Rref(ref.data() + r + 3);
        const Eigen::Matrix3d E = Rref.transpose() * R;
        const Eigen::Vector3d e_ang(0.5 * (E(2, 1) - E(1, 2)), 0.5 * (E(0, 2) - E(2, 0)), 0.5 * (E(1, 0) - E(0, 1)));
        EXPECT_LE((A.segment<3>(6 * c.frame + 3) + gains[1] * w + gains[0] * e_ang).norm(), 1e-8) << Set::name;
      }
      row += c.dim;
      r += c.dim == 6 ? 12 : 3;
    }
    // Impulse: the contact velocity after impact is -e times the one before.
    const VectorXd e = VectorXd::Constant(1, 0.2);
    VectorXd vp(nv), impulse(nc);
    call(std::string("impulse_dynamics_") + Set::name, {q.data(), v.data(), e.data()}, {vp.data(), impulse.data()});
    EXPECT_LE((Jc * vp + e[0] * Jc * v).lpNorm<Eigen::Infinity>(), 1e-9 * std::max(1.0, (Jc * v).norm()));
    EXPECT_LE(test::relative_error(mass_matrix(q) * (vp - v), Jc.transpose() * impulse, 1.0), 1e-9);
  }
}

TEST(Identities, ContactAndImpulseDynamicsOfEverySet) {
  test::States s(25);
  std::apply([&](auto... set) { (check_contact_identities<decltype(set)>(s), ...); }, robot::contact_set::all{});
}

}  // namespace
