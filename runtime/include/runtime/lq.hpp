#pragma once
// Linear-quadratic action model on a Euclidean state (tests, benchmarks):
//   x+ = A x + B u + c
//   l(x, u) = 0.5 x^T Q x + 0.5 u^T R u + x^T N u + q^T x + r^T u
// With nu = 0 it is a terminal model l(x) = 0.5 x^T Q x + q^T x.
#include <memory>

#include "runtime/action.hpp"

namespace runtime {

class ActionModelLQ final : public ActionModel {
 public:
  /// A (n x n), B (n x nu), c (n), Q (n x n), R (nu x nu), N (n x nu), q (n), r (nu).
  ActionModelLQ(const MatrixXd& A, const MatrixXd& B, const VectorXd& c, const MatrixXd& Q, const MatrixXd& R,
                const MatrixXd& N, const VectorXd& q, const VectorXd& r);
  /// Terminal: l(x) = 0.5 x^T Q x + q^T x.
  ActionModelLQ(const MatrixXd& Q, const VectorXd& q);

  void calc(ActionData& d, ConstVecRef x, ConstVecRef u) const override;
  void calcDiff(ActionData& d, ConstVecRef x, ConstVecRef u) const override;

  const MatrixXd& A() const { return A_; }
  const MatrixXd& B() const { return B_; }
  const VectorXd& c() const { return c_; }
  const MatrixXd& Q() const { return Q_; }
  const MatrixXd& R() const { return R_; }
  const MatrixXd& N() const { return N_; }
  const VectorXd& q() const { return q_; }
  const VectorXd& r() const { return r_; }

 private:
  MatrixXd A_, B_;
  VectorXd c_;
  MatrixXd Q_, R_, N_;
  VectorXd q_, r_;
};

}  // namespace runtime
