#include "runtime/lq.hpp"

#include <stdexcept>

#include "runtime/state.hpp"

namespace runtime {

ActionModelLQ::ActionModelLQ(const MatrixXd& A, const MatrixXd& B, const VectorXd& c, const MatrixXd& Q,
                             const MatrixXd& R, const MatrixXd& N, const VectorXd& q, const VectorXd& r)
    : ActionModel(std::make_shared<StateEuclidean>(static_cast<int>(A.rows())), static_cast<int>(B.cols())),
      A_(A), B_(B), c_(c), Q_(Q), R_(R), N_(N), q_(q), r_(r) {
  const auto n = A.rows(), m = B.cols();
  if (A.cols() != n || B.rows() != n || c.size() != n || Q.rows() != n || Q.cols() != n || R.rows() != m ||
      R.cols() != m || N.rows() != n || N.cols() != m || q.size() != n || r.size() != m)
    throw std::invalid_argument("ActionModelLQ: inconsistent dimensions");
}

ActionModelLQ::ActionModelLQ(const MatrixXd& Q, const VectorXd& q)
    : ActionModel(std::make_shared<StateEuclidean>(static_cast<int>(Q.rows())), 0),
      A_(MatrixXd::Identity(Q.rows(), Q.rows())),
      B_(Q.rows(), 0),
      c_(VectorXd::Zero(Q.rows())),
      Q_(Q),
      R_(0, 0),
      N_(Q.rows(), 0),
      q_(q),
      r_(0) {
  if (Q.cols() != Q.rows() || q.size() != Q.rows()) throw std::invalid_argument("ActionModelLQ: inconsistent dimensions");
}

void ActionModelLQ::calc(ActionData& d, ConstVecRef x, ConstVecRef u) const {
  // calc must leave the derivative fields alone: the quadratic forms are summed column by column.
  d.xnext = c_;
  d.xnext.noalias() += A_ * x;
  double cost = 0;
  for (Eigen::Index j = 0; j < x.size(); ++j) cost += x[j] * (0.5 * Q_.col(j).dot(x) + q_[j]);
  if (nu() > 0) {
    for (Eigen::Index j = 0; j < u.size(); ++j)
      cost += u[j] * (0.5 * R_.col(j).dot(u) + N_.col(j).dot(x) + r_[j]);
    d.xnext.noalias() += B_ * u;
  }
  d.cost = cost;
}

void ActionModelLQ::calcDiff(ActionData& d, ConstVecRef x, ConstVecRef u) const {
  d.Fx() = A_;
  d.Lxx() = Q_;
  auto Lx = d.Lx();
  Lx = q_;
  Lx.noalias() += Q_ * x;
  if (nu() > 0) {
    d.Fu() = B_;
    d.Luu() = R_;
    d.Lxu() = N_;
    Lx.noalias() += N_ * u;
    auto Lu = d.Lu();
    Lu = r_;
    Lu.noalias() += R_ * u;
    Lu.noalias() += N_.transpose() * x;
  }
}

}  // namespace runtime
