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
// All of it in balanced coordinates w = [x, e^, eps ebar^] (the 1/eps^2 row would otherwise
// dominate every norm).
//
// e^{A tau} is applied through the spectrum, computed once per agent (the roots of the
// characteristic cubic in closed form, the separated one polished by Newton; c and s then follow
// from the trace and the principal minors, not from eigenvectors). A is real 3x3: one real
// eigenvalue l (the one farthest from the other two) and a pair c +- sqrt(s) (c, s real; s < 0
// for a complex pair; s ~ 0 where the observer's two poles nearly coincide - exactly double
// at -1/eps for an integrator plant without model error - and the eigenvectors are useless).
// The quadratic that interpolates e^{tau z} on the spectrum (Hermite at a double root) is
//     r(z) + kappa q(z),   r(z) = e^{c tau} [C + tau S (z - c)],   q(z) = (z - c)^2 - s,
//     C = cosh(tau sqrt(s)),  S = sinh(tau sqrt(s)) / (tau sqrt(s))  (cos, sin for s < 0),
//     kappa = (e^{l tau} - r(l)) / q(l),
// and e^{A tau} = r(A) + kappa q(A) by Cayley-Hamilton. C and S are entire in s (series at
// s tau^2 ~ 0), so the split of a double pole costs no digits; per interval it is three
// scalar exponentials (or an exponential and a sine/cosine) and two 3x3 products applied to a
// vector, instead of a Pade approximant with scaling and squaring (Eigen's MatrixFunctions:
// 213 against 42 ns per propagation in bench_driver's propagate/*). Where l is not well
// separated from the pair (a near-triple eigenvalue: ||q(A)|| / |q(l)| > kMaxAmplification)
// the digits would go, and the propagator uses Eigen's matrix exponential instead (Higham's
// scaling and squaring, Pade degree 3 to 13).
// tests/linear_propagator_test.cpp checks both against a long double Taylor reference of the
// augmented 5x5 system.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <optional>
#include <unsupported/Eigen/MatrixFunctions>

namespace etopt::detail {

class LinearPropagator {
 public:
  /// Digits the spectral form may lose to a poorly separated eigenvalue (||q(A)|| / |q(l)|)
  /// before the propagator falls back to the general matrix exponential.
  static constexpr double kMaxAmplification = 1e3;

  /// Builds the propagator, or returns nullopt when A is (numerically) singular, in which
  /// case the caller keeps the general stepper. allow_spectral = false: always the general
  /// matrix exponential (for comparisons).
  static std::optional<LinearPropagator> make(double a, double b, double ta, double tb, double eps,
                                              double k1, double k2, double alpha,
                                              bool allow_spectral = true) {
    LinearPropagator p;
    p.eps_ = eps;
    p.inv_eps_ = 1.0 / eps;
    Eigen::Matrix3d A;
    A << ta, (tb / b) * (alpha - a), -tb / b,  //
        k1 / eps, alpha - k1 / eps, 0.0,       //
        k2 / (eps * eps), -k2 / (eps * eps), 0.0;
    Eigen::Vector3d B(0.0, -k1 / eps, -k2 / (eps * eps));
    // balance: w = D^-1 z, D = diag(1, 1, 1/eps)
    const Eigen::Vector3d d(1.0, 1.0, 1.0 / eps);
    const Eigen::Matrix3d Aw = d.cwiseInverse().asDiagonal() * A * d.asDiagonal();
    const Eigen::Vector3d Bw = d.cwiseInverse().asDiagonal() * B;
    // A 3x3 is inverted in closed form (cofactors); its reciprocal condition number in the
    // 1-norm is then exact rather than estimated.
    Eigen::Matrix3d inv;
    double det = 0.0;
    bool invertible = false;
    Aw.computeInverseAndDetWithCheck(inv, det, invertible, 0.0);
    if (!invertible || !inv.allFinite()) return std::nullopt;
    const double rcond = 1.0 / (Aw.cwiseAbs().colwise().sum().maxCoeff() *
                                inv.cwiseAbs().colwise().sum().maxCoeff());
    if (!(rcond >= 1e-12)) return std::nullopt;
    p.P_ = -(inv * Bw);
    p.Q_ = inv * p.P_;
    if (!p.P_.allFinite() || !p.Q_.allFinite()) return std::nullopt;
    if (!allow_spectral || !p.spectral_form(Aw)) {
      p.spectral_ = false;
      p.M_ = Aw;  // the general exponential works on A itself
    }
    return p;
  }

  /// z(t0 + tau) from z(t0) = z0 (unbalanced coordinates) with y(t0) = y0, y(t0 + tau) = y1
  /// and slope g.
  Eigen::Vector3d propagate(const Eigen::Vector3d& z0, double tau, double y0, double y1, double g) {
    const Eigen::Vector3d w0(z0[0], z0[1], z0[2] * eps_);
    const Eigen::Vector3d v = w0 - P_ * y0 - Q_ * g;
    const Eigen::Vector3d w = P_ * y1 + Q_ * g + apply_exponential(tau, v);
    return {w[0], w[1], w[2] * inv_eps_};  // a division here was ~20 % of propagate()
  }

  /// e^{A tau} v in balanced coordinates.
  Eigen::Vector3d apply_exponential(double tau, const Eigen::Vector3d& v) {
    if (tau != last_tau_) {
      if (spectral_)
        coefficients(tau);
      else
        E_ = (M_ * tau).exp();
      last_tau_ = tau;
      formed_ = false;
    } else if (spectral_ && !formed_) {
      // The same interval again (uniform gamma: every interval is gamma long): form
      // e^{A tau} once, then one matrix-vector product per propagation instead of two.
      E_ = c1_ * M_ + kappa_ * (M_ * M_);
      E_.diagonal().array() += c0_ - kappa_ * s_;
      formed_ = true;
    }
    if (!spectral_ || formed_) return E_ * v;
    const Eigen::Vector3d mv = M_ * v;
    return c0_ * v + c1_ * mv + kappa_ * (M_ * mv - s_ * v);
  }

  /// True when e^{A tau} is applied through the spectrum, false on the general exponential.
  bool spectral() const noexcept { return spectral_; }
  /// s of the eigenvalue pair c +- sqrt(s) (negative: a complex pair; spectral form only).
  double pair_discriminant() const noexcept { return s_; }

 private:
  LinearPropagator() = default;

  /// Splits the spectrum of A into l and the pair (c, s); false where the form would lose
  /// digits (or the eigenvalues could not be computed).
  bool spectral_form(const Eigen::Matrix3d& A) {
    // characteristic polynomial z^3 - tr z^2 + m2 z - det
    const double tr = A.trace();
    const double m2 = A(0, 0) * A(1, 1) - A(0, 1) * A(1, 0) + A(0, 0) * A(2, 2) -
                      A(0, 2) * A(2, 0) + A(1, 1) * A(2, 2) - A(1, 2) * A(2, 1);
    const double det = A.determinant();
    const std::optional<double> root = separated_root(tr, m2, det);
    if (!root) return false;
    double l = *root;
    // polish l by Newton
    for (int it = 0; it < 3; ++it) {
      const double f = ((l - tr) * l + m2) * l - det;
      const double df = (3.0 * l - 2.0 * tr) * l + m2;
      if (!(df != 0.0)) break;
      const double next = l - f / df;
      if (!std::isfinite(next)) break;
      l = next;
    }
    // (z - l)(z^2 - 2 c z + q0): 2 c = tr - l, q0 = m2 - 2 c l
    c_ = 0.5 * (tr - l);
    const double q0 = m2 - 2.0 * c_ * l;
    s_ = c_ * c_ - q0;
    l_ = l;
    ql_ = (l - c_) * (l - c_) - s_;
    M_ = A - c_ * Eigen::Matrix3d::Identity();
    const Eigen::Matrix3d q = M_ * M_ - s_ * Eigen::Matrix3d::Identity();
    const double amplification = q.lpNorm<Eigen::Infinity>() / std::abs(ql_);
    return std::isfinite(c_) && std::isfinite(s_) && std::isfinite(ql_) && ql_ != 0.0 &&
           amplification <= kMaxAmplification;
  }

  /// The root of z^3 - tr z^2 + m2 z - det that is not one of the pair: the real root when the
  /// other two are complex, else the one farthest from the other two (the pair is the closest
  /// two). Cardano's formula in its cancellation-free form for one real root, the trigonometric
  /// form for three; accurate to the scale of the roots, which is all the Newton polish that
  /// follows needs (and the amplification test catches a near-triple root). nullopt for
  /// non-finite coefficients.
  static std::optional<double> separated_root(double tr, double m2, double det) {
    // z = t + tr / 3: t^3 + p t + q = 0
    const double shift = tr / 3.0;
    const double p = m2 - tr * shift;
    const double q = -det + shift * m2 - 2.0 * shift * shift * shift;
    if (!std::isfinite(p) || !std::isfinite(q)) return std::nullopt;
    const double D = 0.25 * q * q + p * p * p / 27.0;
    if (D > 0.0) {  // one real root
      const double u = std::cbrt(-0.5 * q - std::copysign(std::sqrt(D), q));
      return shift + (u != 0.0 ? u - p / (3.0 * u) : 0.0);
    }
    if (!(p < 0.0)) return shift;  // p = q = 0: a triple root
    const double r = 2.0 * std::sqrt(-p / 3.0);
    const double cos3 = std::clamp(3.0 * q / (p * r), -1.0, 1.0);
    const double phi = std::acos(cos3) / 3.0;
    constexpr double kThird = 2.0943951023931954923;  // 2 pi / 3
    double t[3] = {r * std::cos(phi), r * std::cos(phi - kThird), r * std::cos(phi + kThird)};
    std::sort(t, t + 3);
    return shift + ((t[1] - t[0] < t[2] - t[1]) ? t[2] : t[0]);
  }

  /// c0_, c1_, kappa_ of e^{A tau} = c0 I + c1 M + kappa (M^2 - s I), M = A - c I.
  void coefficients(double tau) {
    const double w = s_ * tau * tau;  // (tau sqrt(s))^2
    const double x = std::sqrt(std::abs(w));
    if (w > 0.25) {  // well separated real pair: its two exponentials directly
      const double r = std::sqrt(s_);
      const double ep = std::exp((c_ + r) * tau), em = std::exp((c_ - r) * tau);
      c0_ = 0.5 * (ep + em);
      c1_ = 0.5 * (ep - em) / r;
    } else {
      double C, S;  // cosh(x), sinh(x)/x (cos, sin for w < 0)
      if (x < 1e-4) {
        C = 1.0 + w * (0.5 + w / 24.0);
        S = 1.0 + w * (1.0 / 6.0 + w / 120.0);
      } else if (w > 0) {
        C = std::cosh(x);
        S = std::sinh(x) / x;
      } else {
        C = std::cos(x);
        S = std::sin(x) / x;
      }
      const double e = std::exp(c_ * tau);
      c0_ = e * C;
      c1_ = e * tau * S;
    }
    kappa_ = (std::exp(l_ * tau) - c0_ - c1_ * (l_ - c_)) / ql_;
  }

  // What a spectral propagation over a new interval reads comes first (202 bytes: four or five
  // cache lines); E_ only on a repeated interval or the general exponential.
  Eigen::Matrix3d M_;  ///< A - c I (spectral), A (general exponential)
  Eigen::Vector3d P_, Q_;
  double c_ = 0.0, s_ = 0.0, l_ = 0.0, ql_ = 1.0;
  double c0_ = 1.0, c1_ = 0.0, kappa_ = 0.0;
  double eps_ = 1.0, inv_eps_ = 1.0;
  double last_tau_ = -1.0;
  bool spectral_ = true;
  bool formed_ = false;  ///< spectral: E_ holds e^{A last_tau_} (formed on the first repeat)
  Eigen::Matrix3d E_;    ///< e^{A tau} at last_tau_ (general exponential; spectral: on a repeat)
};

}  // namespace etopt::detail
