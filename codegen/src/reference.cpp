#include "codegen/reference.hpp"

#include <stdexcept>

#include "codegen/lie_group.hpp"
#include "codegen/support/composites.hpp"

namespace codegen {

namespace {
constexpr int kDyn = Eigen::Dynamic;
}

Reference::Reference(RobotModel model) : model_(std::move(model)), kernels_(straight_line_kernels(model_)) {
  for (std::size_t i = 0; i < kernels_.size(); ++i) index_[kernels_[i].name] = i;
}

bool Reference::has(const std::string& kernel) const {
  static const std::vector<std::string> composites{"integrate", "difference", "integrate_jacobians",
                                                   "difference_jacobians", "forward_dynamics_derivatives"};
  if (index_.contains(kernel)) return true;
  for (const auto& c : composites)
    if (kernel == c) return true;
  for (const ContactSet& s : model_.contact_sets)
    if (kernel == "contact_dynamics_derivatives_" + s.name || kernel == "impulse_dynamics_derivatives_" + s.name)
      return true;
  return false;
}

void Reference::evaluate(const std::string& kernel, const std::vector<const double*>& in,
                         const std::vector<double*>& out) const {
  if (auto it = index_.find(kernel); it != index_.end()) return kernels_[it->second].evaluate(in, out);
  if (!evaluate_composite(kernel, in, out)) throw std::invalid_argument("no kernel named '" + kernel + "'");
}

bool Reference::evaluate_composite(const std::string& kernel, const std::vector<const double*>& in,
                                   const std::vector<double*>& out) const {
  const RobotModel& m = model_;
  const int nv = m.nv(), base_q = m.free_flyer ? 7 : 0, base_v = m.base_dofs();

  if (kernel == "integrate") {
    if (m.free_flyer) lie::base_integrate(in[0], in[1], out[0]);
    for (int j = 0; j < m.nj(); ++j) out[0][base_q + j] = in[0][base_q + j] + in[1][base_v + j];
    return true;
  }
  if (kernel == "difference") {
    if (m.free_flyer) lie::base_difference(in[0], in[1], out[0]);
    for (int j = 0; j < m.nj(); ++j) out[0][base_v + j] = in[1][base_q + j] - in[0][base_q + j];
    return true;
  }
  if (kernel == "integrate_jacobians" || kernel == "difference_jacobians") {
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
    return true;
  }
  auto call = [this](const std::string& name, std::vector<const double*> i, std::vector<double*> o) {
    kernels_[index_.at(name)].evaluate(i, o);
  };
  if (kernel == "forward_dynamics_derivatives") {
    support::forward_dynamics_derivatives<kDyn>(
        nv, [&](auto q, auto v, auto tau, auto a, auto Minv) { call("forward_dynamics_minv", {q, v, tau}, {a, Minv}); },
        [&](auto q, auto v, auto a, auto dq, auto dv) { call("rnea_derivatives", {q, v, a}, {dq, dv}); }, in[0], in[1],
        in[2], out[0], out[1], out[2], out[3]);
    return true;
  }
  for (const ContactSet& s : m.contact_sets) {
    const int nc = m.contact_dim(s);
    if (kernel == "contact_dynamics_derivatives_" + s.name) {
      support::contact_dynamics_derivatives<kDyn, kDyn>(
          nv, nc,
          [&](auto q, auto v, auto tau, auto g, auto r, auto a, auto l, auto Mi, auto J, auto Y, auto Li) {
            call("contact_operators_" + s.name, {q, v, tau, g, r}, {a, l, Mi, J, Y, Li});
          },
          [&](auto q, auto v, auto a, auto l, auto g, auto r, auto r1q, auto r1v, auto r2q, auto r2v) {
            call("contact_residual_derivatives_" + s.name, {q, v, a, l, g, r}, {r1q, r1v, r2q, r2v});
          },
          in[0], in[1], in[2], in[3], in[4], out[0], out[1], out[2], out[3], out[4], out[5], out[6], out[7]);
      return true;
    }
    if (kernel == "impulse_dynamics_derivatives_" + s.name) {
      support::impulse_dynamics_derivatives<kDyn, kDyn>(
          nv, nc,
          [&](auto q, auto v, auto e, auto vp, auto imp, auto Mi, auto J, auto Y, auto Li) {
            call("impulse_operators_" + s.name, {q, v, e}, {vp, imp, Mi, J, Y, Li});
          },
          [&](auto q, auto v, auto vp, auto imp, auto e, auto r1q, auto r2q) {
            call("impulse_residual_derivatives_" + s.name, {q, v, vp, imp, e}, {r1q, r2q});
          },
          in[0], in[1], in[2], out[0], out[1], out[2], out[3], out[4], out[5]);
      return true;
    }
  }
  return false;
}

}  // namespace codegen
