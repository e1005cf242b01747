#include "runtime/multibody/cost_stack.hpp"

#include <cmath>
#include <stdexcept>

namespace runtime {

namespace {
// LzzBlock of the diagonal entry of column c of z = (dq, dv, du), nv = ndx / 2.
unsigned diagonalBlock(int c, int nv) { return c < nv ? kQQ : (c < 2 * nv ? kVV : kUU); }

unsigned lzzBlocksOf(const Residual& r, int ndx) {
  switch (r.depends()) {
    case Residual::Depends::Q: return kQQ;
    case Residual::Depends::V: return kVV;
    case Residual::Depends::X: return kQQ | kQV | kVV;
    case Residual::Depends::U: return kUU;
    case Residual::Depends::StateDifference: return kQQ | kVV;  // diagonal but for the base block
    case Residual::Depends::Selection: {
      const int c = static_cast<const SelectionResidual&>(r).firstColumn(ndx);
      unsigned blocks = 0;
      for (int i = 0; i < r.nr(); ++i) blocks |= diagonalBlock(c + i, ndx / 2);
      return blocks;
    }
    case Residual::Depends::XU: break;
  }
  return kAllLzzBlocks;
}
}  // namespace

CostScratch::CostScratch(int ndx, int nu_max)
    : r(VectorXd::Zero(kMaxTotalRows)),
      Rz(VectorXd::Zero(kMaxResidualRows * (ndx + nu_max))),
      Ar(VectorXd::Zero(kMaxResidualRows)),
      Arr(VectorXd::Zero(kMaxResidualRows)),
      WR(VectorXd::Zero(kMaxResidualRows * (ndx + nu_max))) {}

Cost& CostStack::add(const std::string& name, std::shared_ptr<Residual> residual, double weight,
                     Activation activation) {
  if (!residual) throw std::invalid_argument("CostStack::add '" + name + "': null residual");
  if (find(name)) throw std::invalid_argument("CostStack::add: duplicate term '" + name + "'");
  if (activation.nr() != residual->nr())
    throw std::invalid_argument("CostStack::add '" + name + "': activation has " + std::to_string(activation.nr()) +
                                " rows, residual " + std::to_string(residual->nr()));
  if (residual->nr() > CostScratch::kMaxResidualRows)
    throw std::invalid_argument("CostStack::add '" + name + "': residual above " +
                                std::to_string(CostScratch::kMaxResidualRows) + " rows");
  if (totalRows() + residual->nr() > CostScratch::kMaxTotalRows)
    throw std::invalid_argument("CostStack::add '" + name + "': more than " +
                                std::to_string(CostScratch::kMaxTotalRows) + " residual rows in the stack");
  if (residual->depends() == Residual::Depends::StateDifference &&
      (residual->nr() != ndx_ || !dynamic_cast<const StateDifferenceResidual*>(residual.get())))
    throw std::invalid_argument("CostStack::add '" + name +
                                "': a state residual must have ndx rows and be a StateDifferenceResidual");
  if (residual->depends() == Residual::Depends::Selection) {
    const auto* sel = dynamic_cast<const SelectionResidual*>(residual.get());
    if (!sel || sel->firstColumn(ndx_) < 0 || sel->firstColumn(ndx_) + residual->nr() > ndx_ + nu_)
      throw std::invalid_argument("CostStack::add '" + name + "': a selection residual's columns must be in z");
  }
  if (!(weight >= 0)) throw std::invalid_argument("CostStack::add '" + name + "': negative weight");
  lzz_blocks_ |= lzzBlocksOf(*residual, ndx_);
  // Off the diagonal: selection terms never, state differences in the base block only.
  const Residual::Depends dep = residual->depends();
  if (dep != Residual::Depends::Selection)
    lzz_dense_blocks_ |= dep == Residual::Depends::StateDifference ? kQQ : lzzBlocksOf(*residual, ndx_);
  terms_.push_back({name, std::move(residual), std::move(activation), weight, true});
  return terms_.back();
}

Cost& CostStack::add(const std::string& name, std::shared_ptr<Residual> residual, double weight) {
  const int nr = residual ? residual->nr() : 0;
  return add(name, std::move(residual), weight, Activation::quadratic(nr));
}

Cost* CostStack::find(const std::string& name) {
  for (auto& c : terms_)
    if (c.name == name) return &c;
  return nullptr;
}
const Cost* CostStack::find(const std::string& name) const {
  for (const auto& c : terms_)
    if (c.name == name) return &c;
  return nullptr;
}
Cost& CostStack::get(const std::string& name) {
  Cost* c = find(name);
  if (!c) throw std::out_of_range("CostStack: no term '" + name + "'");
  return *c;
}
void CostStack::setWeight(const std::string& name, double weight) {
  if (!(weight >= 0)) throw std::invalid_argument("CostStack::setWeight '" + name + "': negative weight");
  get(name).weight = weight;
}
void CostStack::setActive(const std::string& name, bool active) { get(name).active = active; }

int CostStack::totalRows() const {
  int n = 0;
  for (const auto& c : terms_) n += c.residual->nr();
  return n;
}

Needs CostStack::needs() const {
  Needs n;
  for (const auto& c : terms_) n |= c.residual->needs();
  return n;
}

bool CostStack::fits(const CostScratch& s) const {
  return totalRows() <= s.r.size() && s.Rz.size() >= CostScratch::kMaxResidualRows * (ndx_ + nu_);
}

double CostStack::calc(CostScratch& s, const MultibodyData& d, ConstVecRef x, ConstVecRef u) const {
  double cost = 0;
  int off = 0;
  for (const auto& c : terms_) {
    const int nr = c.residual->nr();
    if (c.active && c.weight > 0) {
      auto r = s.r.segment(off, nr);
      c.residual->calc(d, x, u, r);
      cost += c.weight * c.activation.value(r);
    }
    off += nr;
  }
  return cost;
}

void CostStack::calcDiff(CostScratch& s, const MultibodyData& d, ConstVecRef x, ConstVecRef u, double scale,
                         VecMap Lz, MatMap Lzz) const {
  const int nz = ndx_ + nu_, nv = ndx_ / 2, nb = d.robot->nb();
  int off = 0;
  for (const auto& c : terms_) {
    const int nr = c.residual->nr();
    const double w = scale * c.weight;
    if (!c.active || w == 0) {
      off += nr;
      continue;
    }
    const auto r = s.r.segment(off, nr);
    off += nr;
    auto Ar = s.Ar.head(nr);
    auto Arr = s.Arr.head(nr);
    c.activation.derivatives(r, Ar, Arr);
    // A term whose activation has zero derivatives here (a barrier with every row inside its
    // bounds) adds nothing: skip its residual's derivatives (the contact terms' are a product
    // with dlambda, and most of them are inactive).
    if ((Ar.array() == 0).all() && (Arr.array() == 0).all()) continue;
    Ar *= w;
    Arr *= w;
    MatMap Rz(s.Rz.data(), nr, nz);
    if (c.residual->depends() == Residual::Depends::StateDifference) {
      // Rz = [blockdiag(B, I), 0]: the Gauss-Newton terms are diagonal outside the base block.
      MatMap B(s.Rz.data(), nb, nb);
      static_cast<const StateDifferenceResidual&>(*c.residual).baseJacobian(d, x, B);
      Lz.head(nb).noalias() += B.transpose() * Ar.head(nb);
      Lz.segment(nb, ndx_ - nb) += Ar.tail(ndx_ - nb);
      MatMap WB(s.WR.data(), nb, nb);
      WB.noalias() = Arr.head(nb).asDiagonal() * B;
      Lzz.topLeftCorner(nb, nb).noalias() += B.transpose() * WB;
      Lzz.diagonal().segment(nb, ndx_ - nb) += Arr.tail(ndx_ - nb);
      continue;
    }
    if (c.residual->depends() == Residual::Depends::Selection) {
      // The terms of the identity rows, rounded as the products below would form them: sqrt(a'')^2
      // rounded before the sum (fma with a zero addend: no contraction into the +=).
      const int c0 = static_cast<const SelectionResidual&>(*c.residual).firstColumn(ndx_);
      for (int i = 0; i < nr; ++i) {
        const double s_i = std::sqrt(std::max(Arr[i], 0.0));
        Lz[c0 + i] += Ar[i];
        Lzz(c0 + i, c0 + i) += std::fma(s_i, s_i, 0.0);
      }
      continue;
    }
    c.residual->calcDiff(d, x, u, Rz.leftCols(ndx_), Rz.rightCols(nu_));
    int b = 0, n = nz;
    switch (c.residual->depends()) {
      case Residual::Depends::Q: n = nv; break;
      case Residual::Depends::V: b = nv; n = nv; break;
      case Residual::Depends::X: n = ndx_; break;
      case Residual::Depends::U: b = ndx_; n = nu_; break;
      default: break;
    }
    if (n == 0) continue;
    const auto Rs = Rz.middleCols(b, n);
    Lz.segment(b, n).noalias() += Rs.transpose() * Ar;
    MatMap WR(s.WR.data(), nr, n);
    for (int i = 0; i < nr; ++i) Arr[i] = std::sqrt(std::max(Arr[i], 0.0));
    WR.noalias() = Arr.asDiagonal() * Rs;
    Lzz.block(b, b, n, n).selfadjointView<Eigen::Upper>().rankUpdate(WR.transpose());
  }
}

}  // namespace runtime
