// Dense linear algebra that turns the straight-line partials into dynamics sensitivities.
// Shared by the generated kernels (fixed sizes, no heap) and the reference (Eigen::Dynamic).
// Matrices are column-major raw arrays, as everywhere in the kernel interface.
#pragma once

#include <Eigen/Core>

namespace codegen::support {

template <int NV>
using Square = Eigen::Matrix<double, NV, NV>;

// Unconstrained: a = M^{-1}(tau - b)  =>  da/dq = -M^{-1} dtau/dq, da/dv = -M^{-1} dtau/dv, da/dtau = M^{-1}.
template <int NV>
void forward_dynamics_sensitivities(int nv, const double* Minv, const double* dtau_dq, const double* dtau_dv,
                                    double* da_dq, double* da_dv, double* da_dtau) {
  using Map = Eigen::Map<Square<NV>>;
  using ConstMap = Eigen::Map<const Square<NV>>;
  const ConstMap Mi(Minv, nv, nv);
  Map(da_dq, nv, nv).noalias() = -Mi * ConstMap(dtau_dq, nv, nv);
  Map(da_dv, nv, nv).noalias() = -Mi * ConstMap(dtau_dv, nv, nv);
  Map(da_dtau, nv, nv) = Mi;
}

// KKT [M -J^T; J 0] [dx; dl] = -[R1; R2] for each parameter column, solved through the Schur
// complement: with K = M^-1 - Y L Y^T and G = Y L (Y = M^-1 J^T, L = (J Y)^-1),
// dx = -K R1 - G R2 and dl = G^T R1 - L R2. Outputs that are null are skipped.
template <int NV, int NC>
class KktSensitivities {
 public:
  using MatrixVV = Eigen::Matrix<double, NV, NV>;
  using MatrixVC = Eigen::Matrix<double, NV, NC>;
  using MatrixCC = Eigen::Matrix<double, NC, NC>;
  using MatrixCV = Eigen::Matrix<double, NC, NV>;

  KktSensitivities(int nv, int nc, const double* Minv, const double* Y, const double* Lambda_inv)
      : nv_(nv), nc_(nc), L_(Eigen::Map<const MatrixCC>(Lambda_inv, nc, nc)) {
    const Eigen::Map<const MatrixVC> Ym(Y, nv, nc);
    G_.noalias() = Ym * L_;
    K_ = Eigen::Map<const MatrixVV>(Minv, nv, nv);
    K_.noalias() -= G_ * Ym.transpose();
  }

  // Sensitivities to one parameter block of `cols` columns (R1: nv x cols, R2: nc x cols).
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
  MatrixCC L_;
  MatrixVC G_;
  MatrixVV K_;
};

}  // namespace codegen::support
