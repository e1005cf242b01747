#include "codegen/kernel_set.hpp"

#include <algorithm>
#include <stdexcept>
#include <type_traits>

#include "codegen/algorithms/derivatives.hpp"
#include "codegen/support/fd_rhs_layout.hpp"

namespace codegen {
namespace {

constexpr ReferenceFrame kRf[] = {ReferenceFrame::Local, ReferenceFrame::World, ReferenceFrame::LocalWorldAligned};
constexpr const char* kRfName[] = {"local", "world", "local_world_aligned"};

// Wraps a generic body(in, out) (in: vector<const S*>, out: vector<S*>) for both scalars.
template <class Body>
KernelDef kernel(std::string name, std::string doc, std::vector<ArrayParam> in, std::vector<ArrayParam> out,
                 Body body) {
  return {{std::move(name), std::move(doc), std::move(in), std::move(out)},
          [body](const std::vector<const sym::Sym*>& i, const std::vector<sym::Sym*>& o) { body(i, o); },
          [body](const std::vector<const double*>& i, const std::vector<double*>& o) { body(i, o); }};
}

// A kernel whose reference evaluation uses a different, simpler algorithm than the generated
// code, so that the generated-against-reference test also checks the algorithm.
template <class Generated, class Reference>
KernelDef kernel(std::string name, std::string doc, std::vector<ArrayParam> in, std::vector<ArrayParam> out,
                 Generated generated, Reference reference) {
  return {{std::move(name), std::move(doc), std::move(in), std::move(out)},
          [generated](const std::vector<const sym::Sym*>& i, const std::vector<sym::Sym*>& o) { generated(i, o); },
          [reference](const std::vector<const double*>& i, const std::vector<double*>& o) { reference(i, o); }};
}

template <class V>
using Scalar = std::remove_const_t<std::remove_pointer_t<typename V::value_type>>;

template <class S> void write_placement(const SE3<S>& X, S* out) {
  for (int r = 0; r < 3; ++r) out[r] = X.p[r];
  for (int e = 0; e < 9; ++e) out[3 + e] = X.R[3 * (e % 3) + e / 3];  // column-major
}
template <class S> void write_motion(const Motion<S>& m, S* out) {
  for (int r = 0; r < 3; ++r) out[r] = m.lin[r], out[3 + r] = m.ang[r];
}

// dtau/dq and dtau/dv (column-major) into forward_dynamics_derivatives' right-hand sides.
template <class S>
void write_fd_rhs(const support::FdRhsLayout& l, int nv, const std::vector<S>& dq, const std::vector<S>& dv, S* X) {
  if constexpr (std::is_same_v<S, sym::Sym>)
    for (int e = 0; e < nv * l.skip; ++e)
      if (!dq[e].is_zero()) throw std::logic_error("dtau/dq has a non-zero base translation column");
  for (int r = 0; r < nv; ++r) {
    S* row = X + r * l.stride;
    for (int c = l.skip; c < nv; ++c) row[l.dq + c - l.skip] = dq[r + nv * c];
    for (int c = 0; c < nv; ++c) row[l.dv + c] = dv[r + nv * c], row[l.tau + c] = S(r == c ? 1.0 : 0.0);
    for (int c = l.cols; c < l.stride; ++c) row[c] = S(0.0);
  }
}

void add_dynamics(const RobotModel& m, std::vector<KernelDef>& k) {
  const int nq = m.nq(), nv = m.nv();
  k.push_back(kernel("rnea", "inverse dynamics tau = M(q) a + C(q, v) v + g(q)", {{"q", nq}, {"v", nv}, {"a", nv}},
                     {{"tau", nv}}, [&m](const auto& in, const auto& out) {
                       rnea(m, make_config(m, in[0]), in[1], in[2], out[0]);
                     }));
  k.push_back(kernel("gravity", "generalized gravity g(q)", {{"q", nq}}, {{"g", nv}}, [&m](const auto& in, const auto& out) {
    using S = Scalar<std::decay_t<decltype(in)>>;
    const std::vector<S> zero(m.nv(), S(0.0));
    rnea(m, make_config(m, in[0]), zero.data(), zero.data(), out[0]);
  }));
  k.push_back(kernel("bias", "nonlinear effects b(q, v) = C(q, v) v + g(q)", {{"q", nq}, {"v", nv}}, {{"b", nv}},
                     [&m](const auto& in, const auto& out) {
                       using S = Scalar<std::decay_t<decltype(in)>>;
                       const std::vector<S> zero(m.nv(), S(0.0));
                       rnea(m, make_config(m, in[0]), in[1], zero.data(), out[0]);
                     }));
  k.push_back(kernel("crba", "joint-space mass matrix M(q), nv x nv column-major", {{"q", nq}}, {{"M", nv * nv}},
                     [&m](const auto& in, const auto& out) { crba(m, make_config(m, in[0]), out[0]); }));
  k.push_back(kernel("mass_factor", "tree-sparse factors M = L^T D L (D on the diagonal, L below)", {{"q", nq}},
                     {{"H", nv * nv}}, [&m](const auto& in, const auto& out) {
                       const auto H = mass_factors(m, make_config(m, in[0]));
                       for (int e = 0; e < m.nv() * m.nv(); ++e) out[0][e] = H[e];
                     }));
  k.push_back(kernel("mass_solve", "x = M^{-1} b from the factors of mass_factor", {{"H", nv * nv}, {"b", nv}},
                     {{"x", nv}}, [&m](const auto& in, const auto& out) {
                       for (int i = 0; i < m.nv(); ++i) out[0][i] = in[1][i];
                       ltdl_solve(dof_parents(m), in[0], out[0]);
                     }));
  k.push_back(kernel("forward_dynamics", "a = M(q)^{-1} (tau - b(q, v))", {{"q", nq}, {"v", nv}, {"tau", nv}},
                     {{"a", nv}}, [&m](const auto& in, const auto& out) {
                       const auto c = make_config(m, in[0]);
                       forward_dynamics(m, c, mass_factors(m, c), in[1], in[2], out[0]);
                     }));
  // Generated: the analytic O(n d) algorithm; reference: forward-mode differentiation of RNEA.
  k.push_back(kernel("rnea_derivatives", "d tau / d q (tangent space) and d tau / d v at (q, v, a)",
                     {{"q", nq}, {"v", nv}, {"a", nv}}, {{"dtau_dq", nv * nv}, {"dtau_dv", nv * nv}},
                     [&m](const auto& in, const auto& out) {
                       rnea_derivatives(m, make_config(m, in[0]), in[1], in[2], out[0], out[1]);
                     },
                     [&m](const auto& in, const auto& out) {
                       rnea_derivatives_forward_mode(m, make_config(m, in[0]), in[1], in[2], out[0], out[1]);
                     }));
  // Forward dynamics, the mass-matrix factors and the right-hand sides of
  // forward_dynamics_derivatives in one recording. Generated: everything from one base-frame
  // pass (M from its composite inertias); reference: CRBA, RNEA and forward-mode partials.
  const support::FdRhsLayout rhs = support::fd_rhs_layout(nv, m.free_flyer);
  k.push_back(kernel("forward_dynamics_derivatives_rhs",
                     "a = FD(q, v, tau), the factors H of mass_factor and the right-hand sides of "
                     "forward_dynamics_derivatives at a: rows [d tau / d q | d tau / d v | I | 0], row-major "
                     "(codegen/support/fd_rhs_layout.hpp)",
                     {{"q", nq}, {"v", nv}, {"tau", nv}}, {{"a", nv}, {"H", nv * nv}, {"X", nv * rhs.stride}},
                     [&m, rhs](const auto& in, const auto& out) {
                       using S = Scalar<std::decay_t<decltype(in)>>;
                       const int n = m.nv();
                       const BaseFrameMotion<S> st = base_frame_motion(m, make_config(m, in[0]), in[1]);
                       const std::vector<S> H = mass_factors(m, st);
                       forward_dynamics(m, st, H, in[2], out[0]);
                       std::copy(H.begin(), H.end(), out[1]);
                       std::vector<S> dq(n * n), dv(n * n);
                       rnea_derivatives(m, st, out[0], dq.data(), dv.data());
                       write_fd_rhs(rhs, n, dq, dv, out[2]);
                     },
                     [&m, rhs](const auto& in, const auto& out) {
                       const int n = m.nv();
                       const auto c = make_config(m, in[0]);
                       const std::vector<double> H = mass_factors(m, c);
                       forward_dynamics(m, c, H, in[1], in[2], out[0]);
                       std::copy(H.begin(), H.end(), out[1]);
                       std::vector<double> dq(n * n), dv(n * n);
                       rnea_derivatives_forward_mode(m, c, in[1], out[0], dq.data(), dv.data());
                       write_fd_rhs(rhs, n, dq, dv, out[2]);
                     }));
}

void add_kinematics(const RobotModel& m, std::vector<KernelDef>& k) {
  const int nq = m.nq(), nv = m.nv(), nf = static_cast<int>(m.frames.size());
  k.push_back(kernel("forward_kinematics",
                     "per operational frame: world placement [p, R col-major] (12), local spatial velocity (6), "
                     "local classical acceleration (6)",
                     {{"q", nq}, {"v", nv}, {"a", nv}}, {{"placements", 12 * nf}, {"velocities", 6 * nf}, {"accelerations", 6 * nf}},
                     [&m](const auto& in, const auto& out) {
                       const auto kin = forward_kinematics(m, make_config(m, in[0]), in[1], in[2], Order::Acceleration);
                       for (std::size_t f = 0; f < m.frames.size(); ++f) {
                         const auto vel = frame_motion(m.frames[f], kin.v);
                         write_placement(frame_placement(m.frames[f], kin), out[0] + 12 * f);
                         write_motion(vel, out[1] + 6 * f);
                         write_motion(classical(frame_motion(m.frames[f], kin.a), vel), out[2] + 6 * f);
                       }
                     }));
  k.push_back(kernel("frame_placements", "world placement [p, R col-major] of every operational frame", {{"q", nq}},
                     {{"placements", 12 * nf}}, [&m](const auto& in, const auto& out) {
                       const auto kin = forward_placements(m, make_config(m, in[0]));
                       for (std::size_t f = 0; f < m.frames.size(); ++f)
                         write_placement(frame_placement(m.frames[f], kin), out[0] + 12 * f);
                     }));
  for (int rf = 0; rf < 3; ++rf) {
    k.push_back(kernel(std::string("frame_jacobians_") + kRfName[rf],
                       std::string("6 x nv Jacobians of every operational frame, ") + kRfName[rf] + ", stacked",
                       {{"q", nq}}, {{"J", 6 * nv * nf}}, [&m, rf](const auto& in, const auto& out) {
                         const auto kin = forward_placements(m, make_config(m, in[0]));
                         for (std::size_t f = 0; f < m.frames.size(); ++f)
                           frame_jacobian(m, kin, m.frames[f], kRf[rf], out[0] + 6 * m.nv() * f);
                       }));
    for (int f = 0; f < nf; ++f) {
      const std::string suffix = m.frames[f].name + "_" + kRfName[rf];
      k.push_back(kernel("frame_jacobian_" + suffix, "6 x nv Jacobian of " + m.frames[f].name + ", " + kRfName[rf],
                         {{"q", nq}}, {{"J", 6 * nv}}, [&m, rf, f](const auto& in, const auto& out) {
                           const auto kin = forward_placements(m, make_config(m, in[0]));
                           frame_jacobian(m, kin, m.frames[f], kRf[rf], out[0]);
                         }));
      k.push_back(kernel("frame_jacobian_time_variation_" + suffix,
                         "d/dt of the " + std::string(kRfName[rf]) + " Jacobian of " + m.frames[f].name + " along v",
                         {{"q", nq}, {"v", nv}}, {{"dJ", 6 * nv}}, [&m, rf, f](const auto& in, const auto& out) {
                           frame_jacobian_time_variation(m, make_config(m, in[0]), in[1], m.frames[f], kRf[rf], out[0]);
                         }));
    }
  }
  for (int f = 0; f < nf; ++f)
    k.push_back(kernel("frame_velocity_derivatives_" + m.frames[f].name,
                       "d (J(q) w) / d q of " + m.frames[f].name + "'s local 6 x nv Jacobian", {{"q", nq}, {"w", nv}},
                       {{"dJw_dq", 6 * nv}}, [&m, f](const auto& in, const auto& out) {
                         frame_velocity_derivatives(m, m.frames[f], make_config(m, in[0]), in[1], out[0]);
                       }));
  k.push_back(kernel("center_of_mass", "centre of mass (world) and its 3 x nv Jacobian", {{"q", nq}},
                     {{"com", 3}, {"Jcom", 3 * nv}}, [&m](const auto& in, const auto& out) {
                       const auto kin = forward_placements(m, make_config(m, in[0]));
                       const auto c = center_of_mass(m, kin, out[1]);
                       for (int r = 0; r < 3; ++r) out[0][r] = c[r];
                     }));
  k.push_back(kernel("centroidal_momentum_matrix", "A_g (6 x nv): [linear; angular about the CoM] momentum, world axes",
                     {{"q", nq}}, {{"Ag", 6 * nv}}, [&m](const auto& in, const auto& out) {
                       centroidal_momentum_matrix(m, make_config(m, in[0]), out[0]);
                     }));
}

void add_contacts(const RobotModel& m, std::vector<KernelDef>& k) {
  const int nq = m.nq(), nv = m.nv();
  for (std::size_t si = 0; si < m.contact_sets.size(); ++si) {
    const ContactSet& set = m.contact_sets[si];
    const int nc = m.contact_dim(set), nr = contact_reference_size(m, set);
    const std::string& s = set.name;
    const std::vector<ArrayParam> dyn_in{{"q", nq}, {"v", nv}, {"tau", nv}, {"gains", 2}, {"ref", nr}};
    k.push_back(kernel("contact_dynamics_" + s, "contact-constrained forward dynamics, contacts " + s + ": a, lambda",
                       dyn_in, {{"a", nv}, {"lambda", nc}}, [&m, &set](const auto& in, const auto& out) {
                         contact_dynamics(m, set, make_config(m, in[0]), in[1], in[2], in[3], in[4], out[0], out[1]);
                       }));
    k.push_back(kernel("contact_dynamics_factor_" + s,
                       "contact dynamics and the mass-matrix factors of mass_factor, contacts " + s, dyn_in,
                       {{"a", nv}, {"lambda", nc}, {"H", nv * nv}}, [&m, &set](const auto& in, const auto& out) {
                         contact_dynamics(m, set, make_config(m, in[0]), in[1], in[2], in[3], in[4], out[0], out[1],
                                          out[2]);
                       }));
    k.push_back(kernel("contact_jacobian_" + s, "nc x nv constraint Jacobian (local frames), contacts " + s,
                       {{"q", nq}}, {{"J", nc * nv}}, [&m, &set](const auto& in, const auto& out) {
                         contact_jacobian(m, forward_placements(m, make_config(m, in[0])), set, out[0]);
                       }));
    k.push_back(kernel("contact_force_derivatives_" + s, "d (J^T lambda) / d q for fixed local forces, contacts " + s,
                       {{"q", nq}, {"lambda", nc}}, {{"dJtl_dq", nv * nv}}, [&m, &set](const auto& in, const auto& out) {
                         contact_force_derivatives(m, set, make_config(m, in[0]), in[1], out[0]);
                       }));
    k.push_back(kernel("contact_acceleration_derivatives_" + s,
                       "partials in q and v of the stabilised constraint acceleration at a, contacts " + s,
                       {{"q", nq}, {"v", nv}, {"a", nv}, {"gains", 2}, {"ref", nr}},
                       {{"dr2_dq", nc * nv}, {"dr2_dv", nc * nv}}, [&m, &set](const auto& in, const auto& out) {
                         contact_acceleration_derivatives(m, set, make_config(m, in[0]), in[1], in[2], in[3], in[4],
                                                          out[0], out[1]);
                       }));
    k.push_back(kernel("contact_velocity_derivatives_" + s, "d (J(q) w) / d q, contacts " + s, {{"q", nq}, {"w", nv}},
                       {{"dJw_dq", nc * nv}}, [&m, &set](const auto& in, const auto& out) {
                         contact_velocity_derivatives(m, set, make_config(m, in[0]), in[1], out[0]);
                       }));
    k.push_back(kernel("impulse_dynamics_" + s, "impact at contact creation, contacts " + s + ": v+, impulses",
                       {{"q", nq}, {"v", nv}, {"restitution", 1}}, {{"v_plus", nv}, {"impulse", nc}},
                       [&m, &set](const auto& in, const auto& out) {
                         impulse_dynamics(m, set, make_config(m, in[0]), in[1], in[2][0], out[0], out[1]);
                       }));
  }
}

}  // namespace

std::vector<KernelDef> straight_line_kernels(const RobotModel& model) {
  std::vector<KernelDef> kernels;
  add_dynamics(model, kernels);
  add_kinematics(model, kernels);
  add_contacts(model, kernels);
  return kernels;
}

}  // namespace codegen
