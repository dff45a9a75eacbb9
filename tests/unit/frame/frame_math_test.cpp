// Every formula of docs/framefield.md that frame_math relies on, checked numerically: sphere
// quadrature (exact for these polynomial degrees), finite differences, brute force over the group.
#include "dualblock/frame/frame_math.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <ctime>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <unsupported/Eigen/MatrixFunctions>

namespace dualblock {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Quaterniond random_quaternion(std::mt19937& rng) {
  std::normal_distribution<double> n;
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  return q.normalized();
}
Eigen::Matrix3d random_rotation(std::mt19937& rng) { return random_quaternion(rng).toRotationMatrix(); }
SH9 random_sh(std::mt19937& rng) {
  std::normal_distribution<double> n;
  SH9 c;
  for (int i = 0; i < 9; ++i) c[i] = n(rng);
  return c;
}
Eigen::Vector3d random_unit(std::mt19937& rng) {
  std::normal_distribution<double> n;
  return Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
}
Eigen::Matrix3d rot(int axis, double angle) {
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
}
Eigen::Quaterniond quat(int axis, double angle) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d::Unit(axis)));
}
double max_abs(const Eigen::MatrixXd& m) { return m.cwiseAbs().maxCoeff(); }
// Rotation angle of a unit quaternion (accurate near 0).
double angle_of(const Eigen::Quaterniond& q) { return 2 * std::atan2(q.vec().norm(), std::abs(q.w())); }

// Gauss-Legendre in z times a uniform grid in phi: exact for polynomials on the sphere of degree
// < min(2n, m), here degree 8 (products of two band-4 functions).
struct SphereQuadrature {
  std::vector<Eigen::Vector3d> points;
  std::vector<double> weights;
};
SphereQuadrature sphere_quadrature(int n, int m) {
  SphereQuadrature q;
  for (int i = 0; i < n; ++i) {
    double z = std::cos(kPi * (i + 0.75) / (n + 0.5));
    double dp = 0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1, p1 = z;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
        p0 = p1, p1 = p2;
      }
      dp = n * (z * p1 - p0) / (z * z - 1);
      const double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-16) break;
    }
    const double w = 2 / ((1 - z * z) * dp * dp);
    const double s = std::sqrt(1 - z * z);
    for (int j = 0; j < m; ++j) {
      const double phi = 2 * kPi * j / m;
      q.points.emplace_back(s * std::cos(phi), s * std::sin(phi), z);
      q.weights.push_back(w * 2 * kPi / m);
    }
  }
  return q;
}
const SphereQuadrature& quadrature() {
  static const SphereQuadrature q = sphere_quadrature(12, 24);
  return q;
}
// Band-4 coefficients of f by quadrature.
template <class F>
SH9 coefficients(F f) {
  const SphereQuadrature& q = quadrature();
  SH9 c = SH9::Zero();
  for (std::size_t i = 0; i < q.points.size(); ++i) c += q.weights[i] * f(q.points[i]) * sh_basis(q.points[i]);
  return c;
}
// D(R) by quadrature: column j holds the coefficients of Y_j(R^T x).
Mat9 rotation_by_quadrature(const Eigen::Matrix3d& r) {
  const SphereQuadrature& q = quadrature();
  Mat9 d = Mat9::Zero();
  for (std::size_t i = 0; i < q.points.size(); ++i) {
    d += q.weights[i] * sh_basis(q.points[i]) * sh_basis(r.transpose() * q.points[i]).transpose();
  }
  return d;
}
Mat9 generator_matrix(int axis) {
  Mat9 e;
  for (int j = 0; j < 9; ++j) e.col(j) = sh_generator(axis, SH9::Unit(j));
  return e;
}
double value(const SH9& q, const Eigen::Quaterniond& r) {
  return q.normalized().dot(sh_of_rotation(r.toRotationMatrix()));
}

// ---------------------------------------------------------------- basis

TEST(ShBasis, GramMatrixIsIdentityByQuadrature) {
  const SphereQuadrature& q = quadrature();
  double area = 0;
  Mat9 gram = Mat9::Zero();
  for (std::size_t i = 0; i < q.points.size(); ++i) {
    area += q.weights[i];
    const SH9 y = sh_basis(q.points[i]);
    gram += q.weights[i] * y * y.transpose();
  }
  EXPECT_NEAR(area, 4 * kPi, 1e-12);
  EXPECT_LT(max_abs(gram - Mat9::Identity()), 1e-10);
}

TEST(ShBasis, ReferenceIsTheNormalisedCubicQuartic) {
  const SH9 c = coefficients([](const Eigen::Vector3d& x) { return x.array().pow(4).sum(); });
  EXPECT_LT(max_abs(c / c.norm() - sh_reference()), 1e-12);
  EXPECT_NEAR(sh_reference().norm(), 1, 1e-15);
  // x^4+y^4+z^4 = 3/5 + |c| h0.Y on the sphere: no band 2, and the doc's constant c = (3/5)/|c|.
  std::mt19937 rng(1);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d x = random_unit(rng);
    EXPECT_NEAR(x.array().pow(4).sum(), 0.6 + c.norm() * sh_reference().dot(sh_basis(x)), 1e-12);
  }
  EXPECT_NEAR(0.6 / c.norm(), std::sqrt(189.0) / 4 / (2 * std::sqrt(kPi)), 1e-12);
}

// ---------------------------------------------------------------- rotations

TEST(ShRotation, ZRotationMatchesRotatedPoints) {
  std::mt19937 rng(2);
  for (int t = 0; t < 6; ++t) {
    const SH9 c = random_sh(rng);
    const double alpha = std::uniform_real_distribution<double>(-kPi, kPi)(rng);
    const Eigen::Matrix3d r = rot(2, alpha);
    const SH9 expected = coefficients([&](const Eigen::Vector3d& x) { return c.dot(sh_basis(r.transpose() * x)); });
    EXPECT_LT(max_abs(sh_rotate_z(c, alpha) - expected), 1e-12) << alpha;
  }
}

TEST(ShRotation, X90ByQuadratureMatchesClosedForm) {
  const double s2 = std::sqrt(2.0), s5 = std::sqrt(5.0), s7 = std::sqrt(7.0), s14 = std::sqrt(14.0),
               s35 = std::sqrt(35.0);
  Mat9 closed = Mat9::Zero();  // docs/framefield.md, "X90 nonzeros"
  closed(0, 5) = s14 / 4, closed(0, 7) = -s2 / 4;
  closed(1, 1) = -3.0 / 4, closed(1, 3) = s7 / 4;
  closed(2, 5) = s2 / 4, closed(2, 7) = s14 / 4;
  closed(3, 1) = s7 / 4, closed(3, 3) = 3.0 / 4;
  closed(4, 4) = 3.0 / 8, closed(4, 6) = s5 / 4, closed(4, 8) = s35 / 8;
  closed(5, 0) = -s14 / 4, closed(5, 2) = -s2 / 4;
  closed(6, 4) = s5 / 4, closed(6, 6) = 1.0 / 2, closed(6, 8) = -s7 / 4;
  closed(7, 0) = s2 / 4, closed(7, 2) = -s14 / 4;
  closed(8, 4) = s35 / 8, closed(8, 6) = -s7 / 4, closed(8, 8) = 1.0 / 8;
  const Mat9 numeric = rotation_by_quadrature(rot(0, kPi / 2));
  EXPECT_LT(max_abs(numeric - closed), 1e-10);
  EXPECT_LT(max_abs(sh_x90() - closed), 1e-15);
  EXPECT_LT(max_abs(numeric * numeric.transpose() - Mat9::Identity()), 1e-10);
}

TEST(ShRotation, GeneratorsMatchFiniteDifferences) {
  std::mt19937 rng(3);
  const double t = 1e-4;
  for (int axis = 0; axis < 3; ++axis) {
    const Mat9 e = generator_matrix(axis);
    EXPECT_EQ(max_abs(e + e.transpose()), 0) << axis;
    const Mat9 fd = (rotation_by_quadrature(rot(axis, t)) - rotation_by_quadrature(rot(axis, -t))) / (2 * t);
    EXPECT_LT(max_abs(fd - e), 1e-6) << axis;
    for (int k = 0; k < 3; ++k) {
      const SH9 c = random_sh(rng);
      EXPECT_LT(max_abs(fd * c - sh_generator(axis, c)), 1e-6) << axis;
    }
  }
}

std::vector<Eigen::Matrix3d> test_rotations() {
  std::mt19937 rng(4);
  std::vector<Eigen::Matrix3d> rs = {
      Eigen::Matrix3d::Identity(),
      rot(2, 0.7),
      rot(2, 0.4) * rot(1, kPi) * rot(2, 1.1),  // gimbal: beta = pi
      rot(1, kPi),
      rot(2, 0.3) * rot(1, 1e-9) * rot(2, 0.2),  // near the poles
      rot(2, 0.3) * rot(1, kPi - 1e-9) * rot(2, -0.5),
      rot(2, -2.5) * rot(1, 1e-17),
      rot(0, kPi / 2),
      rot(1, kPi / 2),
      Eigen::AngleAxisd(kPi, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix(),
      Eigen::AngleAxisd(kPi, Eigen::Vector3d(1, -1, 0).normalized()).toRotationMatrix(),
  };
  for (int i = 0; i < 10; ++i) rs.push_back(random_rotation(rng));
  return rs;
}

TEST(ShRotation, RotationMatrixMatchesQuadratureIncludingGimbalCases) {
  std::mt19937 rng(5);
  for (const Eigen::Matrix3d& r : test_rotations()) {
    const Mat9 d = sh_rotation_matrix(r);
    EXPECT_LT(max_abs(d - rotation_by_quadrature(r)), 1e-10) << r;
    EXPECT_LT(max_abs(d.transpose() * d - Mat9::Identity()), 1e-12);
    EXPECT_NEAR((d * sh_reference()).norm(), 1, 1e-12);
    const SH9 c = random_sh(rng);
    EXPECT_LT(max_abs(sh_rotate(r, c) - d * c), 1e-12);
    EXPECT_LT(max_abs(sh_rotate_inverse(r, c) - d.transpose() * c), 1e-12);
  }
}

TEST(ShRotation, RandomRotationsAreOrthogonalAndKeepTheNorm) {
  std::mt19937 rng(6);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Matrix3d a = random_rotation(rng), b = random_rotation(rng);
    const Mat9 d = sh_rotation_matrix(a);
    EXPECT_LT(max_abs(d.transpose() * d - Mat9::Identity()), 1e-12);
    EXPECT_NEAR((d * sh_reference()).norm(), 1, 1e-12);
    EXPECT_NEAR(sh_of_rotation(a).norm(), 1, 1e-12);
    EXPECT_LT(max_abs(sh_rotation_matrix(a * b) - d * sh_rotation_matrix(b)), 1e-12);  // homomorphism
  }
}

TEST(ShRotation, ExpMatchesMatrixExponentialOfGenerators) {
  std::mt19937 rng(7);
  const Mat9 ex = generator_matrix(0), ey = generator_matrix(1), ez = generator_matrix(2);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d w = random_unit(rng) * std::uniform_real_distribution<double>(0, 3)(rng);
    const SH9 c = random_sh(rng);
    const Mat9 a = w[0] * ex + w[1] * ey + w[2] * ez;
    const Mat9 expm = a.exp();
    EXPECT_LT(max_abs(sh_rotate_exp(w, c) - expm * c), 1e-10);
    // and it is D of the rotation exp([w]x)
    const Eigen::Matrix3d r = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
    EXPECT_LT(max_abs(sh_rotation_matrix(r) - expm), 1e-10);
  }
  const SH9 c = random_sh(rng);
  EXPECT_EQ(sh_rotate_exp(Eigen::Vector3d::Zero(), c), c);
}

TEST(ShRotation, OfRotationMatchesRotationMatrixTimesReference) {
  EXPECT_LT(max_abs(sh_of_rotation(Eigen::Matrix3d::Identity()) - sh_reference()), 1e-15);
  for (const Eigen::Matrix3d& r : test_rotations()) {
    EXPECT_LT(max_abs(sh_of_rotation(r) - sh_rotation_matrix(r) * sh_reference()), 1e-12);
  }
  // and directly against the quartic sum_i (r_i . x)^4 by quadrature
  std::mt19937 rng(8);
  const Eigen::Matrix3d r = random_rotation(rng);
  const SH9 c = coefficients([&](const Eigen::Vector3d& x) { return (r.transpose() * x).array().pow(4).sum(); });
  EXPECT_LT(max_abs(sh_of_rotation(r) - c / c.norm()), 1e-12);
}

// ---------------------------------------------------------------- smoothness identity

TEST(Smoothness, DistanceIsAFunctionOfTheRelativeRotation) {
  std::mt19937 rng(9);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Matrix3d r = random_rotation(rng), s = random_rotation(rng);
    const SH9 a = sh_of_rotation(r), b = sh_of_rotation(s);
    const double p4 = (r.transpose() * s).array().pow(4).sum();
    EXPECT_NEAR((a - b).squaredNorm(), 5.0 / 3 * (3 - p4), 1e-10);
    EXPECT_NEAR(a.dot(b), 5.0 / 6 * p4 - 1.5, 1e-10);
  }
}

// ---------------------------------------------------------------- cube group

TEST(CubeGroup, TwentyFourDistinctRotationsMappingAxesToAxes) {
  const auto& g = cube_group();
  EXPECT_EQ(g[0].coeffs(), Eigen::Quaterniond::Identity().coeffs());
  for (std::size_t i = 0; i < g.size(); ++i) {
    EXPECT_NEAR(g[i].norm(), 1, 1e-15);
    const Eigen::Matrix3d m = g[i].toRotationMatrix();
    EXPECT_LT(max_abs(m - m.array().round().matrix()), 1e-15) << i;
    for (std::size_t j = 0; j < i; ++j) EXPECT_LT(std::abs(g[i].dot(g[j])), 1 - 1e-9) << i << " " << j;
  }
  // closed under products (up to the quaternion sign)
  for (const auto& a : g) {
    for (const auto& b : g) {
      const Eigen::Quaterniond p = a * b;
      int hits = 0;
      for (const auto& c : g) hits += std::abs(std::abs(p.dot(c)) - 1) < 1e-12;
      EXPECT_EQ(hits, 1);
    }
  }
}

TEST(CubeGroup, ReferenceIsInvariant) {
  std::mt19937 rng(10);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Quaterniond r = random_quaternion(rng);
    const SH9 a = sh_rotation_matrix(r.toRotationMatrix()) * sh_reference();
    for (const auto& g : cube_group()) {
      const Eigen::Matrix3d rg = (r * g).toRotationMatrix();
      EXPECT_LT(max_abs(sh_rotation_matrix(rg) * sh_reference() - a), 1e-12);
      EXPECT_LT(max_abs(sh_of_rotation(rg) - a), 1e-12);
    }
  }
}

// ---------------------------------------------------------------- matching

TEST(Matching, ClosestImageMatchesBruteForce) {
  std::mt19937 rng(11);
  const auto& group = cube_group();
  double largest = 0;
  for (int t = 0; t < 1000; ++t) {
    const Eigen::Quaterniond a = random_quaternion(rng);
    // half random pairs, half small relative turns hidden behind a group element and a sign
    Eigen::Quaterniond b = random_quaternion(rng);
    double small = -1;
    if (t % 2) {
      small = std::uniform_real_distribution<double>(0, 0.7)(rng);
      b = a * Eigen::Quaterniond(Eigen::AngleAxisd(small, random_unit(rng))) * group[t % 24];
      if (t % 4 == 1) b.coeffs() = -b.coeffs();
    }
    double brute = 10;
    int best_g = -1;
    for (int g = 0; g < 24; ++g) {
      const double angle = angle_of(a.conjugate() * (b * group[g]));
      if (angle < brute) brute = angle, best_g = g;
    }
    const Match m = closest_image(a, b);
    EXPECT_NEAR(m.angle, brute, 1e-9);
    EXPECT_NEAR(frame_angle(a, b), m.angle, 0);
    EXPECT_GE(a.dot(m.image), 0);
    EXPECT_NEAR(angle_of(a.conjugate() * m.image), m.angle, 1e-12);
    int images = 0;  // the image is b g for a group element g
    for (const auto& g : group) images += std::abs(std::abs(m.image.dot(b * g)) - 1) < 1e-12;
    EXPECT_EQ(images, 1);
    if (small >= 0) {
      EXPECT_NEAR(m.angle, small, 1e-9);
      EXPECT_NEAR(std::abs(m.image.dot(b * group[best_g])), 1, 1e-12);
    }
    largest = std::max(largest, m.angle);
  }
  EXPECT_LT(largest, 2 * std::acos((1 + std::sqrt(2.0)) / (2 * std::sqrt(2.0))) + 1e-12);  // ~62.8 deg
}

// ---------------------------------------------------------------- projection

// An independent local refinement: compass search in the chart R <- exp([w]x) R (no derivatives).
Eigen::Quaterniond compass_search(const SH9& q, Eigen::Quaterniond r) {
  double f = value(q, r);
  for (double h = 0.05; h > 1e-9;) {
    bool improved = false;
    for (int k = 0; k < 3; ++k) {
      for (double s : {1.0, -1.0}) {
        const Eigen::Quaterniond c = (quat(k, s * h) * r).normalized();
        const double fc = value(q, c);
        if (fc > f) f = fc, r = c, improved = true;
      }
    }
    if (!improved) h *= 0.5;
  }
  return r;
}

TEST(Projection, RandomVectorsGiveALocalMaximum) {
  std::mt19937 rng(12);
  for (int t = 0; t < 200; ++t) {
    const SH9 q = random_sh(rng);
    const ProjectedFrame p = project_to_frame(q);
    EXPECT_LT(max_abs(p.sh - sh_of_rotation(p.rotation.toRotationMatrix())), 1e-12);
    const double v = q.normalized().dot(p.sh);
    for (int k = 0; k < 3; ++k) EXPECT_LT(std::abs(q.normalized().dot(sh_generator(k, p.sh))), 1e-8);
    for (int i = 0; i < 20; ++i) {
      const Eigen::Quaterniond d(Eigen::AngleAxisd(1e-3, random_unit(rng)));
      EXPECT_LE(value(q, d * p.rotation), v + 1e-14);
    }
    // no seed does better
    for (const auto& s : {quat(0, 0), quat(0, kPi / 4), quat(1, kPi / 4), quat(2, kPi / 4)}) {
      EXPECT_LE(value(q, compass_search(q, s)), v + 1e-9);
    }
  }
}

TEST(Projection, RandomVectorsGiveTheGlobalMaximumOfDenseSampling) {
  std::mt19937 rng(13);
  std::vector<Eigen::Quaterniond> samples(50000);
  for (auto& s : samples) s = random_quaternion(rng);
  for (int t = 0; t < 8; ++t) {
    const SH9 q = random_sh(rng);
    const double v = q.normalized().dot(project_to_frame(q).sh);
    std::vector<std::pair<double, int>> ranked;
    for (std::size_t i = 0; i < samples.size(); ++i) ranked.emplace_back(-value(q, samples[i]), static_cast<int>(i));
    std::partial_sort(ranked.begin(), ranked.begin() + 10, ranked.end());
    EXPECT_LE(-ranked[0].first, v + 1e-12);
    for (int i = 0; i < 10; ++i) {
      EXPECT_LE(value(q, compass_search(q, samples[ranked[i].second])), v + 1e-9);
    }
  }
}

TEST(Projection, NearFrameInputsGiveTheGlobalMaximum) {
  // Inputs close to a frame stop after the first seed whose maximum has qhat.v >= 0.99: check that
  // no start (the seeds and random ones) leads to a better maximum.
  std::mt19937 rng(25);
  std::uniform_real_distribution<double> log_noise(std::log(0.01), std::log(1.0));
  int certain = 0;
  for (int t = 0; t < 150; ++t) {
    const SH9 q = sh_of_rotation(random_rotation(rng)) + std::exp(log_noise(rng)) * random_sh(rng).normalized();
    const double v = q.normalized().dot(project_to_frame(q).sh);
    certain += v >= 0.99;
    std::vector<Eigen::Quaterniond> starts = {quat(0, 0), quat(0, kPi / 4), quat(1, kPi / 4), quat(2, kPi / 4)};
    for (int i = 0; i < 8; ++i) starts.push_back(random_quaternion(rng));
    for (const auto& s : starts) EXPECT_LE(value(q, compass_search(q, s)), v + 1e-9);
  }
  EXPECT_GT(certain, 30);  // the early stop was exercised
}

TEST(Projection, FramePlusNoiseRecoversTheFrame) {
  std::mt19937 rng(14);
  for (int t = 0; t < 200; ++t) {
    const Eigen::Quaterniond r = random_quaternion(rng);
    const SH9 exact = sh_of_rotation(r.toRotationMatrix());
    const ProjectedFrame p0 = project_to_frame(exact);
    EXPECT_LT(frame_angle(p0.rotation, r), 1e-12);
    EXPECT_LT(max_abs(p0.sh - exact), 1e-12);
    const SH9 noisy = exact + 1e-3 * random_sh(rng).normalized();
    EXPECT_LT(frame_angle(project_to_frame(noisy).rotation, r), 1e-2);
    EXPECT_LT(frame_angle(project_to_frame(0.3 * noisy).rotation, project_to_frame(noisy).rotation), 1e-12);
  }
}

TEST(Projection, WarmStartAgreesWithColdStart) {
  std::mt19937 rng(15);
  for (int t = 0; t < 200; ++t) {
    const Eigen::Quaterniond r = random_quaternion(rng);
    const SH9 q = sh_of_rotation(r.toRotationMatrix()) + 0.05 * random_sh(rng).normalized();
    const ProjectedFrame cold = project_to_frame(q);
    const Eigen::Quaterniond near = Eigen::Quaterniond(Eigen::AngleAxisd(0.1, random_unit(rng))) * r;
    const ProjectedFrame warm = project_to_frame(q, &near);
    EXPECT_LT(frame_angle(warm.rotation, cold.rotation), 1e-9);
    EXPECT_LT(angle_of(near.conjugate() * warm.rotation), 0.3);  // stays with the warm start's image
    // a poor warm start (random) falls back to the seeds when its maximum is poor
    const Eigen::Quaterniond far = random_quaternion(rng);
    const SH9 qr = random_sh(rng);
    const ProjectedFrame w = project_to_frame(qr, &far);
    const double vw = qr.normalized().dot(w.sh), vc = qr.normalized().dot(project_to_frame(qr).sh);
    if (vw < 0.9) {
      EXPECT_GE(vw, vc - 1e-12);
    }
  }
}

TEST(Projection, ZeroVectorGivesAValidFrame) {
  const ProjectedFrame p = project_to_frame(SH9::Zero());
  EXPECT_NEAR(p.rotation.norm(), 1, 1e-15);
  EXPECT_LT(max_abs(p.sh - sh_of_rotation(p.rotation.toRotationMatrix())), 1e-15);
  const Eigen::Quaterniond w = quat(1, 0.3);
  EXPECT_LT(frame_angle(project_to_frame(SH9::Zero(), &w).rotation, w), 1e-15);
}

// ---------------------------------------------------------------- boundary alignment

TEST(NormalFrame, RotationToNormalHasTheNormalAsThirdAxis) {
  std::mt19937 rng(16);
  std::vector<Eigen::Vector3d> normals = {
      Eigen::Vector3d::UnitX(),  -Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
      -Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(),  -Eigen::Vector3d::UnitZ(),
      Eigen::Vector3d(1e-12, 0, 1).normalized(),  // near the poles of rotation_to_normal's angles
      Eigen::Vector3d(0, -1e-12, -1).normalized()};
  for (int i = 0; i < 50; ++i) normals.push_back(random_unit(rng));
  for (const Eigen::Vector3d& n : normals) {
    const Eigen::Matrix3d r = rotation_to_normal(n);
    EXPECT_LT(max_abs(r.col(2) - n), 1e-15) << n.transpose();
    EXPECT_LT(max_abs(r.transpose() * r - Eigen::Matrix3d::Identity()), 1e-15);
    EXPECT_NEAR(r.determinant(), 1, 1e-15);
  }
  EXPECT_EQ(max_abs(rotation_to_normal(Eigen::Vector3d(0, 0, 2)) - Eigen::Matrix3d::Identity()), 0);
}

TEST(NormalFrame, AxisAlongNormalAndBestOverTheFreeAngle) {
  std::mt19937 rng(17);
  for (int t = 0; t < 100; ++t) {
    const Eigen::Vector3d n = t < 6 ? Eigen::Vector3d::Unit(t % 3) * (t < 3 ? 1 : -1) : random_unit(rng);
    const SH9 q = t % 2 ? random_sh(rng) : SH9(sh_of_rotation(random_rotation(rng)) + 0.2 * random_sh(rng));
    const ProjectedFrame p = project_to_normal_frame(q, n);
    const Eigen::Matrix3d r = p.rotation.toRotationMatrix();
    double off = 1;
    for (int k = 0; k < 3; ++k) off = std::min(off, r.col(k).cross(n).norm());
    EXPECT_LT(off, 1e-12);
    EXPECT_LT(max_abs(p.sh - sh_of_rotation(r)), 1e-12);
    // every other frame with an axis along n, built from an independent basis of n's plane
    const Eigen::Vector3d helper = std::abs(n[0]) < 0.6 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d u = n.cross(helper).normalized();
    const Eigen::Vector3d w = n.cross(u);
    const double v = q.dot(p.sh);
    for (int i = 0; i < 720; ++i) {
      const double theta = 0.5 * kPi * i / 720;
      Eigen::Matrix3d f;
      f << std::cos(theta) * u + std::sin(theta) * w, -std::sin(theta) * u + std::cos(theta) * w, n;
      EXPECT_LE(q.dot(sh_of_rotation(f)), v + 1e-12);
    }
  }
}

TEST(NormalFrame, AlignedFrameIsItsOwnProjection) {
  std::mt19937 rng(18);
  for (int t = 0; t < 50; ++t) {
    const Eigen::Quaterniond r = random_quaternion(rng);
    const Eigen::Vector3d n = r.toRotationMatrix().col(t % 3) * (t % 2 ? -1 : 1);
    const ProjectedFrame p = project_to_normal_frame(sh_of_rotation(r.toRotationMatrix()), n);
    EXPECT_LT(frame_angle(p.rotation, r), 1e-12);
    EXPECT_LT(max_abs(p.sh - sh_of_rotation(r.toRotationMatrix())), 1e-12);
  }
}

// ---------------------------------------------------------------- closest rotation

TEST(ClosestRotation, RecoversARotationFromPerturbedAxes) {
  std::mt19937 rng(19);
  std::normal_distribution<double> nd;
  for (int t = 0; t < 100; ++t) {
    const Eigen::Matrix3d r = random_rotation(rng);
    const Eigen::Vector3d scale(2, 0.5, 1);
    double dev = -1;
    EXPECT_LT(max_abs(closest_rotation(r * scale.asDiagonal(), &dev) - r), 1e-14);
    EXPECT_LT(dev, 1e-14);
    Eigen::Matrix3d noise;
    for (int i = 0; i < 9; ++i) noise(i) = nd(rng);
    const Eigen::Matrix3d axes = r + 1e-3 * noise;
    const Eigen::Matrix3d c = closest_rotation(axes, &dev);
    EXPECT_LT(max_abs(c.transpose() * c - Eigen::Matrix3d::Identity()), 1e-14);
    EXPECT_NEAR(c.determinant(), 1, 1e-14);
    EXPECT_LT((c - r).norm(), 1e-2);
    double expected = 0;
    for (int k = 0; k < 3; ++k) {
      expected = std::max(expected, std::acos(std::min(1.0, axes.col(k).normalized().dot(c.col(k)))));
    }
    EXPECT_NEAR(dev, expected, 1e-7);
    EXPECT_GT(dev, 0);
    // the closest rotation beats the rotation it came from
    EXPECT_LE((c - axes).norm(), (r - axes).norm() + 1e-15);
  }
  double dev = 0;
  const Eigen::Matrix3d mirrored = closest_rotation(Eigen::Vector3d(1, 1, -1).asDiagonal(), &dev);
  EXPECT_NEAR(mirrored.determinant(), 1, 1e-14);
  EXPECT_GT(dev, 1.2);  // some axis had to turn by at least acos(1/3)
}

// ---------------------------------------------------------------- interpolation

TEST(Interpolation, CornerWeightGivesTheCorner) {
  std::mt19937 rng(20);
  for (int t = 0; t < 50; ++t) {
    const std::array<Eigen::Quaterniond, 4> c = {random_quaternion(rng), random_quaternion(rng), random_quaternion(rng),
                                                 random_quaternion(rng)};
    const Eigen::Quaterniond r = interpolate_frames(c, {1, 0, 0, 0});
    EXPECT_LT(max_abs(r.coeffs() - c[0].coeffs()), 1e-15);
    EXPECT_LT(frame_angle(r, c[0]), 1e-12);
  }
}

TEST(Interpolation, IdenticalFramesGivenAsDifferentImagesGiveThatFrame) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u01(0, 1);
  const auto& g = cube_group();
  for (int t = 0; t < 50; ++t) {
    const Eigen::Quaterniond r = random_quaternion(rng);
    std::array<Eigen::Quaterniond, 4> c;
    for (int i = 0; i < 4; ++i) {
      c[i] = r * g[(7 * t + 5 * i) % 24];
      if ((t + i) % 3 == 0) c[i].coeffs() = -c[i].coeffs();
    }
    std::array<double, 4> w = {u01(rng), u01(rng), u01(rng), u01(rng)};
    const double s = w[0] + w[1] + w[2] + w[3];
    for (double& x : w) x /= s;
    const Eigen::Quaterniond m = interpolate_frames(c, w);
    EXPECT_LT(frame_angle(m, r), 1e-12);
    EXPECT_LT(max_abs(m.coeffs() - c[0].coeffs()), 1e-12);  // corner 0's image, exactly
  }
}

TEST(Interpolation, EdgeMidpointOfThirtyDegreeTurnIsFifteenDegrees) {
  std::mt19937 rng(22);
  const double deg = kPi / 180;
  const Eigen::Quaterniond m = interpolate_frames(Eigen::Quaterniond::Identity(), quat(2, 30 * deg), 0.5);
  EXPECT_LT(angle_of(m.conjugate() * quat(2, 15 * deg)), 1e-12);
  for (int t = 0; t < 20; ++t) {
    const Eigen::Quaterniond a = random_quaternion(rng);
    const Eigen::Quaterniond b = a * quat(2, 30 * deg) * cube_group()[(t * 5) % 24];  // another image
    const Eigen::Quaterniond mid = interpolate_frames(a, b, 0.5);
    EXPECT_LT(angle_of(mid.conjugate() * (a * quat(2, 15 * deg))), 1e-12);
    EXPECT_LT(frame_angle(interpolate_frames(a, b, 0), a), 1e-12);
    EXPECT_LT(frame_angle(interpolate_frames(a, b, 1), b), 1e-12);
  }
}

// ---------------------------------------------------------------- SH -> rotation

TEST(RotationFromSh, HessianEigenvectorsAreTheAxes) {
  std::mt19937 rng(23);
  std::vector<Eigen::Matrix3d> rs = test_rotations();
  rs.push_back(rot(2, kPi / 4));
  rs.push_back(Eigen::AngleAxisd(kPi / 3, Eigen::Vector3d(1, 1, 1).normalized()).toRotationMatrix());
  for (int i = 0; i < 200; ++i) rs.push_back(random_rotation(rng));
  for (const Eigen::Matrix3d& r : rs) {
    const Eigen::Matrix3d e = rotation_from_sh(sh_of_rotation(r));
    EXPECT_LT(max_abs(e.transpose() * e - Eigen::Matrix3d::Identity()), 1e-12);
    EXPECT_NEAR(e.determinant(), 1, 1e-12);
    EXPECT_LT(frame_angle(Eigen::Quaterniond(e), Eigen::Quaterniond(r)), 1e-12) << r;
    EXPECT_LT(frame_angle(Eigen::Quaterniond(rotation_from_sh(2.5 * sh_of_rotation(r))), Eigen::Quaterniond(r)), 1e-9);
  }
  // close to the projection for inputs near a frame
  for (int i = 0; i < 50; ++i) {
    const Eigen::Matrix3d r = random_rotation(rng);
    const SH9 q = sh_of_rotation(r) + 1e-3 * random_sh(rng).normalized();
    EXPECT_LT(frame_angle(Eigen::Quaterniond(rotation_from_sh(q)), project_to_frame(q).rotation), 1e-2);
  }
}

// ---------------------------------------------------------------- timing (run by hand)

// --gtest_also_run_disabled_tests --gtest_filter='*Timing*' --gtest_output=xml:t.xml: the numbers
// are recorded as properties (CPU microseconds per call), nothing is printed.
TEST(ProjectionTiming, DISABLED_HundredThousandCalls) {
  std::mt19937 rng(24);
  const int n = 100000;
  std::vector<SH9> q(n);
  std::vector<Eigen::Quaterniond> warm(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Quaterniond r = random_quaternion(rng);
    q[i] = sh_of_rotation(r.toRotationMatrix()) + 0.05 * random_sh(rng).normalized();  // like a diffused field
    warm[i] = Eigen::Quaterniond(Eigen::AngleAxisd(0.05, random_unit(rng))) * r;
  }
  std::vector<SH9> random(n);
  for (SH9& x : random) x = random_sh(rng);
  double sink = 0;
  // CPU time (single thread): stable on a loaded machine.
  auto time = [&](auto&& f) {
    const std::clock_t t0 = std::clock();
    for (int i = 0; i < n; ++i) sink += f(i).sh[0];
    return 1e6 * static_cast<double>(std::clock() - t0) / CLOCKS_PER_SEC / n;
  };
  const double cold = time([&](int i) { return project_to_frame(q[i]); });
  const double warmed = time([&](int i) { return project_to_frame(q[i], &warm[i]); });
  const double random_cold = time([&](int i) { return project_to_frame(random[i]); });
  RecordProperty("cold_us", std::to_string(cold));
  RecordProperty("warm_us", std::to_string(warmed));
  RecordProperty("random_cold_us", std::to_string(random_cold));
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace dualblock
