// ContactActionModel's RK4 option. With f(x) = (v, a(q, v, tau)), u held over the step h, and
// x (+) (dq, dv) = (q (+) dq, v + dv):
//   k_i = f(x_i),  x_1 = x,  x_{i+1} = x (+) c_i h k_i  (c = 1/2, 1/2, 1),
//   x+ = x (+) h kbar,  kbar = (k_1 + 2 k_2 + 2 k_3 + k_4) / 6.
// Its exact derivatives follow the stages in z = (dx, du). With X_i = d x_i / dz = [Xq_i; Xv_i]
// (X_1 = [I 0]), [Aq Av] = da/dx and B = da/du at x_i, and Jq, Jw the integrate Jacobians
// d(q (+) w)/dq, d(q (+) w)/dw at (q, c_i h v_i):
//   d a_i / dz = [Aq Av] X_i + [0 B],
//   Xq_{i+1} = [Jq 0] + c_i h Jw Xv_i,   Xv_{i+1} = [0 I 0] + c_i h d a_i / dz,
// and the same with h and the weighted sums of Xv_i and d a_i / dz for [Fx Fu].
#include "runtime/multibody/multibody_action.hpp"

namespace runtime {

namespace {
constexpr int kMaxNv = 64, kMaxNz = 3 * kMaxNv, kMaxNc = ContactActionModel::kRk4MaxContactRows;
constexpr double kStageStep[3] = {0.5, 0.5, 1.0};
constexpr double kWeight[4] = {1.0 / 6, 2.0 / 6, 2.0 / 6, 1.0 / 6};

// One call's scratch, on the stack (about 420 KB at the bounds): only calcDiff needs it.
struct Rk4Scratch {
  double q[2 * kMaxNv], v[kMaxNv], a[kMaxNv], lambda[kMaxNc];  // stages 2 to 4
  double dq[kMaxNv], vbar[kMaxNv], abar[kMaxNv];
  double da_dx[2 * kMaxNv * kMaxNv], da_dtau[kMaxNv * kMaxNv], dl[3 * kMaxNc * kMaxNv];
  double X[2 * kMaxNv * kMaxNz];  // d x_i / dz
  double Jq[kMaxNv * kMaxNv], Jw[kMaxNv * kMaxNv];
};
}  // namespace

void ContactActionModel::calcRK4(MultibodyActionData& d, ConstVecRef x, bool diff) const {
  MultibodyData& mb = d.mb;
  const RobotBinding& r = *robot_;
  const int nq = mb.nq, nv = mb.nv, ndx = 2 * nv, nu = mb.nu, nb = r.nb(), nz = ndx + nu, nc = mb.nc;
  const double h = dt_;
  Rk4Scratch s;
  VecMap dq(s.dq, nv), vbar(s.vbar, nv), abar(s.abar, nv);
  MatMap X(s.X, ndx, nz), Jq(s.Jq, nv, nv), Jw(s.Jw, nv, nv);
  const ConstMatMap A(s.da_dx, nv, ndx);
  auto F = d.Fxu();  // accumulates sum_i w_i Xv_i (top rows) and sum_i w_i d a_i / dz (bottom)
  auto Da = d.D();   // d a_i / dz
  if (diff) {
    X.setZero();
    X.leftCols(ndx).setIdentity();
  }
  const double* q0 = x.data();
  const ConstVecMap v0(q0 + nq, nv);
  for (int i = 0; i < 4; ++i) {
    // Stage 1 writes into mb, where the costs read the dynamics at x.
    const double* qi = i == 0 ? q0 : s.q;
    const double* vi = i == 0 ? v0.data() : s.v;
    DynamicsOut out = i == 0 ? into(mb, nullptr) : DynamicsOut{s.a, s.lambda};
    if (diff) {
      out.da_dx = s.da_dx;
      if (i > 0) {
        out.da_dtau = s.da_dtau;
        out.dl_dq = s.dl;
        out.dl_dv = s.dl + nc * nv;
        out.dl_dtau = s.dl + 2 * nc * nv;
      }
    }
    dynamics(qi, vi, mb.tau.data(), out);
    const ConstVecMap a_i(out.a, nv), v_i(vi, nv);
    const double w = kWeight[i];
    if (i == 0) {
      vbar = w * v_i;
      abar = w * a_i;
    } else {
      vbar += w * v_i;
      abar += w * a_i;
    }
    if (diff) {
      const ConstMatMap B(out.da_dtau + nb * nv, nv, nu);
      if (i == 0) {  // X_1 = [I 0]
        Da.leftCols(ndx) = A;
        Da.rightCols(nu) = B;
        F.topRows(nv) = w * X.bottomRows(nv);
        F.bottomRows(nv) = w * Da;
      } else {
        Da.noalias() = A * X;
        Da.rightCols(nu) += B;
        F.topRows(nv) += w * X.bottomRows(nv);
        F.bottomRows(nv) += w * Da;
      }
    }
    if (i == 3) break;
    // x_{i+1} = x (+) c h k_i (v_i may be s.v: dq first)
    const double ch = kStageStep[i] * h;
    dq = ch * v_i;
    VecMap(s.v, nv) = v0 + ch * a_i;
    r.configuration.integrate(q0, s.dq, s.q);
    if (diff) {
      r.configuration.integrate_jacobians(q0, s.dq, s.Jq, s.Jw);
      X.topRows(nv).noalias() = ch * Jw * X.bottomRows(nv);
      X.topLeftCorner(nv, nv) += Jq;
      X.bottomRows(nv) = ch * Da;
      X.block(nv, nv, nv, nv).diagonal().array() += 1.0;
    }
  }
  dq = h * vbar;
  r.configuration.integrate(q0, s.dq, d.xnext.data());
  d.xnext.tail(nv) = v0 + h * abar;
  if (!diff) return;
  r.configuration.integrate_jacobians(q0, s.dq, s.Jq, s.Jw);
  X.topRows(nv).noalias() = h * Jw * F.topRows(nv);
  F.topRows(nv) = X.topRows(nv);
  F.topLeftCorner(nv, nv) += Jq;
  F.bottomRows(nv) *= h;
  F.block(nv, nv, nv, nv).diagonal().array() += 1.0;
  d.structured = false;
}

}  // namespace runtime
