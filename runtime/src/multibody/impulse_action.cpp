#include <stdexcept>

#include "runtime/multibody/multibody_action.hpp"

namespace runtime {

ImpulseActionModel::ImpulseActionModel(std::shared_ptr<const StateMultibody> state,
                                       std::shared_ptr<const RobotBinding> robot, const std::string& contact_set,
                                       std::shared_ptr<CostStack> costs, double restitution)
    : MultibodyActionModel(std::move(state), robot, 0, std::move(costs)), set_(nullptr), restitution_(restitution) {
  set_ = robot_->contactSet(contact_set);
  if (!set_) throw std::invalid_argument("ImpulseActionModel: robot '" + robot_->name + "' has no contact set '" + contact_set + "'");
  if (!(restitution >= 0 && restitution <= 1)) throw std::invalid_argument("ImpulseActionModel: restitution outside [0, 1]");
}

namespace {
void bindImpulse(MultibodyData& mb, const ContactSetBinding* set) {
  mb.contacts = set;
  mb.nc = set->nc;
  mb.impulse = true;
  mb.tau.setZero();
}

// The structured form of a node whose q does not move (dt = 0, Aq = Aw = I): only D, the
// derivatives of the next v, is left to the caller.
void setJumpStructure(ActionData& d, int nb) {
  d.structured = true;
  d.dt = 0.0;
  d.nb = nb;
  if (nb > 0) {
    d.Aq().setIdentity();
    d.Aw().setIdentity();
  }
}
}  // namespace

void ImpulseActionModel::calc(ActionData& data, ConstVecRef x, ConstVecRef u) const {
  auto& d = static_cast<MultibodyActionData&>(data);
  MultibodyData& mb = d.mb;
  const int nq = mb.nq, nv = mb.nv;
  bindImpulse(mb, set_);
  // q+ = q, v+ = v + M^-1 J^T Lambda with J v+ = -r J v
  set_->impulse(x.data(), x.data() + nq, &restitution_, mb.a.data(), mb.lambda.data());
  d.xnext.head(nq) = x.head(nq);
  d.xnext.tail(nv) = mb.a;
  kinematics(mb, x.data(), false);
  d.cost = costs_->calc(d.costs, mb, x, u);
}

void ImpulseActionModel::calcDiff(ActionData& data, ConstVecRef x, ConstVecRef u) const {
  auto& d = static_cast<MultibodyActionData&>(data);
  MultibodyData& mb = d.mb;
  const int nq = mb.nq, nv = mb.nv, nb = robot_->nb();
  bindImpulse(mb, set_);
  // [Fx] = [[I, 0], [dv+/dq, dv+/dv]]: the structured form with dt = 0 and Aq = I, D = [dv+/dq, dv+/dv]
  // written by the kernel in place (D is nv x 2 nv, column-major)
  double* D = d.D().data();
  set_->impulse_derivatives(x.data(), x.data() + nq, &restitution_, mb.a.data(), mb.lambda.data(), D, D + nv * nv,
                            mb.dl_dq.data(), mb.dl_dv.data());
  setJumpStructure(d, nb);
  kinematics(mb, x.data(), true);
  evaluateCostDerivatives(d, x, u, 1.0);
}

TerminalActionModel::TerminalActionModel(std::shared_ptr<const StateMultibody> state,
                                         std::shared_ptr<const RobotBinding> robot, std::shared_ptr<CostStack> costs)
    : MultibodyActionModel(std::move(state), std::move(robot), 0, std::move(costs)) {}

void TerminalActionModel::calc(ActionData& data, ConstVecRef x, ConstVecRef u) const {
  auto& d = static_cast<MultibodyActionData&>(data);
  d.mb.contacts = nullptr;
  d.mb.nc = 0;
  d.mb.tau.setZero();
  d.xnext = x;
  kinematics(d.mb, x.data(), false);
  d.cost = costs_->calc(d.costs, d.mb, x, u);
}

void TerminalActionModel::calcDiff(ActionData& data, ConstVecRef x, ConstVecRef u) const {
  auto& d = static_cast<MultibodyActionData&>(data);
  const int nv = d.mb.nv, nb = robot_->nb();
  auto D = d.D();  // xnext = x
  D.setZero();
  D.rightCols(nv).diagonal().setOnes();
  setJumpStructure(d, nb);
  kinematics(d.mb, x.data(), true);
  evaluateCostDerivatives(d, x, u, 1.0);
}

}  // namespace runtime
