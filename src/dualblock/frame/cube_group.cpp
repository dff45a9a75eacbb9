// The cube group as quaternions, matching between frames, interpolation (docs/framefield.md,
// "Matching and interpolation").
#include <cmath>

#include "dualblock/frame/frame_math.h"

namespace dualblock {
namespace {

// Components in the order (w, x, y, z).
std::array<double, 4> wxyz(const Eigen::Quaterniond& q) { return {q.w(), q.x(), q.y(), q.z()}; }
Eigen::Quaterniond from_wxyz(const std::array<double, 4>& c) { return Eigen::Quaterniond(c[0], c[1], c[2], c[3]); }

// Rotation angle of a unit quaternion, accurate near 0 (acos is not).
double rotation_angle(const Eigen::Quaterniond& r) { return 2 * std::atan2(r.vec().norm(), std::abs(r.w())); }

}  // namespace

const std::array<Eigen::Quaterniond, 24>& cube_group() {
  // The binary octahedral group up to sign: 1 and the 180 deg axis turns (one nonzero component),
  // 90 deg axis turns and 180 deg diagonal turns (two components +-1/sqrt2), 120 deg turns about the
  // body diagonals (four components +-1/2). First nonzero component positive.
  static const std::array<Eigen::Quaterniond, 24> group = [] {
    std::array<Eigen::Quaterniond, 24> g;
    int n = 0;
    for (int i = 0; i < 4; ++i) {
      std::array<double, 4> c{0, 0, 0, 0};
      c[i] = 1;
      g[n++] = from_wxyz(c);
    }
    const double h = std::sqrt(0.5);
    for (int i = 0; i < 4; ++i) {
      for (int j = i + 1; j < 4; ++j) {
        for (double sj : {1.0, -1.0}) {
          std::array<double, 4> c{0, 0, 0, 0};
          c[i] = h, c[j] = sj * h;
          g[n++] = from_wxyz(c);
        }
      }
    }
    for (int s = 0; s < 8; ++s) {
      g[n++] = from_wxyz({0.5, s & 1 ? -0.5 : 0.5, s & 2 ? -0.5 : 0.5, s & 4 ? -0.5 : 0.5});
    }
    return g;
  }();
  return group;
}

Eigen::Quaterniond matched_image(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  // <a, b g> = <p, g'> with p = a* b and g' = conj(g) ranging over the group too; the best g' takes
  // the signs of p's components, so only the sorted magnitudes s_i = |p_i| matter.
  const std::array<double, 4> p = wxyz(a.conjugate() * b);
  const std::array<double, 4> s = {std::abs(p[0]), std::abs(p[1]), std::abs(p[2]), std::abs(p[3])};
  int i0 = 0;  // largest, then second largest (first index on ties: deterministic)
  for (int i = 1; i < 4; ++i) i0 = s[i] > s[i0] ? i : i0;
  int i1 = i0 == 0 ? 1 : 0;
  for (int i = 0; i < 4; ++i) i1 = (i != i0 && s[i] > s[i1]) ? i : i1;
  const double one = s[i0], two = (s[i0] + s[i1]) * std::sqrt(0.5), four = 0.5 * (s[0] + s[1] + s[2] + s[3]);
  auto sign = [](double v) { return v < 0 ? -1.0 : 1.0; };
  std::array<double, 4> g{0, 0, 0, 0};  // g' (with the signs of p)
  if (one >= two && one >= four) {
    g[i0] = sign(p[i0]);
  } else if (two >= four) {
    g[i0] = sign(p[i0]) * std::sqrt(0.5);
    g[i1] = sign(p[i1]) * std::sqrt(0.5);
  } else {
    for (int i = 0; i < 4; ++i) g[i] = 0.5 * sign(p[i]);
  }
  Eigen::Quaterniond image = b * from_wxyz(g).conjugate();
  if (a.dot(image) < 0) image.coeffs() = -image.coeffs();
  return image;
}

Match closest_image(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  Match m;
  m.image = matched_image(a, b);
  m.angle = rotation_angle(a.conjugate() * m.image);
  return m;
}

double frame_angle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) { return closest_image(a, b).angle; }

Eigen::Quaterniond interpolate_frames(const std::array<Eigen::Quaterniond, 4>& corners,
                                      const std::array<double, 4>& weights) {
  const Eigen::Quaterniond& ref = corners[0];
  Eigen::Vector4d sum = weights[0] * ref.coeffs();
  for (int i = 1; i < 4; ++i) {
    if (weights[i] == 0) continue;
    sum += weights[i] * closest_image(ref, corners[i]).image.coeffs();  // sign already fixed against ref
  }
  const double n = sum.norm();
  if (!(n > 0)) return ref;  // only for weights that cancel: nothing sensible to blend
  Eigen::Quaterniond r;
  r.coeffs() = sum / n;
  return r;
}

Eigen::Quaterniond interpolate_frames(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double t) {
  return interpolate_frames({a, b, a, a}, {1 - t, t, 0, 0});
}

}  // namespace dualblock
