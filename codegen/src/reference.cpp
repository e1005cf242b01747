#include "codegen/reference.hpp"

#include <algorithm>
#include <stdexcept>

#include "codegen/algorithms/dynamics.hpp"
#include "codegen/composite_set.hpp"
#include "codegen/lie_group.hpp"
#include "codegen/support/composites.hpp"

namespace codegen {
namespace {

constexpr int kDyn = Eigen::Dynamic;

// The reference's straight-line kernels under the generic names codegen/support expects.
struct ReferenceLeaves {
  const Reference& ref;
  std::string set;  // contact set name, for the contact leaves

  void call(const std::string& name, std::vector<const double*> in, std::vector<double*> out) const {
    ref.evaluate(name, in, out);
  }
  void forward_dynamics(const double* q, const double* v, const double* tau, double* a) const {
    call("forward_dynamics", {q, v, tau}, {a});
  }
  void mass_factor(const double* q, double* H) const { call("mass_factor", {q}, {H}); }
  void rnea_derivatives(const double* q, const double* v, const double* a, double* dq, double* dv) const {
    call("rnea_derivatives", {q, v, a}, {dq, dv});
  }
  void forward_dynamics_derivatives_rhs(const double* q, const double* v, const double* tau, double* a, double* H,
                                        double* X) const {
    call("forward_dynamics_derivatives_rhs", {q, v, tau}, {a, H, X});
  }
  // Row operations on a row-major X (nv x cols), walking the tree's dof parents.
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  template <int COLS>
  void mass_solve_transposed(const double* H, double* X, int cols) const {
    const int nv = ref.model().nv();
    const std::vector<int> lambda = dof_parents(ref.model());
    Eigen::Map<RowMajor> x(X, nv, cols);
    for (int i = nv - 1; i >= 0; --i)
      for (int j = lambda[i]; j >= 0; j = lambda[j]) x.row(j) -= H[i + nv * j] * x.row(i);
  }
  template <int COLS>
  void mass_solve_lower(const double* H, double* X, int cols) const {
    const int nv = ref.model().nv();
    const std::vector<int> lambda = dof_parents(ref.model());
    Eigen::Map<RowMajor> x(X, nv, cols);
    for (int i = 0; i < nv; ++i) x.row(i) /= H[i + nv * i];
    for (int i = 0; i < nv; ++i)
      for (int j = lambda[i]; j >= 0; j = lambda[j]) x.row(i) -= H[i + nv * j] * x.row(j);
  }
  // T = Z^T D^{-1} X and X -= Z DL along each contact's path, in the generated code's order.
  std::vector<std::vector<int>> contact_paths() const {
    std::vector<std::vector<int>> paths;
    for (int ci : contact_set().contacts) {
      const Contact& c = ref.model().contacts[ci];
      for (int r = 0; r < c.dim(); ++r) paths.push_back(path_dofs(ref.model(), ref.model().frames[c.frame].body));
    }
    return paths;
  }
  template <int COLS, int ZOFF>
  void project(const double* H, const double* X, double* T, int cols, int zoff) const {
    const int nv = ref.model().nv();
    const std::vector<std::vector<int>> paths = contact_paths();
    const Eigen::Map<const RowMajor> x(X, nv, cols);
    Eigen::Map<RowMajor> t(T, static_cast<Eigen::Index>(paths.size()), cols);
    t.setZero();
    for (std::size_t c = 0; c < paths.size(); ++c)
      for (int k : paths[c]) t.row(c) += (x(k, zoff + c) / H[k + nv * k]) * x.row(k);
  }
  template <int COLS, int ZOFF>
  void expand(double* X, const double* DL, int cols, int zoff) const {
    const int nv = ref.model().nv();
    const std::vector<std::vector<int>> paths = contact_paths();
    Eigen::Map<RowMajor> x(X, nv, cols);
    const Eigen::Map<const RowMajor> dl(DL, static_cast<Eigen::Index>(paths.size()), cols);
    for (int k = 0; k < nv; ++k)
      for (std::size_t c = 0; c < paths.size(); ++c)
        if (std::find(paths[c].begin(), paths[c].end(), k) != paths[c].end()) x.row(k) -= x(k, zoff + c) * dl.row(c);
  }
  const ContactSet& contact_set() const {
    for (const ContactSet& s : ref.model().contact_sets)
      if (s.name == set) return s;
    throw std::invalid_argument("no contact set " + set);
  }
  void contact_dynamics_factor(const double* q, const double* v, const double* tau, const double* gains,
                               const double* r, double* a, double* lambda, double* H) const {
    call("contact_dynamics_factor_" + set, {q, v, tau, gains, r}, {a, lambda, H});
  }
  void contact_jacobian(const double* q, double* J) const { call("contact_jacobian_" + set, {q}, {J}); }
  void contact_force_derivatives(const double* q, const double* lambda, double* d) const {
    call("contact_force_derivatives_" + set, {q, lambda}, {d});
  }
  void contact_acceleration_derivatives(const double* q, const double* v, const double* a, const double* gains,
                                        const double* r, double* dq, double* dv) const {
    call("contact_acceleration_derivatives_" + set, {q, v, a, gains, r}, {dq, dv});
  }
  void contact_velocity_derivatives(const double* q, const double* w, double* d) const {
    call("contact_velocity_derivatives_" + set, {q, w}, {d});
  }
  void impulse_dynamics(const double* q, const double* v, const double* e, double* v_plus, double* impulse) const {
    call("impulse_dynamics_" + set, {q, v, e}, {v_plus, impulse});
  }
};

}  // namespace

Reference::Reference(RobotModel model) : model_(std::move(model)), kernels_(straight_line_kernels(model_)) {
  for (std::size_t i = 0; i < kernels_.size(); ++i) index_[kernels_[i].name] = i;
  for (const CompositeDef& c : composite_kernels(model_)) composites_.insert(c.name);
}

bool Reference::has(const std::string& kernel) const {
  return index_.contains(kernel) || composites_.contains(kernel);
}

void Reference::evaluate(const std::string& kernel, const std::vector<const double*>& in,
                         const std::vector<double*>& out) const {
  if (auto it = index_.find(kernel); it != index_.end()) return kernels_[it->second].evaluate(in, out);
  if (!composites_.contains(kernel)) throw std::invalid_argument("no kernel named '" + kernel + "'");
  evaluate_composite(kernel, in, out);
}

void Reference::evaluate_composite(const std::string& kernel, const std::vector<const double*>& in,
                                   const std::vector<double*>& out) const {
  const RobotModel& m = model_;
  const int nv = m.nv(), base_q = m.free_flyer ? 7 : 0, base_v = m.base_dofs();
  if (kernel == "integrate") {
    if (m.free_flyer) lie::base_integrate(in[0], in[1], out[0]);
    for (int j = 0; j < m.nj(); ++j) out[0][base_q + j] = in[0][base_q + j] + in[1][base_v + j];
  } else if (kernel == "difference") {
    if (m.free_flyer) lie::base_difference(in[0], in[1], out[0]);
    for (int j = 0; j < m.nj(); ++j) out[0][base_v + j] = in[1][base_q + j] - in[0][base_q + j];
  } else if (kernel == "integrate_jacobians" || kernel == "difference_jacobians") {
    const bool integrate = kernel == "integrate_jacobians";
    Eigen::Map<Eigen::MatrixXd> d1(out[0], nv, nv), d2(out[1], nv, nv);
    d1.setZero(), d2.setZero();
    for (int i = base_v; i < nv; ++i) d1(i, i) = integrate ? 1.0 : -1.0, d2(i, i) = 1.0;
    if (m.free_flyer) {
      double b1[36], b2[36];
      (integrate ? lie::base_integrate_jacobians : lie::base_difference_jacobians)(in[0], in[1], b1, b2);
      d1.topLeftCorner<6, 6>() = Eigen::Map<Eigen::Matrix<double, 6, 6>>(b1);
      d2.topLeftCorner<6, 6>() = Eigen::Map<Eigen::Matrix<double, 6, 6>>(b2);
    }
  } else if (kernel == "forward_dynamics_derivatives") {
    const ReferenceLeaves leaves{*this, ""};
    (m.free_flyer ? support::forward_dynamics_derivatives<kDyn, true, ReferenceLeaves>
                  : support::forward_dynamics_derivatives<kDyn, false, ReferenceLeaves>)(
        leaves, nv, in[0], in[1], in[2], out[0], out[1], out[2], out[3]);
  } else {
    for (const ContactSet& s : m.contact_sets) {
      const ReferenceLeaves leaves{*this, s.name};
      const int nc = m.contact_dim(s);
      if (kernel == "contact_dynamics_derivatives_" + s.name)
        support::contact_dynamics_derivatives<kDyn, kDyn>(leaves, nv, nc, in[0], in[1], in[2], in[3], in[4], out[0],
                                                          out[1], out[2], out[3], out[4], out[5], out[6], out[7]);
      if (kernel == "impulse_dynamics_derivatives_" + s.name)
        support::impulse_dynamics_derivatives<kDyn, kDyn>(leaves, nv, nc, in[0], in[1], in[2], out[0], out[1], out[2],
                                                          out[3], out[4], out[5]);
    }
  }
}

}  // namespace codegen
