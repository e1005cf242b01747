// Reference integration of the generated continuous dynamics of the floating robot with
// SUNDIALS CVODE (Adams-Moulton, Newton with a dense difference-quotient Jacobian) at tight
// tolerances: y = (q, v), dq/dt = (R v_lin, quat (x) [w/2; 0], v_joints), dv/dt =
// forward_dynamics(q, v, [0_6; tau]). No contacts: the free-floating robot. Joint torques are
// held constant between calls (zero-order hold), and every advance_to() stops exactly there.
#pragma once
#include <Eigen/Core>

namespace sim::talos {

class CvodeReference {
 public:
  struct Options {
    double rtol = 1e-10, atol = 1e-10;
    long max_steps = 200000;
  };
  CvodeReference(const Eigen::VectorXd& q0, const Eigen::VectorXd& v0, Options opt);
  CvodeReference(const Eigen::VectorXd& q0, const Eigen::VectorXd& v0) : CvodeReference(q0, v0, Options{}) {}
  ~CvodeReference();
  CvodeReference(const CvodeReference&) = delete;
  CvodeReference& operator=(const CvodeReference&) = delete;

  void set_torque(const Eigen::VectorXd& tau_joints);  // (nj), held from now on
  // Integrates to t (> current time); throws std::runtime_error with CVODE's flag on failure.
  void advance_to(double t);
  double time() const { return t_; }
  void state(Eigen::VectorXd& q, Eigen::VectorXd& v) const;  // quaternion normalised
  long steps() const;

 private:
  static int rhs(double t, void* y, void* ydot, void* self);  // N_Vector in disguise
  void* ctx_ = nullptr;
  void* mem_ = nullptr;
  void* y_ = nullptr;
  void* A_ = nullptr;
  void* LS_ = nullptr;
  Eigen::VectorXd tau_;  // (nv): zeros on the base
  double t_ = 0.0;
};

}  // namespace sim::talos
