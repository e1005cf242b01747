#pragma once
// r = the linear force (N) or impulse (N s) of one contact, 3 rows in the contact frame's axes
// (zero at nodes whose contact set lacks it). On the impact node of the hand it penalises the
// touch-down impulse, i.e. the hand's approach velocity (the runtime's frame-velocity residual
// needs velocity kernels that only the soles have).
#include "runtime/multibody/residual.hpp"

namespace mpc {

class ResidualContactForce final : public runtime::Residual {
 public:
  explicit ResidualContactForce(int frame) : Residual("contact_force", 3), frame_(frame) {}
  int frame() const { return frame_; }
  runtime::Needs needs() const override {
    runtime::Needs n;
    n.forces = true;
    return n;
  }
  void calc(const runtime::MultibodyData& d, runtime::ConstVecRef x, runtime::ConstVecRef u,
            runtime::VecRef r) const override;
  void calcDiff(const runtime::MultibodyData& d, runtime::ConstVecRef x, runtime::ConstVecRef u, runtime::MatRef Rx,
                runtime::MatRef Ru) const override;

 private:
  int frame_;
};

}  // namespace mpc
