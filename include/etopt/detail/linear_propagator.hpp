// etopt/detail/linear_propagator.hpp - exact propagation of a linear plant under LADRC.
//
// For p(x) = a x, gain b, truth dx/dt = ta x + tb u (LinearCoefficients) the closed loop of
// [dynamic], [e_definition] and [controller] is, with z = [x, e^, ebar^] and input y(t):
//     u = ((alpha - a) e^ - ebar^) / b
//     z' = A z + B y,   A = [[ta, (tb/b)(alpha - a), -tb/b],
//                            [k1/eps, alpha - k1/eps, 0],
//                            [k2/eps^2, -k2/eps^2, 0]],   B = [0, -k1/eps, -k2/eps^2]^T.
// Between kinks y(t) = y0 + g (t - t0), whose particular solution is z_p = P y + Q g with
// P = -A^-1 B, Q = A^-1 P, so
//     z(t0 + tau) = P y(t0 + tau) + Q g + e^{A tau} (z(t0) - P y0 - Q g).
// e^{A tau} is Eigen's matrix exponential (unsupported/Eigen/MatrixFunctions: Higham's
// scaling and squaring with a Pade approximant of degree 3 to 13 chosen by the norm), in
// balanced coordinates w = [x, e^, eps ebar^] (the 1/eps^2 row would otherwise dominate the
// norm). Measured against a long double Taylor reference for Example 1's plants: relative
// error 2e-16 at the usual intervals (||A tau|| ~ 4 - 9), 3e-15 at ||A tau|| = 31.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <optional>
#include <unsupported/Eigen/MatrixFunctions>

namespace etopt::detail {

class LinearPropagator {
 public:
  /// Builds the propagator, or returns nullopt when A is (numerically) singular, in which
  /// case the caller keeps the general stepper.
  static std::optional<LinearPropagator> make(double a, double b, double ta, double tb, double eps,
                                              double k1, double k2, double alpha) {
    LinearPropagator p;
    p.eps_ = eps;
    Eigen::Matrix3d A;
    A << ta, (tb / b) * (alpha - a), -tb / b,  //
        k1 / eps, alpha - k1 / eps, 0.0,       //
        k2 / (eps * eps), -k2 / (eps * eps), 0.0;
    Eigen::Vector3d B(0.0, -k1 / eps, -k2 / (eps * eps));
    // balance: w = D^-1 z, D = diag(1, 1, 1/eps)
    const Eigen::Vector3d d(1.0, 1.0, 1.0 / eps);
    p.A_ = d.cwiseInverse().asDiagonal() * A * d.asDiagonal();
    const Eigen::Vector3d Bw = d.cwiseInverse().asDiagonal() * B;
    Eigen::FullPivLU<Eigen::Matrix3d> lu(p.A_);
    if (!lu.isInvertible() || lu.rcond() < 1e-12) return std::nullopt;
    p.P_ = -lu.solve(Bw);
    p.Q_ = lu.solve(p.P_);
    if (!p.P_.allFinite() || !p.Q_.allFinite()) return std::nullopt;
    return p;
  }

  /// z(t0 + tau) from z(t0) = z0 (unbalanced coordinates) with y(t0) = y0, y(t0 + tau) = y1
  /// and slope g.
  Eigen::Vector3d propagate(const Eigen::Vector3d& z0, double tau, double y0, double y1, double g) {
    if (tau != last_tau_) {
      E_ = (A_ * tau).exp();
      last_tau_ = tau;
    }
    const Eigen::Vector3d w0(z0[0], z0[1], z0[2] * eps_);
    const Eigen::Vector3d w = P_ * y1 + Q_ * g + E_ * (w0 - P_ * y0 - Q_ * g);
    return {w[0], w[1], w[2] / eps_};
  }

 private:
  LinearPropagator() = default;
  Eigen::Matrix3d A_, E_;
  Eigen::Vector3d P_, Q_;
  double eps_ = 1.0;
  double last_tau_ = -1.0;
};

}  // namespace etopt::detail
