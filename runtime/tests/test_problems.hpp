#pragma once
// Problems shared by the runtime tests and bench_solver: a random LQ problem with its textbook
// Riccati solution, a pendulum on S^1 x R (nx = 3, ndx = 2) to exercise a non-Euclidean state, and
// affine dynamics with the semi-implicit Euler structure.
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include <Eigen/Dense>

#include "runtime/action.hpp"
#include "runtime/fddp.hpp"
#include "runtime/lq.hpp"
#include "runtime/problem.hpp"
#include "runtime/state.hpp"

namespace rt_test {

using runtime::MatrixXd;
using runtime::VectorXd;

struct LQProblem {
  int n = 0, m = 0, T = 0;
  MatrixXd A, B, Q, R, N, Qf;
  VectorXd c, q, r, qf, x0;
  std::shared_ptr<runtime::ShootingProblem> problem;
  std::shared_ptr<runtime::ActionModelLQ> running, terminal;
};

inline MatrixXd randn(std::mt19937& g, int r, int c) {
  std::normal_distribution<double> nd(0.0, 1.0);
  MatrixXd M(r, c);
  for (int j = 0; j < c; ++j)
    for (int i = 0; i < r; ++i) M(i, j) = nd(g);
  return M;
}

/// Random stable A (spectral norm 0.95), random B, c; a joint SPD cost [[Q, N], [N^T, R]].
inline LQProblem makeLQ(int n, int m, int T, unsigned seed = 7) {
  std::mt19937 g(seed);
  LQProblem p;
  p.n = n;
  p.m = m;
  p.T = T;
  MatrixXd A0 = randn(g, n, n);
  p.A = 0.95 * A0 / A0.jacobiSvd().singularValues()(0);
  p.B = randn(g, n, m) / std::sqrt(double(n));
  p.c = 0.1 * randn(g, n, 1);
  MatrixXd W = randn(g, n + m, n + m) / std::sqrt(double(n + m));
  MatrixXd H = W * W.transpose() + 0.5 * MatrixXd::Identity(n + m, n + m);
  p.Q = H.topLeftCorner(n, n);
  p.R = H.bottomRightCorner(m, m);
  p.N = H.topRightCorner(n, m);
  p.q = randn(g, n, 1);
  p.r = randn(g, m, 1);
  MatrixXd Wf = randn(g, n, n) / std::sqrt(double(n));
  p.Qf = Wf * Wf.transpose() + MatrixXd::Identity(n, n);
  p.qf = randn(g, n, 1);
  p.x0 = randn(g, n, 1);
  p.running = std::make_shared<runtime::ActionModelLQ>(p.A, p.B, p.c, p.Q, p.R, p.N, p.q, p.r);
  p.terminal = std::make_shared<runtime::ActionModelLQ>(p.Qf, p.qf);
  std::vector<std::shared_ptr<const runtime::ActionModel>> nodes(T, p.running);
  p.problem = std::make_shared<runtime::ShootingProblem>(p.x0, nodes, p.terminal);
  return p;
}

/// Textbook discrete-time LQR with affine terms, V_t(x) = 0.5 x^T P x + p^T x + const:
///   Quu = R + B^T P B, Qux = N^T + B^T P A, Qu = r + B^T (P c + p),
///   u = K x + k with K = -Quu^-1 Qux, k = -Quu^-1 Qu,
///   P <- Q + A^T P A + Qux^T K,  p <- q + A^T (P c + p) + Qux^T k;
/// then the closed loop forward from x0.
/// With per-node control blocks B_t, R_t, N_t, r_t (a node may have no control at all).
inline void riccati(const LQProblem& p, const std::vector<MatrixXd>& B, const std::vector<MatrixXd>& R,
                    const std::vector<MatrixXd>& N, const std::vector<VectorXd>& r, std::vector<VectorXd>& xs,
                    std::vector<VectorXd>& us, std::vector<MatrixXd>* Ks = nullptr) {
  std::vector<MatrixXd> K(p.T);
  std::vector<VectorXd> k(p.T);
  MatrixXd P = p.Qf;
  VectorXd pv = p.qf;
  for (int t = p.T - 1; t >= 0; --t) {
    const VectorXd s = P * p.c + pv;
    const int m = static_cast<int>(B[t].cols());
    MatrixXd Pn = p.Q + p.A.transpose() * P * p.A;
    VectorXd pn = p.q + p.A.transpose() * s;
    K[t] = MatrixXd::Zero(m, p.n);
    k[t] = VectorXd::Zero(m);
    if (m > 0) {
      const MatrixXd Quu = R[t] + B[t].transpose() * P * B[t];
      const MatrixXd Qux = N[t].transpose() + B[t].transpose() * P * p.A;
      const VectorXd Qu = r[t] + B[t].transpose() * s;
      const Eigen::LDLT<MatrixXd> ldlt(Quu);
      K[t] = -ldlt.solve(Qux);
      k[t] = -ldlt.solve(Qu);
      Pn += Qux.transpose() * K[t];
      pn += Qux.transpose() * k[t];
    }
    P = 0.5 * (Pn + Pn.transpose());
    pv = pn;
  }
  xs.assign(p.T + 1, VectorXd());
  us.assign(p.T, VectorXd());
  xs[0] = p.x0;
  for (int t = 0; t < p.T; ++t) {
    us[t] = K[t] * xs[t] + k[t];
    xs[t + 1] = p.A * xs[t] + B[t] * us[t] + p.c;
  }
  if (Ks) *Ks = K;
}

inline void riccati(const LQProblem& p, std::vector<VectorXd>& xs, std::vector<VectorXd>& us,
                    std::vector<MatrixXd>* Ks = nullptr) {
  riccati(p, std::vector<MatrixXd>(p.T, p.B), std::vector<MatrixXd>(p.T, p.R), std::vector<MatrixXd>(p.T, p.N),
          std::vector<VectorXd>(p.T, p.r), xs, us, Ks);
}

// ---------------------------------------------------------------------------------------------
// Pendulum on S^1 x R: x = (cos th, sin th, w), dx = (d th, d w). th = 0 hangs down.

class StatePendulum final : public runtime::StateSpace {
 public:
  StatePendulum() : StateSpace(3, 2) {}
  void integrate(runtime::ConstVecRef x, runtime::ConstVecRef dx, runtime::VecRef out) const override {
    const double c = std::cos(dx[0]), s = std::sin(dx[0]);
    out[0] = c * x[0] - s * x[1];
    out[1] = s * x[0] + c * x[1];
    out[2] = x[2] + dx[1];
  }
  void difference(runtime::ConstVecRef x0, runtime::ConstVecRef x1, runtime::VecRef out) const override {
    // angle of R0^T R1
    out[0] = std::atan2(x0[0] * x1[1] - x0[1] * x1[0], x0[0] * x1[0] + x0[1] * x1[1]);
    out[1] = x1[2] - x0[2];
  }
  void integrateJacobians(runtime::ConstVecRef, runtime::ConstVecRef, runtime::MatRef Jx,
                          runtime::MatRef Jdx) const override {
    Jx.setIdentity();
    Jdx.setIdentity();
  }
  void differenceJacobians(runtime::ConstVecRef, runtime::ConstVecRef, runtime::MatRef J0,
                           runtime::MatRef J1) const override {
    J0 = -MatrixXd::Identity(2, 2);  // fixed 2x2: no heap
    J1.setIdentity();
  }
};

/// Semi-implicit Euler pendulum: w+ = w + dt (-(g/l) sin th - b w + u / (m l^2)), th+ = th + dt w+.
/// Running cost 0.5 (wx |x (-) x_goal|^2 + wu u^2); terminal 0.5 wf |x (-) x_goal|^2.
class ActionModelPendulum final : public runtime::ActionModel {
 public:
  ActionModelPendulum(std::shared_ptr<const StatePendulum> st, bool terminal, double dt, double wx, double wu)
      : ActionModel(st, terminal ? 0 : 1), dt_(dt), wx_(wx), wu_(wu) {
    goal_ << -1.0, 0.0, 0.0;  // upright
  }
  static constexpr double g_over_l = 9.81, b = 0.1, inv_ml2 = 1.0;

  void residual(runtime::ConstVecRef x, double* r) const {
    r[0] = std::atan2(goal_[0] * x[1] - goal_[1] * x[0], goal_[0] * x[0] + goal_[1] * x[1]);
    r[1] = x[2] - goal_[2];
  }
  void calc(runtime::ActionData& d, runtime::ConstVecRef x, runtime::ConstVecRef u) const override {
    double r[2];
    residual(x, r);
    d.cost = 0.5 * wx_ * (r[0] * r[0] + r[1] * r[1]);
    if (nu() == 0) {
      d.xnext = x;
      return;
    }
    const double th_dot_acc = -g_over_l * x[1] - b * x[2] + inv_ml2 * u[0];  // sin th = x[1]
    const double w1 = x[2] + dt_ * th_dot_acc;
    const double dth = dt_ * w1;
    const double c = std::cos(dth), s = std::sin(dth);
    d.xnext[0] = c * x[0] - s * x[1];
    d.xnext[1] = s * x[0] + c * x[1];
    d.xnext[2] = w1;
    d.cost += 0.5 * wu_ * u[0] * u[0];
  }
  void calcDiff(runtime::ActionData& d, runtime::ConstVecRef x, runtime::ConstVecRef u) const override {
    double r[2];
    residual(x, r);
    d.Lx() << wx_ * r[0], wx_ * r[1];  // Gauss-Newton: d r / d dx = I on S^1 x R
    d.Lxx().setZero();
    d.Lxx().diagonal().setConstant(wx_);
    auto Fx = d.Fx();
    if (nu() == 0) {
      Fx.setIdentity();
      return;
    }
    const double da_dth = -g_over_l * x[0], da_dw = -b;  // d sin th / d th = cos th
    Fx(1, 0) = dt_ * da_dth;
    Fx(1, 1) = 1.0 + dt_ * da_dw;
    Fx(0, 0) = 1.0 + dt_ * Fx(1, 0);
    Fx(0, 1) = dt_ * Fx(1, 1);
    auto Fu = d.Fu();
    Fu(1, 0) = dt_ * inv_ml2;
    Fu(0, 0) = dt_ * Fu(1, 0);
    d.Lu()[0] = wu_ * u[0];
    d.Luu()(0, 0) = wu_;
    d.Lxu().setZero();
  }

 private:
  double dt_, wx_, wu_;
  Eigen::Vector3d goal_;
};

struct PendulumProblem {
  std::shared_ptr<runtime::ShootingProblem> problem;
  std::shared_ptr<ActionModelPendulum> running, terminal;
};

inline PendulumProblem makePendulum(int T = 100, double dt = 0.02, double u_limit = -1.0) {
  auto st = std::make_shared<StatePendulum>();
  PendulumProblem p;
  p.running = std::make_shared<ActionModelPendulum>(st, false, dt, 1e-2, 1e-2);
  p.terminal = std::make_shared<ActionModelPendulum>(st, true, dt, 1e3, 0.0);
  if (u_limit > 0) p.running->setControlLimits(VectorXd::Constant(1, -u_limit), VectorXd::Constant(1, u_limit));
  VectorXd x0(3);
  x0 << 1.0, 0.0, 0.0;  // hanging down, at rest
  std::vector<std::shared_ptr<const runtime::ActionModel>> nodes(T, p.running);
  p.problem = std::make_shared<runtime::ShootingProblem>(x0, nodes, p.terminal);
  return p;
}

// ---------------------------------------------------------------------------------------------
// Affine dynamics whose [Fx Fu] has the semi-implicit Euler structure of ActionData::structured
// (random D, leading nb x nb blocks Aq, Aw), quadratic cost; use_structure selects which form
// calcDiff hands to the solver (the dense F is expanded from the same structure).
// The random parts' sizes of StructuredAffine. The tests' defaults are far from identity dynamics,
// which suits their small nv; at TALOS sizes (bench_solver) the velocity block I + coupling G
// must stay near I, or the rollouts grow by 1e45 over 100 nodes.
struct StructuredAffineScales {
  double coupling = 0.3;    // of D's random part
  double blocks = 0.2;      // of Aq, Aw's random part
  double dt = 0.05;         // s
  double drift = 0.1;       // of the affine term
  double cost_floor = 0.5;  // added to the cost Hessian's diagonal
};

class StructuredAffine final : public runtime::ActionModel {
 public:
  StructuredAffine(int nv, int nu, int nb, bool use_structure, unsigned seed, const StructuredAffineScales& s = {})
      : runtime::ActionModel(std::make_shared<runtime::StateEuclidean>(2 * nv), nu), nv_(nv), nb_(nb), use_(use_structure) {
    std::mt19937 g(seed);
    const int nz = 2 * nv + nu;
    D_ = s.coupling * rt_test::randn(g, nv, nz);
    D_.middleCols(nv, nv) += MatrixXd::Identity(nv, nv);  // I + dt a_v
    Aq_ = MatrixXd::Identity(nb, nb) + s.blocks * rt_test::randn(g, nb, nb);
    Aw_ = MatrixXd::Identity(nb, nb) + s.blocks * rt_test::randn(g, nb, nb);
    dt_ = s.dt;
    c_ = s.drift * rt_test::randn(g, 2 * nv, 1);
    MatrixXd W = rt_test::randn(g, nz, nz) / std::sqrt(double(nz));
    H_ = W * W.transpose() + s.cost_floor * MatrixXd::Identity(nz, nz);
    h_ = rt_test::randn(g, nz, 1);
    // Dense F from the structure, once (the reference).
    auto d = runtime::ActionModel::createData(nu);
    fill(*d);
    d->expandStructure();
    F_ = d->Fxu();
  }
  void fill(runtime::ActionData& d) const {
    d.nb = nb_;
    d.dt = dt_;
    d.D() = D_;
    d.Aq() = Aq_;
    d.Aw() = Aw_;
  }
  // Allocation-free: z = (x, u) is never formed.
  void calc(runtime::ActionData& d, runtime::ConstVecRef x, runtime::ConstVecRef u) const override {
    const int n = 2 * nv_, m = nu();
    d.xnext = c_;
    d.xnext.noalias() += F_.leftCols(n) * x;
    d.xnext.noalias() += F_.rightCols(m) * u;
    double cost = 0;
    for (int j = 0; j < n; ++j)
      cost += x[j] * (0.5 * H_.col(j).head(n).dot(x) + H_.col(j).tail(m).dot(u) + h_[j]);
    for (int j = 0; j < m; ++j) cost += u[j] * (0.5 * H_.col(n + j).tail(m).dot(u) + h_[n + j]);
    d.cost = cost;
  }
  void calcDiff(runtime::ActionData& d, runtime::ConstVecRef x, runtime::ConstVecRef u) const override {
    const int n = 2 * nv_, m = nu();
    auto Lz = d.Lz();
    Lz = h_;
    Lz.noalias() += H_.leftCols(n) * x;
    Lz.noalias() += H_.rightCols(m) * u;
    d.Lzz() = H_;
    d.structured = use_;
    if (use_) {
      fill(d);
      if (poison_) d.Fxu().setConstant(std::nan(""));  // the structured path must not read it
    } else {
      d.Fxu() = F_;
    }
  }
  const MatrixXd& F() const { return F_; }
  bool poison_ = true;

 private:
  int nv_, nb_;
  bool use_;
  MatrixXd D_, Aq_, Aw_, F_, H_;
  VectorXd c_, h_;
  double dt_;
};


}  // namespace rt_test
