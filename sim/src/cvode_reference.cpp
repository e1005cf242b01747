#include "sim/cvode_reference.hpp"

#include <cvode/cvode.h>
#include <fmt/format.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <Eigen/Geometry>
#include <stdexcept>

#include "sim/talos_model.hpp"

namespace sim::talos {
namespace {

void check(int flag, const char* what) {
  if (flag < 0) throw std::runtime_error(fmt::format("CVODE {} failed (flag {})", what, flag));
}

// dq/dt of the free-flyer configuration for tangent velocity v (base velocities in the base frame).
void configuration_rate(const double* q, const double* v, double* qdot) {
  const Eigen::Quaterniond quat(q[6], q[3], q[4], q[5]);
  Eigen::Map<Eigen::Vector3d> pdot(qdot);
  pdot = quat.normalized().toRotationMatrix() * Eigen::Map<const Eigen::Vector3d>(v);
  const Eigen::Quaterniond w(0.0, v[3], v[4], v[5]);
  const Eigen::Quaterniond d = quat * w;  // q (x) [w; 0]
  qdot[3] = 0.5 * d.x();
  qdot[4] = 0.5 * d.y();
  qdot[5] = 0.5 * d.z();
  qdot[6] = 0.5 * d.w();
  for (int j = 0; j < nj; ++j) qdot[7 + j] = v[6 + j];
}

}  // namespace

int CvodeReference::rhs(double, void* y, void* ydot, void* self) {
  auto* me = static_cast<CvodeReference*>(self);
  const double* Y = N_VGetArrayPointer(static_cast<N_Vector>(y));
  double* D = N_VGetArrayPointer(static_cast<N_Vector>(ydot));
  double q[nq];
  for (int i = 0; i < nq; ++i) q[i] = Y[i];
  Eigen::Map<Eigen::Vector4d>(q + 3).normalize();  // the kernels expect a unit quaternion
  configuration_rate(Y, Y + nq, D);
  robots::talos::forward_dynamics(q, Y + nq, me->tau_.data(), D + nq);
  return 0;
}

CvodeReference::CvodeReference(const Eigen::VectorXd& q0, const Eigen::VectorXd& v0, Options opt)
    : tau_(Eigen::VectorXd::Zero(nv)) {
  if (q0.size() != nq || v0.size() != nv) throw std::invalid_argument("CvodeReference: q0 must be nq, v0 nv");
  SUNContext ctx = nullptr;
  check(SUNContext_Create(nullptr, &ctx), "SUNContext_Create");
  ctx_ = ctx;
  N_Vector y = N_VNew_Serial(nq + nv, ctx);
  y_ = y;
  double* Y = N_VGetArrayPointer(y);
  for (int i = 0; i < nq; ++i) Y[i] = q0[i];
  for (int i = 0; i < nv; ++i) Y[nq + i] = v0[i];
  void* mem = CVodeCreate(CV_ADAMS, ctx);
  if (!mem) throw std::runtime_error("CVodeCreate failed");
  mem_ = mem;
  check(CVodeInit(mem, [](sunrealtype t, N_Vector y, N_Vector yd, void* ud) { return rhs(t, y, yd, ud); }, 0.0, y),
        "CVodeInit");
  check(CVodeSStolerances(mem, opt.rtol, opt.atol), "CVodeSStolerances");
  check(CVodeSetUserData(mem, this), "CVodeSetUserData");
  check(CVodeSetMaxNumSteps(mem, opt.max_steps), "CVodeSetMaxNumSteps");
  SUNMatrix A = SUNDenseMatrix(nq + nv, nq + nv, ctx);
  A_ = A;
  SUNLinearSolver LS = SUNLinSol_Dense(y, A, ctx);
  LS_ = LS;
  check(CVodeSetLinearSolver(mem, LS, A), "CVodeSetLinearSolver");
}

CvodeReference::~CvodeReference() {
  void* mem = mem_;
  CVodeFree(&mem);
  SUNLinSolFree(static_cast<SUNLinearSolver>(LS_));
  SUNMatDestroy(static_cast<SUNMatrix>(A_));
  N_VDestroy(static_cast<N_Vector>(y_));
  SUNContext ctx = static_cast<SUNContext>(ctx_);
  SUNContext_Free(&ctx);
}

void CvodeReference::set_torque(const Eigen::VectorXd& tau_joints) {
  if (tau_joints.size() != nj) throw std::invalid_argument("CvodeReference::set_torque: needs nj torques");
  tau_.tail(nj) = tau_joints;
  // The right-hand side jumps: restart the multistep history at the discontinuity.
  check(CVodeReInit(mem_, t_, static_cast<N_Vector>(y_)), "CVodeReInit");
}

void CvodeReference::advance_to(double t) {
  check(CVodeSetStopTime(mem_, t), "CVodeSetStopTime");
  double reached = t_;
  const int flag = CVode(mem_, t, static_cast<N_Vector>(y_), &reached, CV_NORMAL);
  check(flag, "CVode");
  t_ = reached;
}

void CvodeReference::state(Eigen::VectorXd& q, Eigen::VectorXd& v) const {
  const double* Y = N_VGetArrayPointer(static_cast<N_Vector>(y_));
  q = Eigen::Map<const Eigen::VectorXd>(Y, nq);
  q.segment<4>(3).normalize();
  v = Eigen::Map<const Eigen::VectorXd>(Y + nq, nv);
}

long CvodeReference::steps() const {
  long n = 0;
  CVodeGetNumSteps(mem_, &n);
  return n;
}

}  // namespace sim::talos
