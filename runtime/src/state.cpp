#include "runtime/state.hpp"

namespace runtime {

void StateEuclidean::integrate(ConstVecRef x, ConstVecRef dx, VecRef out) const { out = x + dx; }

void StateEuclidean::difference(ConstVecRef x0, ConstVecRef x1, VecRef out) const { out = x1 - x0; }

void StateEuclidean::integrateJacobians(ConstVecRef, ConstVecRef, MatRef J_x, MatRef J_dx) const {
  J_x.setIdentity();
  J_dx.setIdentity();
}

void StateEuclidean::differenceJacobians(ConstVecRef, ConstVecRef, MatRef J_x0, MatRef J_x1) const {
  J_x0.setIdentity();
  J_x0 *= -1.0;
  J_x1.setIdentity();
}

}  // namespace runtime
