#include "runtime/numdiff.hpp"

#include <algorithm>

namespace runtime {

double DerivativeErrors::max() const { return std::max(std::max(Fx, Fu), std::max(Lx, Lu)); }

namespace {
double relErr(const Eigen::Ref<const MatrixXd>& a, const Eigen::Ref<const MatrixXd>& n) {
  if (a.size() == 0) return 0.0;
  return (a - n).lpNorm<Eigen::Infinity>() / std::max(1.0, n.lpNorm<Eigen::Infinity>());
}
}  // namespace

DerivativeErrors checkDerivatives(const ActionModel& m, ConstVecRef x, ConstVecRef u, double h) {
  const StateSpace& st = m.state();
  const int ndx = m.ndx(), nu = m.nu();
  auto d = m.createData(nu);
  auto dp = m.createData(nu);
  auto dm = m.createData(nu);
  m.calc(*d, x, u);
  m.calcDiff(*d, x, u);
  if (d->structured) d->expandStructure();  // compare the dense [Fx Fu] the structure stands for
  const VectorXd f0 = d->xnext;
  MatrixXd Fx(ndx, ndx), Fu(ndx, nu);
  VectorXd Lx(ndx), Lu(nu), dx = VectorXd::Zero(ndx), xp(m.nx()), xm(m.nx()), ep(ndx), em(ndx);
  for (int i = 0; i < ndx; ++i) {
    dx.setZero();
    dx[i] = h;
    st.integrate(x, dx, xp);
    dx[i] = -h;
    st.integrate(x, dx, xm);
    m.calc(*dp, xp, u);
    m.calc(*dm, xm, u);
    st.difference(f0, dp->xnext, ep);
    st.difference(f0, dm->xnext, em);
    Fx.col(i) = (ep - em) / (2 * h);
    Lx[i] = (dp->cost - dm->cost) / (2 * h);
  }
  for (int j = 0; j < nu; ++j) {
    VectorXd up = u, um = u;
    up[j] += h;
    um[j] -= h;
    m.calc(*dp, x, up);
    m.calc(*dm, x, um);
    st.difference(f0, dp->xnext, ep);
    st.difference(f0, dm->xnext, em);
    Fu.col(j) = (ep - em) / (2 * h);
    Lu[j] = (dp->cost - dm->cost) / (2 * h);
  }
  DerivativeErrors e;
  e.Fx = relErr(d->Fx(), Fx);
  e.Fu = relErr(d->Fu(), Fu);
  e.Lx = relErr(d->Lx(), Lx);
  e.Lu = relErr(d->Lu(), Lu);
  return e;
}

}  // namespace runtime
