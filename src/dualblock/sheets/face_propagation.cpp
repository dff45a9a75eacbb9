// Algorithm 2's field approximation inside one face: the sheet's trace in the face plane, integrated
// by 4th-order Runge-Kutta from a cut on one edge until it leaves the face through another.
#include <algorithm>
#include <cmath>

#include "dualblock/sheets/sheet_engine.h"

namespace dualblock::sheet_detail {
namespace {

using Q4 = std::array<double, 4>;  // (w, x, y, z), not necessarily unit

Q4 coeffs(const Eigen::Quaterniond& q) { return {q.w(), q.x(), q.y(), q.z()}; }

// Column k of the rotation of q / |q| (no square root: products divided by |q|^2).
Vec3 column(const Q4& q, int k) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  const double s = 2.0 / (w * w + x * x + y * y + z * z);
  switch (k) {
    case 0: return {1 - s * (y * y + z * z), s * (x * y + w * z), s * (x * z - w * y)};
    case 1: return {s * (x * y - w * z), 1 - s * (x * x + z * z), s * (y * z + w * x)};
    default: return {s * (x * z + w * y), s * (y * z - w * x), 1 - s * (x * x + y * y)};
  }
}

}  // namespace

Vec3 closest_axis(const Eigen::Quaterniond& q, const Vec3& v) {
  const Q4 c = coeffs(q);
  Vec3 best{};
  double best_dot = -2;
  for (int k = 0; k < 3; ++k) {
    const Vec3 a = column(c, k);
    const double d = dot(a, v);
    if (std::abs(d) > best_dot) {
      best_dot = std::abs(d);
      best = d < 0 ? -1.0 * a : a;
    }
  }
  return normalized(best);
}

FaceTrace trace_face(const std::array<Vec3, 3>& corners, const std::array<Eigen::Quaterniond, 3>& frames, double s,
                     const Vec3& n_in, double step_fraction, int max_steps) {
  FaceTrace out;
  const Vec3& a = corners[0];
  const Vec3 e1 = corners[1] - a, e2 = corners[2] - a;
  const Vec3 fn_raw = cross(e1, e2);
  const double area2 = norm(fn_raw);
  if (!(area2 > 0)) return out;
  const Vec3 fn = (1.0 / area2) * fn_raw;
  const double g11 = dot(e1, e1), g12 = dot(e1, e2), g22 = dot(e2, e2);
  const double det = g11 * g22 - g12 * g12;
  if (!(det > 0)) return out;
  const double i11 = g22 / det, i12 = -g12 / det, i22 = g11 / det;
  // (du, dv) of a 3D vector in the face plane: barycentric rates of lambda_b = u and lambda_c = v.
  auto rates = [&](const Vec3& d) {
    const double r1 = dot(d, e1), r2 = dot(d, e2);
    return std::array<double, 2>{i11 * r1 + i12 * r2, i12 * r1 + i22 * r2};
  };
  const Q4 qa = coeffs(frames[0]), qb = coeffs(frames[1]), qc = coeffs(frames[2]);
  auto blend = [&](double u, double v) {
    const double wa = 1 - u - v;
    return Q4{wa * qa[0] + u * qb[0] + v * qc[0], wa * qa[1] + u * qb[1] + v * qc[1], wa * qa[2] + u * qb[2] + v * qc[2],
              wa * qa[3] + u * qb[3] + v * qc[3]};
  };
  // The axis matched to the incoming normal at the start, then followed continuously.
  int axis = 0;
  double sign = 1;
  {
    const Q4 q = blend(s, 0);
    double best = -1;
    for (int k = 0; k < 3; ++k) {
      const double d = dot(column(q, k), n_in);
      if (std::abs(d) > best) best = std::abs(d), axis = k, sign = d < 0 ? -1 : 1;
    }
  }
  auto normal_at = [&](double u, double v) { return sign * column(blend(u, v), axis); };
  bool degenerate = false;
  auto direction_at = [&](double u, double v, const Vec3& ref) {
    const Vec3 c = cross(normal_at(u, v), fn);
    const double l = norm(c);
    if (!(l > 1e-12)) {
      degenerate = true;
      return ref;
    }
    Vec3 d = (1.0 / l) * c;
    if (dot(d, ref) < 0) d = -1.0 * d;
    return d;
  };

  const double len = std::sqrt(std::max({g11, g22, dot(corners[2] - corners[1], corners[2] - corners[1])}));
  const double h_max = step_fraction * len;
  // Inward reference: the part of A->C orthogonal to A->B.
  const Vec3 inward = e2 - (g12 / g11) * e1;
  double u = s, v = 0;
  Vec3 ref = inward;
  for (int step = 0; step < max_steps; ++step) {
    const Vec3 k1 = direction_at(u, v, ref);
    if (degenerate) return out;
    const auto r1 = rates(k1);
    // Distance along k1 to the face boundary (barycentrics are linear along a straight line).
    const double la = 1 - u - v, lb = u, lc = v;
    const double da = -r1[0] - r1[1], db = r1[0], dc = r1[1];
    double s_exit = 1e300;
    if (da < 0) s_exit = std::min(s_exit, std::max(la, 0.0) / -da);
    if (db < 0) s_exit = std::min(s_exit, std::max(lb, 0.0) / -db);
    if (dc < 0) s_exit = std::min(s_exit, std::max(lc, 0.0) / -dc);
    // Overshoot the predicted exit slightly so that a step ends outside and the chord is cut.
    const double h = std::min(h_max, 1.05 * s_exit + 1e-9 * len);
    const Vec3 k2 = direction_at(u + 0.5 * h * r1[0], v + 0.5 * h * r1[1], k1);
    const auto r2 = rates(k2);
    const Vec3 k3 = direction_at(u + 0.5 * h * r2[0], v + 0.5 * h * r2[1], k2);
    const auto r3 = rates(k3);
    const Vec3 k4 = direction_at(u + h * r3[0], v + h * r3[1], k3);
    if (degenerate) return out;
    const auto r4 = rates(k4);
    const double un = u + h / 6 * (r1[0] + 2 * r2[0] + 2 * r3[0] + r4[0]);
    const double vn = v + h / 6 * (r1[1] + 2 * r2[1] + 2 * r3[1] + r4[1]);
    const double lan = 1 - un - vn, lbn = un, lcn = vn;
    out.steps = step + 1;
    if (lan < 0 || lbn < 0 || lcn < 0) {
      // First crossing along the chord (u, v) -> (un, vn).
      double best = 2;
      int which = -1;  // 0: lambda_b = 0 (edge A-C), 1: lambda_a = 0 (edge B-C), 2: back through A-B
      auto consider = [&](double l0, double l1, int id) {
        if (l1 < 0) {
          const double sigma = std::max(l0, 0.0) / (std::max(l0, 0.0) - l1);
          if (sigma < best) best = sigma, which = id;
        }
      };
      consider(lb, lbn, 0);
      consider(la, lan, 1);
      consider(lc, lcn, 2);
      if (which == 2) return out;  // the path turned back through its entry edge
      const double ue = u + best * (un - u), ve = v + best * (vn - v);
      out.ok = true;
      out.exit = which;
      out.tau = std::clamp(ve, 0.0, 1.0);
      out.normal = normalized(normal_at(ue, ve));
      return out;
    }
    u = un, v = vn;
    ref = k4;
  }
  return out;
}

}  // namespace dualblock::sheet_detail
