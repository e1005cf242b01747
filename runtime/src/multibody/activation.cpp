#include "runtime/multibody/activation.hpp"

#include <stdexcept>

namespace runtime {

Activation Activation::quadratic(int nr) { return weightedQuadratic(VectorXd::Ones(nr)); }

Activation Activation::weightedQuadratic(const VectorXd& w) {
  Activation a;
  a.kind_ = Kind::Quadratic;
  a.setWeights(w);
  return a;
}

Activation Activation::barrier(const VectorXd& lower, const VectorXd& upper, const VectorXd& w) {
  if (lower.size() != upper.size()) throw std::invalid_argument("Activation::barrier: lower and upper sizes differ");
  Activation a;
  a.kind_ = Kind::Barrier;
  a.w_ = VectorXd::Ones(lower.size());
  if (w.size() > 0) a.setWeights(w);
  a.setBounds(lower, upper);
  return a;
}

void Activation::setWeights(const VectorXd& w) {
  if (w_.size() != 0 && w.size() != w_.size()) throw std::invalid_argument("Activation::setWeights: size changed");
  if ((w.array() < 0).any()) throw std::invalid_argument("Activation::setWeights: negative weight");
  w_ = w;
}

void Activation::setBounds(const VectorXd& lower, const VectorXd& upper) {
  if (kind_ != Kind::Barrier) throw std::invalid_argument("Activation::setBounds: not a barrier");
  if (lower.size() != w_.size() || upper.size() != w_.size())
    throw std::invalid_argument("Activation::setBounds: bounds of another size than the weights");
  if ((lower.array() > upper.array()).any()) throw std::invalid_argument("Activation::setBounds: lower > upper");
  lb_ = lower;
  ub_ = upper;
}

double Activation::value(ConstVecRef r) const {
  if (kind_ == Kind::Quadratic) return 0.5 * (w_.array() * r.array().square()).sum();
  double a = 0;
  for (Eigen::Index i = 0; i < r.size(); ++i) {
    const double e = r[i] > ub_[i] ? r[i] - ub_[i] : (r[i] < lb_[i] ? r[i] - lb_[i] : 0.0);
    a += w_[i] * e * e;
  }
  return 0.5 * a;
}

double Activation::derivatives(ConstVecRef r, VecRef Ar, VecRef Arr) const {
  if (kind_ == Kind::Quadratic) {
    Ar = w_.cwiseProduct(r);
    Arr = w_;
    return 0.5 * Ar.dot(r);
  }
  double a = 0;
  for (Eigen::Index i = 0; i < r.size(); ++i) {
    const bool out = r[i] > ub_[i] || r[i] < lb_[i];
    const double e = r[i] > ub_[i] ? r[i] - ub_[i] : (r[i] < lb_[i] ? r[i] - lb_[i] : 0.0);
    a += w_[i] * e * e;
    Ar[i] = w_[i] * e;
    Arr[i] = out ? w_[i] : 0.0;
  }
  return 0.5 * a;
}

}  // namespace runtime
