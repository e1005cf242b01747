#pragma once
// Action models of a multibody robot bound through a RobotBinding:
//  - ContactActionModel: one node of a contact phase (or of a flight phase, no contact set).
//    u = joint torques (nu), tau = [0_nb; u] (the free-flyer is unactuated). The generated
//    contact-constrained forward dynamics of the phase gives a (and lambda) with the contacts'
//    Baumgarte stabilisation a_c = -kd v_c - kp e_c towards the contact references; the state
//    moves on the configuration manifold by
//      semi-implicit Euler (default):  v+ = v + dt a,  q+ = q (+) dt v+
//      RK4 (option):                   classical Runge-Kutta on x' = (v, a(q, v, tau)), u held
//                                      over the step, each stage state x (+) c dt k_i on the
//                                      manifold (contact_action_rk4.cpp); [Fx Fu] dense
//    Costs are evaluated at (x, u) and weighted by dt (a running cost is a time integral).
//  - ImpulseActionModel: the contact-creation (impact) node, nu = 0, duration 0:
//      q+ = q,  v+ = impulse dynamics of the set's contacts at (q, v) (restitution r, default 0);
//    lambda holds the impulses (N s). Costs are evaluated at the pre-impact state x, unweighted
//    (e.g. the velocity of the touching-down foot, the impulse's friction cone).
//  - TerminalActionModel: nu = 0, xnext = x, cost at the final state.
// All three use MultibodyActionData, sized from the robot (the largest contact set) and nu_max,
// so any of them can take over any node (ShootingProblem::setNode) without allocation.
#include <memory>
#include <string>

#include "runtime/action.hpp"
#include "runtime/multibody/cost_stack.hpp"
#include "runtime/multibody/integrator.hpp"
#include "runtime/multibody/multibody_data.hpp"
#include "runtime/multibody/robot_binding.hpp"
#include "runtime/state_multibody.hpp"

namespace runtime {

class MultibodyActionData final : public ActionData {
 public:
  MultibodyActionData(const RobotBinding& robot, int nx, int ndx, int nu_max);
  MultibodyData mb;     // what costs read
  CostScratch costs;    // cost terms' scratch
  // model scratch
  VectorXd v_plus, dq_step, q_next;            // (nv), (nv), (nq)
  // ActionData::lzz_blocks is laid out for lzz_nu controls: only the multibody models write this
  // data's Lzz, so every other block is known to be zero.
  unsigned lzz_dense_blocks = kAllLzzBlocks;  // those of lzz_blocks that may hold non-zeros off their diagonal
  int lzz_nu = -1;
};

/// Shared by the three models: robot, state, costs, data creation.
class MultibodyActionModel : public ActionModel {
 public:
  MultibodyActionModel(std::shared_ptr<const StateMultibody> state, std::shared_ptr<const RobotBinding> robot,
                       int nu, std::shared_ptr<CostStack> costs);
  const RobotBinding& robot() const { return *robot_; }
  const std::shared_ptr<const RobotBinding>& robotPtr() const { return robot_; }
  const StateMultibody& multibodyState() const { return *mstate_; }
  CostStack& costs() { return *costs_; }
  const CostStack& costs() const { return *costs_; }
  const std::shared_ptr<CostStack>& costsPtr() const { return costs_; }
  std::unique_ptr<ActionData> createData(int nu_max) const override;
  bool checkData(const ActionData& d) const override;

 protected:
  /// Placements / com / Jacobians the costs need at q (calc: values; diff: Jacobians too).
  void kinematics(MultibodyData& mb, const double* q, bool diff) const;
  /// Lz, Lzz = scale times the costs' gradient and Gauss-Newton Hessian (full Lxx and Luu). Only
  /// the blocks the costs write, or a previous model left, are zeroed and mirrored.
  void evaluateCostDerivatives(MultibodyActionData& d, ConstVecRef x, ConstVecRef u, double scale) const;
  std::shared_ptr<const StateMultibody> mstate_;
  std::shared_ptr<const RobotBinding> robot_;
  std::shared_ptr<CostStack> costs_;
  Needs needs_;
};

class ContactActionModel final : public MultibodyActionModel {
 public:
  /// contact_set: a name of robot->contact_sets, or "" for no contact (flight).
  /// gains: Baumgarte [kp (1/s^2), kd (1/s)]; contact_ref (n_ref): per contact in order, 6D
  /// [p (3), R (9, col-major)], 3D [p], world. Throws std::invalid_argument naming the bad
  /// argument (unknown set, sizes, dt <= 0, costs of another dimension, nv above 64, and for
  /// RK4 a contact set of more than kRk4MaxContactRows rows).
  ContactActionModel(std::shared_ptr<const StateMultibody> state, std::shared_ptr<const RobotBinding> robot,
                     const std::string& contact_set, std::shared_ptr<CostStack> costs, double dt,
                     const Eigen::Vector2d& gains, const VectorXd& contact_ref,
                     Integrator integrator = Integrator::SemiImplicitEuler);

  /// Between solves (not thread-safe against a running solve).
  void setContactReference(ConstVecRef ref);  // (n_ref)
  void setGains(const Eigen::Vector2d& gains);
  /// Box on u for SolverBoxFDDP: +- robot.effort_limit * scale.
  void setTorqueLimits(double scale = 1.0);

  const ContactSetBinding* contactSet() const { return set_; }  // nullptr: flight
  const VectorXd& contactReference() const { return ref_; }
  const Eigen::Vector2d& gains() const { return gains_; }
  double dt() const { return dt_; }
  Integrator integrator() const { return integrator_; }

  void calc(ActionData& d, ConstVecRef x, ConstVecRef u) const override;
  void calcDiff(ActionData& d, ConstVecRef x, ConstVecRef u) const override;

  /// RK4's per-call scratch lives on the stack (the node data stays the Euler path's size), so
  /// its contact sets are bounded.
  static constexpr int kRk4MaxContactRows = 36;

 private:
  // Where one evaluation of the phase's dynamics at (q, v, tau) writes: a (nv), lambda (nc) and,
  // unless da_dx is null, [da/dq, da/dv] (nv x 2 nv, column-major), da/dtau (nv x nv) and those
  // of lambda (nc x nv each).
  struct DynamicsOut {
    double* a;
    double* lambda;
    double* da_dx = nullptr;
    double* da_dtau = nullptr;
    double *dl_dq = nullptr, *dl_dv = nullptr, *dl_dtau = nullptr;
  };
  static DynamicsOut into(MultibodyData& mb, double* da_dx);  // mb's own buffers (what costs read)
  void dynamics(const double* q, const double* v, const double* tau, const DynamicsOut& out) const;
  // RK4 step from x: xnext, and with diff the dense [Fx Fu] (d.D() as scratch); mb holds the
  // dynamics at x itself, as on the Euler path.
  void calcRK4(MultibodyActionData& d, ConstVecRef x, bool diff) const;
  const ContactSetBinding* set_;
  double dt_;
  Eigen::Vector2d gains_;
  VectorXd ref_;
  Integrator integrator_;
};

class ImpulseActionModel final : public MultibodyActionModel {
 public:
  /// contact_set: the contacts active right after the impact (the new one included).
  ImpulseActionModel(std::shared_ptr<const StateMultibody> state, std::shared_ptr<const RobotBinding> robot,
                     const std::string& contact_set, std::shared_ptr<CostStack> costs, double restitution = 0.0);
  const ContactSetBinding* contactSet() const { return set_; }
  double restitution() const { return restitution_; }
  void calc(ActionData& d, ConstVecRef x, ConstVecRef u) const override;
  void calcDiff(ActionData& d, ConstVecRef x, ConstVecRef u) const override;

 private:
  const ContactSetBinding* set_;
  double restitution_;
};

class TerminalActionModel final : public MultibodyActionModel {
 public:
  TerminalActionModel(std::shared_ptr<const StateMultibody> state, std::shared_ptr<const RobotBinding> robot,
                      std::shared_ptr<CostStack> costs);
  void calc(ActionData& d, ConstVecRef x, ConstVecRef u) const override;
  void calcDiff(ActionData& d, ConstVecRef x, ConstVecRef u) const override;
};

}  // namespace runtime
