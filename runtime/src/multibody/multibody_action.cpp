#include "runtime/multibody/multibody_action.hpp"

#include <algorithm>
#include <stdexcept>

namespace runtime {

namespace {
int largestContactSet(const RobotBinding& r) {
  int n = 0;
  for (const auto& s : r.contact_sets) n = std::max(n, s.nc);
  return n;
}
}  // namespace

MultibodyActionData::MultibodyActionData(const RobotBinding& robot, int nx, int ndx, int nu_max)
    : ActionData(nx, ndx, nu_max), mb(robot, largestContactSet(robot)), costs(ndx, nu_max) {
  const int nv = robot.nv;
  v_plus = VectorXd::Zero(nv);
  dq_step = VectorXd::Zero(nv);
  q_next = VectorXd::Zero(robot.nq);
}

MultibodyActionModel::MultibodyActionModel(std::shared_ptr<const StateMultibody> state,
                                           std::shared_ptr<const RobotBinding> robot, int nu,
                                           std::shared_ptr<CostStack> costs)
    : ActionModel(state, nu), mstate_(std::move(state)), robot_(std::move(robot)), costs_(std::move(costs)) {
  if (!robot_) throw std::invalid_argument("MultibodyActionModel: null robot binding");
  if (!costs_) throw std::invalid_argument("MultibodyActionModel: null cost stack");
  if (mstate_->nq() != robot_->nq || mstate_->nv() != robot_->nv)
    throw std::invalid_argument("MultibodyActionModel: state and robot '" + robot_->name + "' dimensions differ");
  if (costs_->ndx() != ndx() || costs_->nu() != nu)
    throw std::invalid_argument("MultibodyActionModel: cost stack built for ndx " + std::to_string(costs_->ndx()) +
                                ", nu " + std::to_string(costs_->nu()) + "; the model has ndx " +
                                std::to_string(ndx()) + ", nu " + std::to_string(nu));
  needs_ = costs_->needs();
  for (int f = 0; f < 32; ++f)
    if (((needs_.frames | needs_.jacobians_in_calc) >> f & 1u) && f >= robot_->nFrames())
      throw std::invalid_argument("MultibodyActionModel: a cost uses frame " + std::to_string(f) + ", robot '" +
                                  robot_->name + "' has " + std::to_string(robot_->nFrames()));
}

std::unique_ptr<ActionData> MultibodyActionModel::createData(int nu_max) const {
  if (nu_max < nu()) throw std::invalid_argument("MultibodyActionModel::createData: nu_max < nu");
  return std::make_unique<MultibodyActionData>(*robot_, nx(), ndx(), nu_max);
}

bool MultibodyActionModel::checkData(const ActionData& d) const {
  const auto* md = dynamic_cast<const MultibodyActionData*>(&d);
  return md && md->nx() == nx() && md->ndx() == ndx() && md->nuMax() >= nu() && md->mb.robot == robot_.get() &&
         costs_->fits(md->costs);
}

void MultibodyActionModel::kinematics(MultibodyData& mb, const double* q, bool diff) const {
  const RobotBinding& r = *robot_;
  const std::uint32_t in_calc = needs_.jacobians_in_calc;
  if (!diff) {
    if (needs_.frames | in_calc) r.frame_placements(q, mb.placements.data());
    if (needs_.com) r.center_of_mass(q, mb.com.data(), mb.jcom.data());
    for (int f = 0; in_calc >> f; ++f)
      if (in_calc >> f & 1u) r.frames[f].jacobian_local(q, mb.jac_local.data() + 6 * r.nv * f);
    return;
  }
  const std::uint32_t rest = needs_.frames & ~in_calc;
  for (int f = 0; rest >> f; ++f)
    if (rest >> f & 1u) r.frames[f].jacobian_local(q, mb.jac_local.data() + 6 * r.nv * f);
}

void MultibodyActionModel::evaluateCostDerivatives(MultibodyActionData& d, ConstVecRef x, ConstVecRef u,
                                                   double scale) const {
  auto Lz = d.Lz();
  auto Lzz = d.Lzz();
  const int nv = d.mb.nv, nu = d.nu();
  const int start[3] = {0, nv, 2 * nv}, size[3] = {nv, nv, nu};
  // Block (i, j), i <= j, of z = (dq, dv, du) is LzzBlock bit i * 3 + j - i (i + 1) / 2.
  auto forEachBlock = [&](unsigned blocks, auto&& f) {
    for (int i = 0, bit = 1; i < 3; ++i)
      for (int j = i; j < 3; ++j, bit <<= 1)
        if (blocks & bit) f(i, j, static_cast<unsigned>(bit), Lzz.block(start[i], start[j], size[i], size[j]));
  };
  const unsigned blocks = costs_->lzzBlocks(), dense = costs_->lzzDenseBlocks();
  const bool same_layout = d.lzz_nu == nu;
  const unsigned stale = same_layout ? d.lzz_blocks : kAllLzzBlocks;
  const unsigned stale_dense = same_layout ? d.lzz_dense_blocks : kAllLzzBlocks;
  // Zeroed with the transposed block where it is read (Lxx, Luu; Lux never is); a diagonal block
  // that neither this stack nor the previous one fills off its diagonal needs its diagonal only.
  forEachBlock(blocks | stale, [&](int i, int j, unsigned bit, auto B) {
    if (!((dense | stale_dense) & bit)) {
      B.diagonal().setZero();
      return;
    }
    B.setZero();
    if (i != j && j < 2) Lzz.block(start[j], start[i], size[j], size[i]).setZero();
  });
  d.lzz_blocks = blocks;
  d.lzz_dense_blocks = dense;
  d.lzz_nu = nu;
  Lz.setZero();
  costs_->calcDiff(d.costs, d.mb, x, u, scale, Lz, Lzz);
  // full symmetric Lxx and Luu (the solver reads the upper triangle, checks read all of it)
  forEachBlock(dense, [&](int i, int j, unsigned, auto B) {
    if (i == j) {
      for (Eigen::Index c = 0; c < B.cols(); ++c)
        for (Eigen::Index r = c + 1; r < B.rows(); ++r) B(r, c) = B(c, r);
    } else if (j < 2) {
      Lzz.block(start[j], start[i], size[j], size[i]) = B.transpose();
    }
  });
}

}  // namespace runtime
