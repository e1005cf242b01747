// Measured robot state as the controller and the 1 kHz loop see it, and where it comes from.
//
// Same conventions as the generated kernels (docs/codegen.md): q = [p_WB, quaternion xyzw,
// joints] (nq), v = [base linear, base angular in the base frame, joints] (nv); tau is the
// measured joint torque (nj = actuated joints, in the kernels' joint order). Time is seconds on
// the clock of the loop that produced it (sim time in the simulator, CLOCK_MONOTONIC on the
// robot). Sized once at construction; copying between states of equal size does not allocate.
#pragma once
#include <Eigen/Core>

namespace runtime::io {

struct MeasuredState {
  MeasuredState() = default;
  MeasuredState(int nq, int nv, int nj)
      : q(Eigen::VectorXd::Zero(nq)), v(Eigen::VectorXd::Zero(nv)), tau(Eigen::VectorXd::Zero(nj)) {}

  double t = 0.0;         // s, when q, v, tau were measured
  Eigen::VectorXd q;      // (nq)
  Eigen::VectorXd v;      // (nv)
  Eigen::VectorXd tau;    // (nj) measured joint torques
  bool valid = false;     // false until the first complete measurement
};

// The latest measured state: the simulator today, the CAN bridge's feedback (plus a base
// estimator) or a DDS subscriber later. read() must not block and must not allocate.
class StateSource {
 public:
  virtual ~StateSource() = default;
  // Copies the latest state into out (sized by the caller); false if there is none yet.
  virtual bool read(MeasuredState& out) noexcept = 0;
};

}  // namespace runtime::io
