// Band-4 spherical harmonics of the cubic quartic and their rotations (docs/framefield.md).
// Convention: D(R) c are the coefficients of f(R^T x) when c are those of f, so D(AB) = D(A) D(B) and
// D(R) h0 describes the frame whose axes are the columns of R.
#include <cmath>
#include <vector>

#include <Eigen/Eigenvalues>

#include "dualblock/frame/frame_math.h"

namespace dualblock {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Homogeneous quartic monomials x^a y^b z^c (a + b + c = 4), in a fixed order.
struct Monomial {
  int e[3];
};
constexpr int kMonomials = 15;
constexpr std::array<Monomial, kMonomials> kMono = {{{{4, 0, 0}}, {{3, 1, 0}}, {{3, 0, 1}}, {{2, 2, 0}}, {{2, 1, 1}},
                                                    {{2, 0, 2}}, {{1, 3, 0}}, {{1, 2, 1}}, {{1, 1, 2}}, {{1, 0, 3}},
                                                    {{0, 4, 0}}, {{0, 3, 1}}, {{0, 2, 2}}, {{0, 1, 3}}, {{0, 0, 4}}}};
constexpr int mono_index(int a, int b, int c) {
  for (int j = 0; j < kMonomials; ++j) {
    if (kMono[j].e[0] == a && kMono[j].e[1] == b && kMono[j].e[2] == c) return j;
  }
  return -1;
}

using Poly4 = Eigen::Matrix<double, kMonomials, 1>;
using Mat9x15 = Eigen::Matrix<double, 9, kMonomials>;

// Y_m written as homogeneous quartics (harmonic polynomials): Y_m(x) for any x, not only unit x.
struct Term {
  double k;
  int a, b, c;
};
Poly4 y_poly(int m) {
  const double k0 = 0.75 * std::sqrt(35 / kPi), k1 = 0.75 * std::sqrt(35 / (2 * kPi)), k2 = 0.75 * std::sqrt(5 / kPi),
               k3 = 0.75 * std::sqrt(5 / (2 * kPi)), k4 = (3.0 / 16) * std::sqrt(1 / kPi),
               k6 = 0.375 * std::sqrt(5 / kPi), k8 = (3.0 / 16) * std::sqrt(35 / kPi);
  std::vector<Term> t;
  switch (m) {
    case 0: t = {{k0, 3, 1, 0}, {-k0, 1, 3, 0}}; break;
    case 1: t = {{3 * k1, 2, 1, 1}, {-k1, 0, 3, 1}}; break;
    case 2: t = {{6 * k2, 1, 1, 2}, {-k2, 3, 1, 0}, {-k2, 1, 3, 0}}; break;
    case 3: t = {{4 * k3, 0, 1, 3}, {-3 * k3, 2, 1, 1}, {-3 * k3, 0, 3, 1}}; break;
    case 4:
      t = {{3 * k4, 4, 0, 0}, {3 * k4, 0, 4, 0}, {8 * k4, 0, 0, 4}, {6 * k4, 2, 2, 0}, {-24 * k4, 2, 0, 2},
           {-24 * k4, 0, 2, 2}};
      break;
    case 5: t = {{4 * k3, 1, 0, 3}, {-3 * k3, 3, 0, 1}, {-3 * k3, 1, 2, 1}}; break;
    case 6: t = {{6 * k6, 2, 0, 2}, {-6 * k6, 0, 2, 2}, {-k6, 4, 0, 0}, {k6, 0, 4, 0}}; break;
    case 7: t = {{k1, 3, 0, 1}, {-3 * k1, 1, 2, 1}}; break;
    default: t = {{k8, 4, 0, 0}, {-6 * k8, 2, 2, 0}, {k8, 0, 4, 0}}; break;
  }
  Poly4 p = Poly4::Zero();
  for (const Term& term : t) p[mono_index(term.a, term.b, term.c)] += term.k;
  return p;
}

double double_factorial(int n) {
  double r = 1;
  for (int i = n; i > 1; i -= 2) r *= i;
  return r;
}
// Integral of x^a y^b z^c over the unit sphere (closed form).
double sphere_monomial_integral(int a, int b, int c) {
  if (a % 2 || b % 2 || c % 2) return 0;
  return 4 * kPi * double_factorial(a - 1) * double_factorial(b - 1) * double_factorial(c - 1) /
         double_factorial(a + b + c + 1);
}

// sqrt(|band-4 part of x^4+y^4+z^4|^2 on the sphere) = 8 sqrt(pi) / (5 sqrt(21)): normalises h0.
const double kQuarticNorm = 8 * std::sqrt(kPi) / (5 * std::sqrt(21.0));

struct QuarticTables {
  Mat9x15 to_sh;  // band-4 coefficients of a quartic given by its monomial coefficients
  Mat9x15 y;      // rows: monomial coefficients of Y_m
};
const QuarticTables& quartic_tables() {
  static const QuarticTables tables = [] {
    QuarticTables t;
    for (int m = 0; m < 9; ++m) t.y.row(m) = y_poly(m).transpose();
    for (int m = 0; m < 9; ++m) {
      for (int j = 0; j < kMonomials; ++j) {
        double s = 0;
        for (int i = 0; i < kMonomials; ++i) {
          if (t.y(m, i) == 0) continue;
          s += t.y(m, i) * sphere_monomial_integral(kMono[i].e[0] + kMono[j].e[0], kMono[i].e[1] + kMono[j].e[1],
                                                    kMono[i].e[2] + kMono[j].e[2]);
        }
        t.to_sh(m, j) = s;
      }
    }
    return t;
  }();
  return tables;
}

// Same table with the multinomial 4!/(a!b!c!) of (r.x)^4 and 1/|quartic| folded in.
const Mat9x15& axis_power_to_sh() {
  static const Mat9x15 table = [] {
    const double fact[5] = {1, 1, 2, 6, 24};
    Mat9x15 t = quartic_tables().to_sh;
    for (int j = 0; j < kMonomials; ++j) {
      t.col(j) *= 24.0 / (fact[kMono[j].e[0]] * fact[kMono[j].e[1]] * fact[kMono[j].e[2]]) / kQuarticNorm;
    }
    return t;
  }();
  return table;
}

// cos(k a), sin(k a) for k = 0..4 from one sincos (angle addition).
struct Harmonics {
  double c[5], s[5];
};
Harmonics harmonics(double a) {
  Harmonics h;
  h.c[0] = 1;
  h.s[0] = 0;
  h.c[1] = std::cos(a);
  h.s[1] = std::sin(a);
  for (int k = 2; k <= 4; ++k) {
    h.c[k] = h.c[k - 1] * h.c[1] - h.s[k - 1] * h.s[1];
    h.s[k] = h.s[k - 1] * h.c[1] + h.c[k - 1] * h.s[1];
  }
  return h;
}

void rotate_z_in_place(SH9& c, const Harmonics& h) {
  for (int k = 1; k <= 4; ++k) {
    const double lo = c[4 - k], hi = c[4 + k];
    c[4 - k] = h.c[k] * lo + h.s[k] * hi;
    c[4 + k] = h.c[k] * hi - h.s[k] * lo;
  }
}

// R = Rz(alpha) Ry(beta) Rz(gamma). alpha comes from the third column, then gamma and beta from
// M = Rz(-alpha) R = Ry(beta) Rz(gamma), whose entries stay O(1): no special case at the poles
// (beta = 0 or pi, where alpha is arbitrary) and no loss of accuracy near them.
struct Zyz {
  double alpha, beta, gamma;
};
Zyz zyz_angles(const Eigen::Matrix3d& r) {
  Zyz z;
  z.alpha = std::atan2(r(1, 2), r(0, 2));
  const double ca = std::cos(z.alpha), sa = std::sin(z.alpha);
  z.beta = std::atan2(ca * r(0, 2) + sa * r(1, 2), r(2, 2));
  z.gamma = std::atan2(ca * r(1, 0) - sa * r(0, 0), ca * r(1, 1) - sa * r(0, 1));
  return z;
}

}  // namespace

SH9 sh_basis(const Eigen::Vector3d& u) {
  const double x = u[0], y = u[1], z = u[2];
  const double x2 = x * x, y2 = y * y, z2 = z * z;
  SH9 b;
  b[0] = 0.75 * std::sqrt(35 / kPi) * x * y * (x2 - y2);
  b[1] = 0.75 * std::sqrt(35 / (2 * kPi)) * z * y * (3 * x2 - y2);
  b[2] = 0.75 * std::sqrt(5 / kPi) * x * y * (7 * z2 - 1);
  b[3] = 0.75 * std::sqrt(5 / (2 * kPi)) * z * y * (7 * z2 - 3);
  b[4] = (3.0 / 16) * std::sqrt(1 / kPi) * (35 * z2 * z2 - 30 * z2 + 3);
  b[5] = 0.75 * std::sqrt(5 / (2 * kPi)) * z * x * (7 * z2 - 3);
  b[6] = 0.375 * std::sqrt(5 / kPi) * (x2 - y2) * (7 * z2 - 1);
  b[7] = 0.75 * std::sqrt(35 / (2 * kPi)) * z * x * (x2 - 3 * y2);
  b[8] = (3.0 / 16) * std::sqrt(35 / kPi) * (x2 * x2 - 6 * x2 * y2 + y2 * y2);
  return b;
}

SH9 sh_reference() {
  SH9 h = SH9::Zero();
  h[4] = std::sqrt(7.0 / 12);
  h[8] = std::sqrt(5.0 / 12);
  return h;
}

SH9 sh_rotate_z(const SH9& c, double alpha) {
  SH9 r = c;
  rotate_z_in_place(r, harmonics(alpha));
  return r;
}

const Mat9& sh_x90() {
  // The doc's closed form; ShRotation.X90ByQuadratureMatchesClosedForm builds it by quadrature.
  static const Mat9 x90 = [] {
    const double s2 = std::sqrt(2.0), s5 = std::sqrt(5.0), s7 = std::sqrt(7.0), s14 = std::sqrt(14.0),
                 s35 = std::sqrt(35.0);
    Mat9 m = Mat9::Zero();
    m(0, 5) = s14 / 4, m(0, 7) = -s2 / 4;
    m(1, 1) = -0.75, m(1, 3) = s7 / 4;
    m(2, 5) = s2 / 4, m(2, 7) = s14 / 4;
    m(3, 1) = s7 / 4, m(3, 3) = 0.75;
    m(4, 4) = 0.375, m(4, 6) = s5 / 4, m(4, 8) = s35 / 8;
    m(5, 0) = -s14 / 4, m(5, 2) = -s2 / 4;
    m(6, 4) = s5 / 4, m(6, 6) = 0.5, m(6, 8) = -s7 / 4;
    m(7, 0) = s2 / 4, m(7, 2) = -s14 / 4;
    m(8, 4) = s35 / 8, m(8, 6) = -s7 / 4, m(8, 8) = 0.125;
    return m;
  }();
  return x90;
}

SH9 sh_generator(int axis, const SH9& c) {
  static const double r2 = std::sqrt(2.0), r35 = std::sqrt(3.5), r45 = std::sqrt(4.5), r10 = std::sqrt(10.0);
  SH9 e;
  switch (axis) {
    case 0:
      e << -r2 * c[7], -r2 * c[8] - r35 * c[6], -r35 * c[7] - r45 * c[5], -r45 * c[6] - r10 * c[4], r10 * c[3],
          r45 * c[2], r35 * c[1] + r45 * c[3], r2 * c[0] + r35 * c[2], r2 * c[1];
      break;
    case 1:
      e << r2 * c[1], -r2 * c[0] + r35 * c[2], -r35 * c[1] + r45 * c[3], -r45 * c[2], -r10 * c[5],
          -r45 * c[6] + r10 * c[4], -r35 * c[7] + r45 * c[5], -r2 * c[8] + r35 * c[6], r2 * c[7];
      break;
    default:
      e << 4 * c[8], 3 * c[7], 2 * c[6], c[5], 0, -c[3], -2 * c[2], -3 * c[1], -4 * c[0];
      break;
  }
  return e;
}

namespace {
// D(R) c = Rz(alpha) X90^T Rz(beta) X90 Rz(gamma) c.
struct ZyzHarmonics {
  Harmonics alpha, beta, gamma;
};
ZyzHarmonics zyz_harmonics(const Eigen::Matrix3d& rotation, double sign) {
  const Zyz a = zyz_angles(rotation);
  return {harmonics(sign * a.alpha), harmonics(sign * a.beta), harmonics(sign * a.gamma)};
}
SH9 apply_zyz(const ZyzHarmonics& h, SH9 r) {
  const Mat9& x90 = sh_x90();
  rotate_z_in_place(r, h.gamma);
  r = x90 * r;
  rotate_z_in_place(r, h.beta);
  r = x90.transpose() * r;
  rotate_z_in_place(r, h.alpha);
  return r;
}
// D(R)^T c = Rz(-gamma) X90^T Rz(-beta) X90 Rz(-alpha) c, with h holding the negated angles.
SH9 apply_zyz_inverse(const ZyzHarmonics& h, SH9 r) {
  const Mat9& x90 = sh_x90();
  rotate_z_in_place(r, h.alpha);
  r = x90 * r;
  rotate_z_in_place(r, h.beta);
  r = x90.transpose() * r;
  rotate_z_in_place(r, h.gamma);
  return r;
}
}  // namespace

SH9 sh_rotate(const Eigen::Matrix3d& rotation, const SH9& c) { return apply_zyz(zyz_harmonics(rotation, 1), c); }

SH9 sh_rotate_inverse(const Eigen::Matrix3d& rotation, const SH9& c) {
  return apply_zyz_inverse(zyz_harmonics(rotation, -1), c);
}

Mat9 sh_rotation_matrix(const Eigen::Matrix3d& rotation) {
  const ZyzHarmonics h = zyz_harmonics(rotation, 1);
  Mat9 d;
  for (int j = 0; j < 9; ++j) d.col(j) = apply_zyz(h, SH9::Unit(j));
  return d;
}

SH9 sh_rotate_exp(const Eigen::Vector3d& omega, const SH9& c) {
  // D is a homomorphism, so expm(sum omega_k E_k) = D(exp([omega]x)): exact without a 9x9 expm.
  const double angle = omega.norm();
  if (angle == 0) return c;
  return sh_rotate(Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix(), c);
}

SH9 sh_of_rotation(const Eigen::Matrix3d& rotation) {
  // f(R^T x) = sum_i (r_i . x)^4: accumulate the monomials of the three axis powers.
  Poly4 s = Poly4::Zero();
  for (int i = 0; i < 3; ++i) {
    const double a = rotation(0, i), b = rotation(1, i), c = rotation(2, i);
    const double a2 = a * a, b2 = b * b, c2 = c * c;
    s[0] += a2 * a2;
    s[1] += a2 * a * b;
    s[2] += a2 * a * c;
    s[3] += a2 * b2;
    s[4] += a2 * b * c;
    s[5] += a2 * c2;
    s[6] += a * b2 * b;
    s[7] += a * b2 * c;
    s[8] += a * b * c2;
    s[9] += a * c2 * c;
    s[10] += b2 * b2;
    s[11] += b2 * b * c;
    s[12] += b2 * c2;
    s[13] += b * c2 * c;
    s[14] += c2 * c2;
  }
  return axis_power_to_sh() * s;
}

Eigen::Matrix3d rotation_from_sh(const SH9& q) {
  const double norm = q.norm();
  if (!(norm > 0)) return Eigen::Matrix3d::Identity();
  // p(x) = c|x|^4 + sum q_m Y_m(x) with q normalised, c = sqrt(189) / (8 sqrt(pi)): for q = D(R) h0,
  // p = sum_i (r_i . x)^4 / |quartic| exactly, whose Hessian is 12/|quartic| sum_i (r_i . x)^2 r_i r_i^T.
  const double c = std::sqrt(189.0) / (8 * std::sqrt(kPi));
  Poly4 p = quartic_tables().y.transpose() * (q / norm);
  p[mono_index(4, 0, 0)] += c, p[mono_index(0, 4, 0)] += c, p[mono_index(0, 0, 4)] += c;
  p[mono_index(2, 2, 0)] += 2 * c, p[mono_index(2, 0, 2)] += 2 * c, p[mono_index(0, 2, 2)] += 2 * c;

  auto hessian = [&](const Eigen::Vector3d& x) {
    Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
    for (int j = 0; j < kMonomials; ++j) {
      if (p[j] == 0) continue;
      for (int u = 0; u < 3; ++u) {
        for (int v = u; v < 3; ++v) {
          int e[3] = {kMono[j].e[0], kMono[j].e[1], kMono[j].e[2]};
          double k = e[u];
          --e[u];
          k *= e[v];
          --e[v];
          if (k == 0) continue;
          h(u, v) += p[j] * k * std::pow(x[0], e[0]) * std::pow(x[1], e[1]) * std::pow(x[2], e[2]);
        }
      }
    }
    return Eigen::Matrix3d(h.selfadjointView<Eigen::Upper>());
  };
  // Sum_k lambda_k H(s_k) = 12 T:(S diag(lambda) S^T) with T the quartic's tensor: for an exact frame
  // it is diagonal in the frame's axes whatever S, with eigenvalues r_i^T S diag(lambda) S^T r_i.
  // S = the current estimate makes those eigenvalues (1,2,3): well separated.
  auto contracted = [&](const Eigen::Matrix3d& s) {
    return Eigen::Matrix3d(1 * hessian(s.col(0)) + 2 * hessian(s.col(1)) + 3 * hessian(s.col(2)));
  };
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  Eigen::Matrix3d best = Eigen::Matrix3d::Identity();
  double best_gap = -1;
  // A few fixed starts: one of them separates the eigenvalues whatever the frame.
  const Eigen::Matrix3d starts[3] = {
      Eigen::Matrix3d::Identity(),
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix(),
      Eigen::AngleAxisd(1.9, Eigen::Vector3d(-2, 1, 0.5).normalized()).toRotationMatrix()};
  for (const Eigen::Matrix3d& s : starts) {
    eig.compute(contracted(s));
    const Eigen::Vector3d l = eig.eigenvalues();
    const double gap = std::min(l[1] - l[0], l[2] - l[1]) / (std::abs(l[2] - l[0]) + 1e-300);
    if (gap > best_gap) best_gap = gap, best = eig.eigenvectors();
  }
  for (int it = 0; it < 3; ++it) {
    eig.compute(contracted(best));
    best = eig.eigenvectors();
  }
  if (best.determinant() < 0) best.col(2) = -best.col(2);
  return best;
}

}  // namespace dualblock
