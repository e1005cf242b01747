#include "sim/policy_follower.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "sim/talos_model.hpp"

namespace sim::talos {

PolicyFollower::PolicyFollower(std::vector<fb::JointLimits> limits)
    : limits_(std::move(limits)),
      q_ref_(Eigen::VectorXd::Zero(nq)), v_ref_(Eigen::VectorXd::Zero(nv)), dq_(Eigen::VectorXd::Zero(nv)),
      dx_(Eigen::VectorXd::Zero(2 * nv)), u_(Eigen::VectorXd::Zero(nj)), tmp_q_(Eigen::VectorXd::Zero(nq)) {
  if (int(limits_.size()) != nj)
    throw std::invalid_argument("PolicyFollower: " + std::to_string(limits_.size()) + " joint limits for " +
                                std::to_string(nj) + " joints");
}

bool PolicyFollower::evaluate(const runtime::io::Policy& p, double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                              std::span<fb::Setpoint> out) noexcept {
  const int n = p.n_knots;
  if (n <= 0) return false;
  // Knot at or before t (the first one before the plan starts, the last one after it ends).
  int k = 0;
  while (k + 1 < n && p.t[k + 1] <= t) ++k;
  double s = 0.0;
  if (k + 1 < n && t > p.t[k]) s = std::min(1.0, (t - p.t[k]) / (p.t[k + 1] - p.t[k]));
  // x*(t): q*_k (+) s (q*_k+1 (-) q*_k), v* linear.
  if (s > 0.0) {
    robots::talos::difference(p.q.col(k).data(), p.q.col(k + 1).data(), dq_.data());
    dq_ *= s;
    robots::talos::integrate(p.q.col(k).data(), dq_.data(), q_ref_.data());
    v_ref_ = (1.0 - s) * p.v.col(k) + s * p.v.col(k + 1);
  } else {
    q_ref_ = p.q.col(k);
    v_ref_ = p.v.col(k);
  }
  robots::talos::difference(q_ref_.data(), q.data(), dq_.data());  // q (-) q*
  dx_.head(nv) = dq_;
  dx_.tail(nv) = v - v_ref_;
  u_.noalias() = p.K[size_t(k)] * dx_;
  u_ += p.u.col(k);
  for (int j = 0; j < nj; ++j)
    out[size_t(j)] = fb::split_feedback(limits_[size_t(j)], float(u_[j]), float(q_ref_[7 + j]), float(v_ref_[6 + j]),
                                        float(-p.K[size_t(k)](j, 6 + j)), float(-p.K[size_t(k)](j, nv + 6 + j)),
                                        float(q[7 + j]), float(v[6 + j]));
  return true;
}

}  // namespace sim::talos
