// Every analytic derivative kernel against central finite differences on the manifold.
#include <gtest/gtest.h>

#include "codegen/lie_group.hpp"
#include "finite_differences.hpp"

namespace {

using test::call;
using test::finite_difference;
using test::MatrixXd;
using test::VectorXd;
constexpr int nq = robot::nq, nv = robot::nv;
constexpr int kStates = 5;

VectorXd gains() { return (VectorXd(2) << 40.0, 12.0).finished(); }

TEST(Derivatives, RneaAgainstFiniteDifferences) {
  test::States s(11);
  double worst = 0;
  for (int t = 0; t < kStates; ++t) {
    const VectorXd q = s.q(), v = s.v(), a = s.vector(nv, 3.0);
    VectorXd dq(nv * nv), dv(nv * nv);
    call("rnea_derivatives", {q.data(), v.data(), a.data()}, {dq.data(), dv.data()});
    auto rnea = [&](const VectorXd& qq, const VectorXd& vv) {
      VectorXd tau(nv);
      call("rnea", {qq.data(), vv.data(), a.data()}, {tau.data()});
      return tau;
    };
    test::expect_derivative("dtau/dq", test::matrix(dq, nv, nv),
                            finite_difference([&](const VectorXd& x) { return rnea(x, v); }, q, true), &worst);
    test::expect_derivative("dtau/dv", test::matrix(dv, nv, nv),
                            finite_difference([&](const VectorXd& x) { return rnea(q, x); }, v, false), &worst);
  }
  RecordProperty("worst_relative_error", std::to_string(worst));
  std::printf("rnea_derivatives: worst relative error %.2e\n", worst);
}

TEST(Derivatives, ForwardDynamicsAgainstFiniteDifferences) {
  test::States s(12);
  double worst = 0;
  for (int t = 0; t < kStates; ++t) {
    const VectorXd q = s.q(), v = s.v(), tau = s.tau();
    VectorXd a(nv), dq(nv * nv), dv(nv * nv), dtau(nv * nv);
    call("forward_dynamics_derivatives", {q.data(), v.data(), tau.data()}, {a.data(), dq.data(), dv.data(), dtau.data()});
    auto fd = [&](const VectorXd& qq, const VectorXd& vv, const VectorXd& tt) {
      VectorXd acc(nv);
      call("forward_dynamics", {qq.data(), vv.data(), tt.data()}, {acc.data()});
      return acc;
    };
    EXPECT_LE(test::relative_error(a, fd(q, v, tau), 1.0), 1e-12);
    test::expect_derivative("da/dq", test::matrix(dq, nv, nv),
                            finite_difference([&](const VectorXd& x) { return fd(x, v, tau); }, q, true), &worst);
    test::expect_derivative("da/dv", test::matrix(dv, nv, nv),
                            finite_difference([&](const VectorXd& x) { return fd(q, x, tau); }, v, false), &worst);
    test::expect_derivative("da/dtau", test::matrix(dtau, nv, nv),
                            finite_difference([&](const VectorXd& x) { return fd(q, v, x); }, tau, false), &worst);
  }
  std::printf("forward_dynamics_derivatives: worst relative error %.2e\n", worst);
}

template <class Set>
void check_contact_set(const std::string& name, test::States& s) {
  constexpr int nc = Set::nc;
  double worst = 0;
  for (int t = 0; t < kStates; ++t) {
    const VectorXd q = s.q(), v = s.v(), tau = s.tau(), g = gains(), ref = s.vector(Set::n_ref, 0.5);
    VectorXd a(nv), l(nc), daq(nv * nv), dav(nv * nv), dat(nv * nv), dlq(nc * nv), dlv(nc * nv), dlt(nc * nv);
    call("contact_dynamics_derivatives_" + name, {q.data(), v.data(), tau.data(), g.data(), ref.data()},
         {a.data(), l.data(), daq.data(), dav.data(), dat.data(), dlq.data(), dlv.data(), dlt.data()});
    auto dyn = [&](const VectorXd& qq, const VectorXd& vv, const VectorXd& tt) {
      VectorXd out(nv + nc);
      call("contact_dynamics_" + name, {qq.data(), vv.data(), tt.data(), g.data(), ref.data()},
           {out.data(), out.data() + nv});
      return out;
    };
    auto stacked = [&](const VectorXd& da, const VectorXd& dl) {
      MatrixXd m(nv + nc, nv);
      m << test::matrix(da, nv, nv), test::matrix(dl, nc, nv);
      return m;
    };
    const VectorXd direct = dyn(q, v, tau);
    EXPECT_LE(test::relative_error((VectorXd(nv + nc) << a, l).finished(), direct, 1.0), 1e-12);
    test::expect_derivative(name + " d(a,lambda)/dq", stacked(daq, dlq),
                            finite_difference([&](const VectorXd& x) { return dyn(x, v, tau); }, q, true), &worst);
    test::expect_derivative(name + " d(a,lambda)/dv", stacked(dav, dlv),
                            finite_difference([&](const VectorXd& x) { return dyn(q, x, tau); }, v, false), &worst);
    test::expect_derivative(name + " d(a,lambda)/dtau", stacked(dat, dlt),
                            finite_difference([&](const VectorXd& x) { return dyn(q, v, x); }, tau, false), &worst);

    const VectorXd e = VectorXd::Constant(1, 0.3);
    VectorXd vp(nv), imp(nc), dvq(nv * nv), dvv(nv * nv), diq(nc * nv), div(nc * nv);
    call("impulse_dynamics_derivatives_" + name, {q.data(), v.data(), e.data()},
         {vp.data(), imp.data(), dvq.data(), dvv.data(), diq.data(), div.data()});
    auto impulse = [&](const VectorXd& qq, const VectorXd& vv) {
      VectorXd out(nv + nc);
      call("impulse_dynamics_" + name, {qq.data(), vv.data(), e.data()}, {out.data(), out.data() + nv});
      return out;
    };
    test::expect_derivative(name + " d(v+,impulse)/dq", stacked(dvq, diq),
                            finite_difference([&](const VectorXd& x) { return impulse(x, v); }, q, true), &worst);
    test::expect_derivative(name + " d(v+,impulse)/dv", stacked(dvv, div),
                            finite_difference([&](const VectorXd& x) { return impulse(q, x); }, v, false), &worst);
  }
  std::printf("%s contact and impulse derivatives: worst relative error %.2e\n", name.c_str(), worst);
}

TEST(Derivatives, ContactAndImpulseDynamicsOfEverySet) {
  test::States s(13);
  std::apply([&](auto... set) { (check_contact_set<decltype(set)>(decltype(set)::name, s), ...); },
             robot::contact_set::all{});
}

TEST(Derivatives, LieGroupJacobians) {
  test::States s(14);
  double worst = 0;
  for (int t = 0; t < kStates; ++t) {
    const VectorXd q0 = s.q(), q1 = s.q(), v = s.v();
    VectorXd d1(nv * nv), d2(nv * nv);
    // Outputs on the manifold are compared in the tangent space at the unperturbed output.
    auto tangent_at = [&](const VectorXd& base) {
      return [base](const VectorXd& q) {
        VectorXd d(nv);
        call("difference", {base.data(), q.data()}, {d.data()});
        return d;
      };
    };
    call("integrate_jacobians", {q0.data(), v.data()}, {d1.data(), d2.data()});
    const VectorXd out = test::integrate(q0, v);
    test::expect_derivative("d integrate/dq", test::matrix(d1, nv, nv),
                            finite_difference([&](const VectorXd& x) { return tangent_at(out)(test::integrate(x, v)); }, q0, true), &worst);
    test::expect_derivative("d integrate/dv", test::matrix(d2, nv, nv),
                            finite_difference([&](const VectorXd& x) { return tangent_at(out)(test::integrate(q0, x)); }, v, false), &worst);
    call("difference_jacobians", {q0.data(), q1.data()}, {d1.data(), d2.data()});
    auto diff = [&](const VectorXd& a, const VectorXd& b) { return tangent_at(a)(b); };
    test::expect_derivative("d difference/dq0", test::matrix(d1, nv, nv),
                            finite_difference([&](const VectorXd& x) { return diff(x, q1); }, q0, true), &worst);
    test::expect_derivative("d difference/dq1", test::matrix(d2, nv, nv),
                            finite_difference([&](const VectorXd& x) { return diff(q0, x); }, q1, true), &worst);
    // integrate(q0, difference(q0, q1)) = q1
    VectorXd d(nv);
    call("difference", {q0.data(), q1.data()}, {d.data()});
    EXPECT_LE(diff(q1, test::integrate(q0, d)).norm(), 1e-10);
  }
  std::printf("Lie group Jacobians: worst relative error %.2e\n", worst);
}

// Spatial velocity of a placement path from finite differences of p and R, in one of the
// three reference frames (local, world at its origin, local-world-aligned).
VectorXd placement_rate(const VectorXd& X, const VectorXd& Xdot, int rf) {
  const Eigen::Vector3d p = X.head<3>(), pd = Xdot.head<3>();
  const Eigen::Map<const Eigen::Matrix3d> R(X.data() + 3), Rd(Xdot.data() + 3);
  const Eigen::Matrix3d W = Rd * R.transpose();
  const Eigen::Vector3d w(0.5 * (W(2, 1) - W(1, 2)), 0.5 * (W(0, 2) - W(2, 0)), 0.5 * (W(1, 0) - W(0, 1)));
  VectorXd m(6);
  if (rf == 0) m << R.transpose() * pd, R.transpose() * w;
  if (rf == 1) m << pd - w.cross(p), w;
  if (rf == 2) m << pd, w;
  return m;
}

TEST(Derivatives, FrameJacobiansCenterOfMassAndTimeVariations) {
  test::States s(15);
  const char* rf_name[] = {"local", "world", "local_world_aligned"};
  double worst = 0;
  for (int t = 0; t < kStates; ++t) {
    const VectorXd q = s.q(), v = s.v();
    VectorXd X(12 * robot::n_frames);
    call("frame_placements", {q.data()}, {X.data()});
    auto placements = [&](const VectorXd& qq) {
      VectorXd out(12 * robot::n_frames);
      call("frame_placements", {qq.data()}, {out.data()});
      return out;
    };
    const test::FiniteDifference dX = finite_difference(placements, q, true);
    for (int f = 0; f < robot::n_frames; ++f)
      for (int rf = 0; rf < 3; ++rf) {
        const std::string name = std::string(robot::frame_names[f]) + "_" + rf_name[rf];
        VectorXd J(6 * nv), dJ(6 * nv);
        call("frame_jacobian_" + name, {q.data()}, {J.data()});
        test::FiniteDifference fd{MatrixXd(6, nv), dX.changed};
        for (int k = 0; k < nv; ++k)
          fd.jacobian.col(k) = placement_rate(X.segment(12 * f, 12), dX.jacobian.col(k).segment(12 * f, 12), rf);
        test::expect_derivative("J " + name, test::matrix(J, 6, nv), fd, &worst);
        // The stacked all-frames kernel holds the same Jacobian.
        VectorXd all(6 * nv * robot::n_frames);
        call(std::string("frame_jacobians_") + rf_name[rf], {q.data()}, {all.data()});
        EXPECT_LE((all.segment(6 * nv * f, 6 * nv) - J).lpNorm<Eigen::Infinity>(), 1e-14 * std::max(1.0, J.lpNorm<Eigen::Infinity>())) << name;
        // dJ/dt along v = d/dh J(q (+) h v).
        call("frame_jacobian_time_variation_" + name, {q.data(), v.data()}, {dJ.data()});
        auto jac_along_v = [&](const VectorXd& h) {
          VectorXd out(6 * nv);
          call("frame_jacobian_" + name, {test::integrate(q, h[0] * v).data()}, {out.data()});
          return out;
        };
        test::FiniteDifference along = finite_difference(jac_along_v, VectorXd::Zero(1), false);
        const test::FiniteDifference as_matrix{test::matrix(along.jacobian, 6, nv), std::vector<bool>(nv, along.changed[0])};
        test::expect_derivative("dJ/dt " + name, test::matrix(dJ, 6, nv), as_matrix, &worst);
      }
    // d (J_local(q) w) / dq of every frame, for a fixed w.
    for (int f = 0; f < robot::n_frames; ++f) {
      const std::string name = robot::frame_names[f];
      VectorXd dJw(6 * nv);
      call("frame_velocity_derivatives_" + name, {q.data(), v.data()}, {dJw.data()});
      auto velocity = [&](const VectorXd& qq) {
        VectorXd J(6 * nv);
        call("frame_jacobian_" + name + "_local", {qq.data()}, {J.data()});
        return VectorXd(test::matrix(J, 6, nv) * v);
      };
      test::expect_derivative("d(Jw)/dq " + name, test::matrix(dJw, 6, nv), finite_difference(velocity, q, true), &worst);
    }
    VectorXd com(3), Jcom(3 * nv);
    call("center_of_mass", {q.data()}, {com.data(), Jcom.data()});
    test::expect_derivative("Jcom", test::matrix(Jcom, 3, nv), finite_difference([&](const VectorXd& x) {
      VectorXd c(3), unused(3 * nv);
      call("center_of_mass", {x.data()}, {c.data(), unused.data()});
      return c;
    }, q, true), &worst);
  }
  std::printf("frame Jacobians, their time variations, d(Jw)/dq and the CoM Jacobian: worst relative error %.2e\n", worst);
}

}  // namespace
