#include "mpc/quasi_static.hpp"

#include <Eigen/Dense>

namespace mpc {

Eigen::VectorXd quasiStaticTorques(const runtime::RobotBinding& robot, const runtime::ContactSetBinding* set,
                                   void (*gravity)(const double* q, double* g), const Eigen::VectorXd& q) {
  const int nv = robot.nv, nb = robot.nb(), nu = robot.nu;
  Eigen::VectorXd g(nv);
  gravity(q.data(), g.data());
  if (set == nullptr || set->nc == 0 || nb == 0) return g.tail(nu);
  Eigen::MatrixXd J(set->nc, nv);
  set->jacobian(q.data(), J.data());
  // Weighted least-norm lambda with J_b^T lambda = g_b: min lambda^T W lambda gives
  // lambda = W^-1 J_b (J_b^T W^-1 J_b)^-1 g_b. Point contacts (a hand touching a table) weigh
  // kPointContactWeight times more than surfaces, so the feet carry the robot and the hand only touches.
  Eigen::VectorXd w_inv(set->nc);
  int row = 0;
  for (const auto& c : set->contacts) {
    w_inv.segment(row, c.dim).setConstant(c.dim == 3 ? 1.0 / kPointContactWeight : 1.0);
    row += c.dim;
  }
  const Eigen::MatrixXd WJb = w_inv.asDiagonal() * J.leftCols(nb);            // (nc x nb)
  const Eigen::MatrixXd S = J.leftCols(nb).transpose() * WJb;                  // (nb x nb)
  const Eigen::VectorXd lambda = WJb * S.completeOrthogonalDecomposition().solve(g.head(nb));
  return g.tail(nu) - J.rightCols(nu).transpose() * lambda;
}

}  // namespace mpc
