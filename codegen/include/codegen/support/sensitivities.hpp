// Dense linear algebra that turns the straight-line partials into dynamics sensitivities.
// Shared by the generated kernels (fixed sizes: no heap) and the reference (Eigen::Dynamic).
// Matrices are column-major raw arrays, as everywhere in the kernel interface.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace codegen::support {

// KKT [M -J^T; J 0] [dx; dl] = -[R1; R2] for each parameter column, solved through the Schur
// complement: with Y = M^-1 J^T, L = (J Y)^-1, K = M^-1 - Y L Y^T and G = Y L,
// dx = -K R1 - G R2 and dl = G^T R1 - L R2. Outputs that are null are skipped.
template <int NV, int NC>
class KktSensitivities {
 public:
  using MatrixVV = Eigen::Matrix<double, NV, NV>;
  using MatrixVC = Eigen::Matrix<double, NV, NC>;
  using MatrixCC = Eigen::Matrix<double, NC, NC>;
  using MatrixCV = Eigen::Matrix<double, NC, NV>;

  // M: nv x nv mass matrix, J: nc x nv constraint Jacobian.
  KktSensitivities(int nv, int nc, const double* M, const double* J) : nv_(nv), nc_(nc) {
    const Eigen::Map<const MatrixCV> Jm(J, nc, nv);
    const Eigen::LLT<MatrixVV> llt(Eigen::Map<const MatrixVV>(M, nv, nv));
    K_ = MatrixVV::Identity(nv, nv);
    llt.solveInPlace(K_);  // M^-1
    const MatrixVC Y = K_ * Jm.transpose();
    const MatrixCC schur = Jm * Y;
    L_ = MatrixCC::Identity(nc, nc);
    Eigen::LLT<MatrixCC>(schur).solveInPlace(L_);
    G_.noalias() = Y * L_;
    K_.noalias() -= G_ * Y.transpose();
  }

  // Sensitivities to one parameter block (R1: nv x nv, R2: nc x nv).
  void apply(const double* R1, const double* R2, double* dx, double* dl) const {
    const Eigen::Map<const MatrixVV> r1(R1, nv_, nv_);
    const Eigen::Map<const MatrixCV> r2(R2, nc_, nv_);
    if (dx != nullptr) {
      Eigen::Map<MatrixVV> out(dx, nv_, nv_);
      out.noalias() = -K_ * r1;
      out.noalias() -= G_ * r2;
    }
    if (dl != nullptr) {
      Eigen::Map<MatrixCV> out(dl, nc_, nv_);
      out.noalias() = G_.transpose() * r1;
      out.noalias() -= L_ * r2;
    }
  }

  // Sensitivities to tau (R1 = -I, R2 = 0): dx = K, dl = -G^T.
  void apply_tau(double* dx, double* dl) const {
    if (dx != nullptr) Eigen::Map<MatrixVV>(dx, nv_, nv_) = K_;
    if (dl != nullptr) Eigen::Map<MatrixCV>(dl, nc_, nv_) = -G_.transpose();
  }

  // Impulse sensitivities to the pre-impact velocity (R1 = -M, R2 = e J) in closed form:
  // dv+/dv = I - (1 + e) G J and dimpulse/dv = -(1 + e) L J.
  void apply_impulse_velocity(const double* J, double restitution, double* dx, double* dl) const {
    const Eigen::Map<const MatrixCV> Jm(J, nc_, nv_);
    if (dx != nullptr) {
      Eigen::Map<MatrixVV> out(dx, nv_, nv_);
      out.setIdentity();
      out.noalias() -= (1 + restitution) * G_ * Jm;
    }
    if (dl != nullptr) Eigen::Map<MatrixCV>(dl, nc_, nv_).noalias() = -(1 + restitution) * L_ * Jm;
  }

 private:
  int nv_, nc_;
  MatrixVV K_;
  MatrixCC L_;
  MatrixVC G_;
};

}  // namespace codegen::support
