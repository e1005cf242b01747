#pragma once
// Shared set-up of the TALOS multibody tests: binding, state, random states around half_sitting,
// contact references at the current foot placements, a cost stack holding every residual type.
#include <random>
#include <string>

#include "runtime/multibody/multibody_action.hpp"
#include "runtime/multibody/residual_visual.hpp"
#include "runtime/multibody/residuals_contact.hpp"
#include "runtime/multibody/residuals_frame.hpp"
#include "runtime/multibody/residuals_state.hpp"
#include "runtime/talos/talos_binding.hpp"

#ifndef TALOS_SRDF
#error "TALOS_SRDF (path of talos.srdf) must be defined by the build"
#endif

namespace rt_talos {

using namespace runtime;

struct Talos {
  std::shared_ptr<const RobotBinding> robot = talos::makeBinding();
  std::shared_ptr<const StateMultibody> state = talos::makeState();
  VectorXd q0 = talos::halfSitting(TALOS_SRDF);
  int nq() const { return robot->nq; }
  int nv() const { return robot->nv; }
  int nu() const { return robot->nu; }
  int frame(const std::string& n) const { return robot->frameIndex(n); }

  VectorXd x0() const {
    VectorXd x = VectorXd::Zero(nq() + nv());
    x.head(nq()) = q0;
    return x;
  }
  /// half_sitting (+) noise: joint and base perturbations of `scale`, velocities of `vscale`.
  VectorXd randomState(std::mt19937& g, double scale = 0.2, double vscale = 0.5) const {
    std::normal_distribution<double> n;
    VectorXd dx(2 * nv()), x(nq() + nv());
    for (int i = 0; i < 2 * nv(); ++i) dx[i] = (i < nv() ? scale : vscale) * n(g);
    state->integrate(x0(), dx, x);
    return x;
  }
  VectorXd randomControl(std::mt19937& g, double scale = 10.0) const {
    std::normal_distribution<double> n;
    VectorXd u(nu());
    for (int i = 0; i < nu(); ++i) u[i] = scale * n(g);
    return u;
  }
  /// The contact references of `set` at configuration q: each contact's current placement.
  VectorXd contactRef(const std::string& set, const VectorXd& q) const {
    const ContactSetBinding* s = robot->contactSet(set);
    if (!s) return VectorXd();
    VectorXd X(12 * robot->nFrames()), ref(s->n_ref);
    robot->frame_placements(q.data(), X.data());
    int k = 0;
    for (const auto& c : s->contacts) {
      const int n = c.dim == 6 ? 12 : 3;
      ref.segment(k, n) = X.segment(12 * c.frame, n);
      k += n;
    }
    return ref;
  }
};

}  // namespace rt_talos
