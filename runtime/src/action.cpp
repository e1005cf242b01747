#include "runtime/action.hpp"

#include <cassert>
#include <limits>
#include <stdexcept>

namespace runtime {

ActionData::ActionData(int nx, int ndx, int nu_max)
    : xnext(VectorXd::Zero(nx)),
      nx_(nx),
      ndx_(ndx),
      nu_max_(nu_max),
      nu_(nu_max),
      fxu_(VectorXd::Zero(ndx * (ndx + nu_max))),
      lz_(VectorXd::Zero(ndx + nu_max)),
      lzz_(VectorXd::Zero((ndx + nu_max) * (ndx + nu_max))),
      d_(VectorXd::Zero((ndx / 2) * (ndx + nu_max) + 1)),
      aq_(VectorXd::Zero((ndx / 2) * (ndx / 2) + 1)),
      aw_(VectorXd::Zero((ndx / 2) * (ndx / 2) + 1)) {
  if (nx <= 0 || ndx <= 0 || nu_max < 0) throw std::invalid_argument("ActionData: bad dimensions");
}

void ActionData::setNu(int nu) {
  assert(nu >= 0 && nu <= nu_max_);
  nu_ = nu;
}

void ActionData::expandStructure() {
  const int nv = ndx_ / 2;
  auto F = Fxu();
  const auto Dm = D();
  F.bottomRows(nv) = Dm;
  // top rows: [Jq, 0, 0] + dt Jw D
  F.topRows(nv) = dt * Dm;
  if (nb > 0) F.topRows(nb) = dt * Aw() * Dm.topRows(nb);
  F.topLeftCorner(nv, nv).diagonal().array() += 1.0;
  if (nb > 0) F.topLeftCorner(nb, nb) += Aq() - MatrixXd::Identity(nb, nb);
}

ActionModel::ActionModel(std::shared_ptr<const StateSpace> state, int nu)
    : state_(std::move(state)), nu_(nu) {
  if (!state_) throw std::invalid_argument("ActionModel: null state");
  if (nu < 0) throw std::invalid_argument("ActionModel: nu < 0");
  u_lb_ = VectorXd::Constant(nu, -std::numeric_limits<double>::infinity());
  u_ub_ = VectorXd::Constant(nu, std::numeric_limits<double>::infinity());
}

std::unique_ptr<ActionData> ActionModel::createData(int nu_max) const {
  if (nu_max < nu_) throw std::invalid_argument("ActionModel::createData: nu_max < nu");
  return std::make_unique<ActionData>(nx(), ndx(), nu_max);
}

bool ActionModel::checkData(const ActionData& d) const {
  return d.nx() == nx() && d.ndx() == ndx() && d.nuMax() >= nu_;
}

void ActionModel::setControlLimits(const VectorXd& lower, const VectorXd& upper) {
  if (lower.size() != nu_ || upper.size() != nu_ || (lower.array() > upper.array()).any())
    throw std::invalid_argument("ActionModel::setControlLimits: bad limits");
  u_lb_ = lower;
  u_ub_ = upper;
  has_limits_ = true;
}

}  // namespace runtime
