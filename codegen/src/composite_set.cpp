#include "codegen/composite_set.hpp"

#include <fmt/format.h>

#include "codegen/algorithms/contact.hpp"
#include "codegen/row_kernel.hpp"

namespace codegen {
namespace {

// R^n coordinates after the base: one statement each, unrolled.
std::string joint_lines(const RobotModel& m, const char* pattern) {
  std::string s;
  for (const Body& b : m.bodies) s += fmt::format(fmt::runtime(pattern), b.idx_q, b.idx_v);
  return s;
}

void add_lie_group(const RobotModel& m, std::vector<CompositeDef>& k) {
  const int nq = m.nq(), nv = m.nv();
  const bool ff = m.free_flyer;
  k.push_back({{"integrate", "q_out = q (+) v on the configuration manifold", {{"q", nq}, {"v", nv}}, {{"q_out", nq}}},
               (ff ? "  codegen::lie::base_integrate(q, v, q_out);\n" : "") +
                   joint_lines(m, "  q_out[{0}] = q[{0}] + v[{1}];\n")});
  k.push_back({{"difference", "v = q1 (-) q0, so that integrate(q0, v) = q1", {{"q0", nq}, {"q1", nq}}, {{"v", nv}}},
               (ff ? "  codegen::lie::base_difference(q0, q1, v);\n" : "") +
                   joint_lines(m, "  v[{1}] = q1[{0}] - q0[{0}];\n")});
  // Joint blocks are +-identity; the base block comes from the hand-written SE(3) part.
  auto blocks = [&](double first_diagonal, const std::string& base_call) {
    std::string s = fmt::format(
        "  for (int e = 0; e < nv * nv; ++e) {{ d_first[e] = 0.0; d_second[e] = 0.0; }}\n"
        "  for (int i = {}; i < nv; ++i) {{ d_first[i + nv * i] = {:.1f}; d_second[i + nv * i] = 1.0; }}\n",
        m.base_dofs(), first_diagonal);
    if (ff)
      s += "  double b_first[36], b_second[36];\n  " + base_call +
           "\n  for (int c = 0; c < 6; ++c)\n    for (int r = 0; r < 6; ++r) {\n"
           "      d_first[r + nv * c] = b_first[r + 6 * c];\n      d_second[r + nv * c] = b_second[r + 6 * c];\n    }\n";
    return s;
  };
  k.push_back({{"integrate_jacobians", "d integrate / d q and d integrate / d v (tangent space, nv x nv)",
               {{"q", nq}, {"v", nv}}, {{"d_first", nv * nv}, {"d_second", nv * nv}}},
               blocks(1.0, "codegen::lie::base_integrate_jacobians(q, v, b_first, b_second);")});
  k.push_back({{"difference_jacobians", "d difference / d q0 and d difference / d q1 (tangent space, nv x nv)",
               {{"q0", nq}, {"q1", nq}}, {{"d_first", nv * nv}, {"d_second", nv * nv}}},
               blocks(-1.0, "codegen::lie::base_difference_jacobians(q0, q1, b_first, b_second);")});
}

void add_sensitivities(const RobotModel& m, std::vector<CompositeDef>& k) {
  const int nq = m.nq(), nv = m.nv();
  k.push_back({{"forward_dynamics_derivatives", "a = FD(q, v, tau) and da/dq, da/dv, da/dtau",
               {{"q", nq}, {"v", nv}, {"tau", nv}},
               {{"a", nv}, {"da_dq", nv * nv}, {"da_dv", nv * nv}, {"da_dtau", nv * nv}}},
               "  codegen::support::forward_dynamics_derivatives<nv, free_flyer>(Leaves{}, nv, q, v, tau, a, da_dq, da_dv, "
               "da_dtau);\n"});
  for (const ContactSet& set : m.contact_sets) {
    const int nc = m.contact_dim(set), nr = contact_reference_size(m, set);
    const std::string& s = set.name;
    k.push_back({{"contact_dynamics_derivatives_" + s,
                 "contact dynamics " + s + " and the derivatives of a and lambda in q, v, tau",
                 {{"q", nq}, {"v", nv}, {"tau", nv}, {"gains", 2}, {"ref", nr}},
                 {{"a", nv}, {"lambda", nc}, {"da_dq", nv * nv}, {"da_dv", nv * nv}, {"da_dtau", nv * nv},
                  {"dl_dq", nc * nv}, {"dl_dv", nc * nv}, {"dl_dtau", nc * nv}}},
                 fmt::format("  codegen::support::contact_dynamics_derivatives<nv, {0}>(ContactLeaves_{1}{{}}, nv, {0}, "
                             "q, v, tau, gains, ref, a, lambda, da_dq, da_dv, da_dtau, dl_dq, dl_dv, dl_dtau);\n",
                             nc, s)});
    k.push_back({{"impulse_dynamics_derivatives_" + s,
                 "impulse dynamics " + s + " and the derivatives of v+ and the impulses in q and v",
                 {{"q", nq}, {"v", nv}, {"restitution", 1}},
                 {{"v_plus", nv}, {"impulse", nc}, {"dvp_dq", nv * nv}, {"dvp_dv", nv * nv}, {"di_dq", nc * nv},
                  {"di_dv", nc * nv}}},
                 fmt::format("  codegen::support::impulse_dynamics_derivatives<nv, {0}>(ContactLeaves_{1}{{}}, nv, {0}, "
                             "q, v, restitution, v_plus, impulse, dvp_dq, dvp_dv, di_dq, di_dv);\n",
                             nc, s)});
  }
}

// The solves X <- L^{-T} X and X <- L^{-1} D^{-1} X (together M^{-1} X), X row-major nv x COLS.
// A dof and its parent share their source rows (descendants in the first solve, ancestors in
// the second), so the statements go in parent-child pairs.
std::vector<RowStatement> solve_transposed_statements(const RobotModel& m) {
  const std::vector<int> lambda = dof_parents(m);
  const int nv = m.nv();
  std::vector<std::vector<int>> descendants(nv);
  for (int i = 0; i < nv; ++i)
    for (int j = lambda[i]; j >= 0; j = lambda[j]) descendants[j].push_back(i);
  auto statement = [&](int j) {
    RowStatement st{matrix_row("x", j), matrix_row("x", j), "", "-=", {}};
    for (int i : descendants[j]) st.terms.push_back({fmt::format("H[{}]", i + nv * j), matrix_row("x", i)});
    return st;
  };
  // A dof's statement moves down to its parent's: the rows in between (the parent's earlier
  // subtrees) are neither its sources nor its users.
  std::vector<int> child_partner(nv, -1);
  std::vector<char> paired(nv, 0);
  for (int j = nv - 1; j >= 0; --j)
    if (!descendants[j].empty() && !paired[j] && lambda[j] >= 0 && !paired[lambda[j]])
      child_partner[lambda[j]] = j, paired[j] = paired[lambda[j]] = 1;
  std::vector<RowStatement> statements;
  for (int j = nv - 1; j >= 0; --j) {
    if (descendants[j].empty() || (paired[j] && child_partner[j] < 0)) continue;
    if (child_partner[j] >= 0) {
      statements.push_back(statement(child_partner[j]));
      statements.back().with_next = true;
    }
    statements.push_back(statement(j));
  }
  return statements;
}

std::vector<RowStatement> solve_lower_statements(const RobotModel& m) {
  const std::vector<int> lambda = dof_parents(m);
  const int nv = m.nv();
  auto statement = [&](int i) {
    RowStatement st{matrix_row("x", i), matrix_row("x", i), fmt::format("(1.0 / H[{}])", i + nv * i), "-=", {}};
    for (int j = lambda[i]; j >= 0; j = lambda[j])
      st.terms.push_back({fmt::format("H[{}]", i + nv * j), matrix_row("x", j)});
    return st;
  };
  // A dof's first child (next in the depth-first order) moves up to it.
  std::vector<RowStatement> statements;
  for (int i = 0; i < nv; ++i) {
    statements.push_back(statement(i));
    if (i + 1 < nv && lambda[i + 1] == i) {
      statements.back().with_next = true;
      statements.push_back(statement(++i));
    }
  }
  return statements;
}

}  // namespace

std::string composite_preamble(const RobotModel& m) {
  // Adapters giving the straight-line kernels the generic names codegen/support expects.
  const std::string ns = "robots::" + m.name + "::";
  auto forward = [&](const std::string& member, const std::string& kernel, const std::string& params,
                     const std::string& args) {
    return fmt::format("  void {}({}) const {{ {}{}({}); }}\n", member, params, ns, kernel, args);
  };
  const int nv = m.nv();
  std::string s = "namespace {\n\n" + std::string(kRowKernelPrelude);
  s += row_kernel("solve_transposed", "", "const double* __restrict H, double* __restrict X", "    double* x = X + col;\n",
                  solve_transposed_statements(m));
  s += row_kernel("solve_lower", "", "const double* __restrict H, double* __restrict X", "    double* x = X + col;\n",
                  solve_lower_statements(m));
  for (const ContactSet& set : m.contact_sets) {
    // With Z = L^{-T} J^T held in columns ZOFF.. of X (non-zero on each contact's path only):
    // T = Z^T D^{-1} X and X -= Z DL, unrolled over those paths.
    std::vector<RowStatement> project, expand;
    std::vector<std::vector<std::pair<int, int>>> by_dof(nv);  // dof -> (contact row, dof)
    int c = 0;
    for (int ci : set.contacts) {
      const Contact& contact = m.contacts[ci];
      const std::vector<int> path = path_dofs(m, m.frames[contact.frame].body);
      for (int r = 0; r < contact.dim(); ++r, ++c) {
        RowStatement st{matrix_row("t", c), "", "", "+=", {}};
        for (int k : path) {
          st.terms.push_back(
              {fmt::format("(X[{} * COLS + ZOFF + {}] / H[{}])", k, c, k + nv * k), matrix_row("x", k)});
          by_dof[k].push_back({c, k});
        }
        project.push_back(st);
      }
    }
    for (int k = 0; k < nv; ++k) {
      if (by_dof[k].empty()) continue;
      RowStatement st{matrix_row("x", k), matrix_row("x", k), "", "-=", {}};
      for (const auto& [cr, dof] : by_dof[k])
        st.terms.push_back({fmt::format("X[{} * COLS + ZOFF + {}]", dof, cr), matrix_row("dl", cr)});
      expand.push_back(st);
    }
    s += row_kernel("project_" + set.name, "int ZOFF",
                    "const double* __restrict H, const double* __restrict X, double* __restrict T",
                    "    const double* x = X + col;\n    double* t = T + col;\n", project);
    s += row_kernel("expand_" + set.name, "int ZOFF", "double* X, const double* __restrict DL",
                    "    double* x = X + col;\n    const double* dl = DL + col;\n", expand);
  }
  s += "struct Leaves {\n";
  s += "  template <int COLS>\n  void mass_solve_transposed(const double* H, double* X, int) const { "
       "solve_transposed<COLS>(H, X); }\n";
  s += "  template <int COLS>\n  void mass_solve_lower(const double* H, double* X, int) const { "
       "solve_lower<COLS>(H, X); }\n";
  s += forward("mass_factor", "mass_factor", "const double* q, double* H", "q, H");
  s += forward("forward_dynamics", "forward_dynamics", "const double* q, const double* v, const double* tau, double* a",
               "q, v, tau, a");
  s += forward("rnea_derivatives", "rnea_derivatives",
               "const double* q, const double* v, const double* a, double* dq, double* dv", "q, v, a, dq, dv");
  s += forward("forward_dynamics_derivatives_rhs", "forward_dynamics_derivatives_rhs",
               "const double* q, const double* v, const double* tau, double* a, double* H, double* X",
               "q, v, tau, a, H, X");
  s += "};\n";
  for (const ContactSet& set : m.contact_sets) {
    const std::string& n = set.name;
    s += fmt::format("\nstruct ContactLeaves_{} : Leaves {{\n", n);
    s += fmt::format("  template <int COLS, int ZOFF>\n  void project(const double* H, const double* X, double* T, int, int) "
                     "const {{ project_{}<COLS, ZOFF>(H, X, T); }}\n", n);
    s += fmt::format("  template <int COLS, int ZOFF>\n  void expand(double* X, const double* DL, int, int) "
                     "const {{ expand_{}<COLS, ZOFF>(X, DL); }}\n", n);
    s += forward("contact_dynamics_factor", "contact_dynamics_factor_" + n,
                 "const double* q, const double* v, const double* tau, const double* gains, const double* ref, "
                 "double* a, double* lambda, double* H",
                 "q, v, tau, gains, ref, a, lambda, H");
    s += forward("contact_jacobian", "contact_jacobian_" + n, "const double* q, double* J", "q, J");
    s += forward("contact_force_derivatives", "contact_force_derivatives_" + n,
                 "const double* q, const double* lambda, double* d", "q, lambda, d");
    s += forward("contact_acceleration_derivatives", "contact_acceleration_derivatives_" + n,
                 "const double* q, const double* v, const double* a, const double* gains, const double* ref, "
                 "double* dq, double* dv",
                 "q, v, a, gains, ref, dq, dv");
    s += forward("contact_velocity_derivatives", "contact_velocity_derivatives_" + n,
                 "const double* q, const double* w, double* d", "q, w, d");
    s += forward("impulse_dynamics", "impulse_dynamics_" + n,
                 "const double* q, const double* v, const double* e, double* v_plus, double* impulse",
                 "q, v, e, v_plus, impulse");
    s += "};\n";
  }
  return s + "\n}  // namespace\n";
}

std::vector<CompositeDef> composite_kernels(const RobotModel& model) {
  std::vector<CompositeDef> k;
  add_lie_group(model, k);
  add_sensitivities(model, k);
  return k;
}

}  // namespace codegen
