#include <stdexcept>

#include "runtime/multibody/multibody_action.hpp"

namespace runtime {

ContactActionModel::ContactActionModel(std::shared_ptr<const StateMultibody> state,
                                       std::shared_ptr<const RobotBinding> robot, const std::string& contact_set,
                                       std::shared_ptr<CostStack> costs, double dt, const Eigen::Vector2d& gains,
                                       const VectorXd& contact_ref, Integrator integrator)
    : MultibodyActionModel(std::move(state), robot, robot ? robot->nu : 0, std::move(costs)),
      set_(nullptr),
      dt_(dt),
      gains_(gains),
      integrator_(integrator) {
  if (!contact_set.empty()) {
    set_ = robot_->contactSet(contact_set);
    if (!set_) throw std::invalid_argument("ContactActionModel: robot '" + robot_->name + "' has no contact set '" + contact_set + "'");
  }
  if (!(dt > 0)) throw std::invalid_argument("ContactActionModel: dt must be positive");
  if (robot_->nv > 64) throw std::invalid_argument("ContactActionModel: nv above 64");
  if (integrator == Integrator::RK4 && set_ && set_->nc > kRk4MaxContactRows)
    throw std::invalid_argument("ContactActionModel: RK4 on contact set '" + set_->name + "' of " +
                                std::to_string(set_->nc) + " rows, above " + std::to_string(kRk4MaxContactRows));
  setContactReference(contact_ref);
}

void ContactActionModel::setContactReference(ConstVecRef ref) {
  const int n = set_ ? set_->n_ref : 0;
  if (ref.size() != n)
    throw std::invalid_argument("ContactActionModel::setContactReference: " + std::to_string(ref.size()) +
                                " values, contact set '" + (set_ ? set_->name : std::string("(none)")) + "' needs " +
                                std::to_string(n));
  ref_ = ref;
}

void ContactActionModel::setGains(const Eigen::Vector2d& gains) { gains_ = gains; }

void ContactActionModel::setTorqueLimits(double scale) {
  setControlLimits(-scale * robot_->effort_limit, scale * robot_->effort_limit);
}

ContactActionModel::DynamicsOut ContactActionModel::into(MultibodyData& mb, double* da_dx) {
  return {mb.a.data(), mb.lambda.data(), da_dx, mb.da_dtau.data(), mb.dl_dq.data(), mb.dl_dv.data(), mb.dl_dtau.data()};
}

void ContactActionModel::dynamics(const double* q, const double* v, const double* tau, const DynamicsOut& o) const {
  const RobotBinding& r = *robot_;
  const int nv = r.nv;
  if (!set_) {
    if (o.da_dx)
      r.forward_dynamics_derivatives(q, v, tau, o.a, o.da_dx, o.da_dx + nv * nv, o.da_dtau);
    else
      r.forward_dynamics(q, v, tau, o.a);
    return;
  }
  if (o.da_dx)
    set_->dynamics_derivatives(q, v, tau, gains_.data(), ref_.data(), o.a, o.lambda, o.da_dx, o.da_dx + nv * nv,
                               o.da_dtau, o.dl_dq, o.dl_dv, o.dl_dtau);
  else
    set_->dynamics(q, v, tau, gains_.data(), ref_.data(), o.a, o.lambda);
}

namespace {
void bindInputs(MultibodyData& mb, const ContactSetBinding* set, ConstVecRef u, int nb) {
  mb.contacts = set;
  mb.nc = set ? set->nc : 0;
  mb.impulse = false;
  mb.tau.head(nb).setZero();
  mb.tau.tail(mb.nu) = u;
}
}  // namespace

void ContactActionModel::calc(ActionData& data, ConstVecRef x, ConstVecRef u) const {
  auto& d = static_cast<MultibodyActionData&>(data);
  MultibodyData& mb = d.mb;
  const int nq = mb.nq, nv = mb.nv;
  bindInputs(mb, set_, u, robot_->nb());
  if (integrator_ == Integrator::RK4) {
    calcRK4(d, x, false);
  } else {
    const double* q = x.data();
    dynamics(q, q + nq, mb.tau.data(), into(mb, nullptr));
    // semi-implicit Euler: v+ = v + dt a, q+ = q (+) dt v+
    d.v_plus = x.tail(nv) + dt_ * mb.a;
    d.dq_step = dt_ * d.v_plus;
    robot_->configuration.integrate(q, d.dq_step.data(), d.xnext.data());
    d.xnext.tail(nv) = d.v_plus;
  }
  kinematics(mb, x.data(), false);
  d.cost = dt_ * costs_->calc(d.costs, mb, x, u);
}

void ContactActionModel::calcDiff(ActionData& data, ConstVecRef x, ConstVecRef u) const {
  auto& d = static_cast<MultibodyActionData&>(data);
  MultibodyData& mb = d.mb;
  const int nq = mb.nq, nv = mb.nv, nb = robot_->nb(), nu = mb.nu;
  bindInputs(mb, set_, u, nb);
  if (integrator_ == Integrator::RK4) {
    calcRK4(d, x, true);
  } else {
    const double* q = x.data();
    // D = d v+ / d(dq, dv, du) = [dt da/dq, I + dt da/dv, dt da/dtau S^T], the kernel writing
    // [da/dq, da/dv] into D's first 2 nv columns (contiguous) and scaled there
    auto D = d.D();
    dynamics(q, q + nq, mb.tau.data(), into(mb, D.data()));
    D.leftCols(2 * nv) *= dt_;
    D.middleCols(nv, nv).diagonal().array() += 1.0;
    D.rightCols(nu) = dt_ * ConstMatMap(mb.da_dtau.data() + nb * nv, nv, nu);
    // integrator blocks at (q, dt v+): identity outside the free-flyer block
    d.v_plus = x.tail(nv) + dt_ * mb.a;
    d.dq_step = dt_ * d.v_plus;
    // into stack buffers (hot in cache, unlike the node's data) since only the nb x nb blocks are kept
    double Jq[64 * 64], Jw[64 * 64];
    robot_->configuration.integrate_jacobians(q, d.dq_step.data(), Jq, Jw);
    d.structured = true;
    d.dt = dt_;
    d.nb = nb;
    if (nb > 0) {
      d.Aq() = ConstMatMap(Jq, nv, nv).topLeftCorner(nb, nb);
      d.Aw() = ConstMatMap(Jw, nv, nv).topLeftCorner(nb, nb);
    }
  }
  kinematics(mb, x.data(), true);
  evaluateCostDerivatives(d, x, u, dt_);
}

}  // namespace runtime
