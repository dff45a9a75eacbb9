// Projection of 9-vectors onto the frame set, boundary-constrained frames, closest rotations
// (docs/framefield.md, "Generation" step 3 and "Boundary alignment").
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "dualblock/frame/frame_math.h"

namespace dualblock {
namespace {

// exp([w]x) as a unit quaternion (series near 0 keeps it exact to rounding).
Eigen::Quaterniond quaternion_exp(const Eigen::Vector3d& w) {
  const double t = w.norm();
  const double half = 0.5 * t;
  const double s = t < 1e-4 ? 0.5 - t * t / 48 : std::sin(half) / t;  // sin(t/2)/t
  return Eigen::Quaterniond(std::cos(half), s * w[0], s * w[1], s * w[2]);
}

struct Ascent {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  double value = -2;  // qhat . D(R) h0
};

// Maximise F(R) = qhat . D(R) h0 over rotations from `start`. Newton in the chart R <- exp([w]x) R,
// where F = qhat.v + w.g + w^T H w / 2 with g_k = qhat.E_k v and H_kl = -(u_k.w_l + u_l.w_k)/2
// (u = E qhat, w = E v; E_k antisymmetric). The step uses |eigenvalues| of H (so it ascends at
// saddles too), is capped, and is halved while F drops. The quaternion takes the very step applied
// to v and v is recomputed from it: no drift, and no eigen-decomposition to recover R at the end.
// Stops early once within kMerge of an already found maximum (`found`, `nfound`): it would converge
// to it again.
Ascent ascend(const SH9& qhat, const Eigen::Quaterniond& start, int max_iterations, const Ascent* found = nullptr,
              int nfound = 0) {
  constexpr double kMerge = 0.05;       // radians, well inside the basin of a nondegenerate maximum
  constexpr double kMaxStep = 0.4;      // radians; beyond this the quadratic model is not trusted
  constexpr double kConverged = 1e-9;   // step length below which Newton has converged (quadratically)
  constexpr double kCurvatureFloor = 1e-2;
  std::array<SH9, 3> u;
  for (int k = 0; k < 3; ++k) u[k] = sh_generator(k, qhat);

  Eigen::Quaterniond r = start.normalized();
  SH9 v = sh_of_rotation(r.toRotationMatrix());
  double value = qhat.dot(v);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  for (int it = 0; it < max_iterations; ++it) {
    std::array<SH9, 3> w;
    Eigen::Vector3d g;
    for (int k = 0; k < 3; ++k) {
      w[k] = sh_generator(k, v);
      g[k] = qhat.dot(w[k]);
    }
    Eigen::Matrix3d h;
    for (int k = 0; k < 3; ++k) {
      for (int l = k; l < 3; ++l) h(k, l) = h(l, k) = -0.5 * (u[k].dot(w[l]) + u[l].dot(w[k]));
    }
    // Near a maximum -H is positive definite: plain Newton by Cholesky (cheap). Elsewhere use
    // |eigenvalues| with a floor, which still ascends.
    Eigen::Vector3d step;
    const Eigen::LLT<Eigen::Matrix3d> llt(-h);
    if (llt.info() == Eigen::Success && llt.matrixLLT().diagonal().minCoeff() > kCurvatureFloor) {
      step = llt.solve(g);
    } else {
      eig.computeDirect(h);
      step.setZero();
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d e = eig.eigenvectors().col(k);
        step += e * (e.dot(g) / std::max(std::abs(eig.eigenvalues()[k]), kCurvatureFloor));
      }
    }
    const double len = step.norm();
    if (len > kMaxStep) step *= kMaxStep / len;
    if (len < kConverged) {
      r = (quaternion_exp(step) * r).normalized();  // the last Newton step: error O(len^2)
      break;
    }
    bool accepted = false;
    for (int halving = 0; halving < 30 && !accepted; ++halving, step *= 0.5) {
      const Eigen::Quaterniond trial = (quaternion_exp(step) * r).normalized();
      const SH9 tv = sh_of_rotation(trial.toRotationMatrix());
      const double tvalue = qhat.dot(tv);
      if (tvalue >= value - 1e-14) r = trial, v = tv, value = tvalue, accepted = true;
    }
    if (!accepted) break;  // no ascent direction left at rounding level
    for (int i = 0; i < nfound; ++i) {
      if (frame_angle(r, found[i].rotation) < kMerge) return found[i];
    }
  }
  Ascent a;
  a.rotation = r;
  a.value = value;
  return a;
}

const std::array<Eigen::Quaterniond, 4>& seeds() {
  // Identity and 45 deg turns about each axis (docs/framefield.md): they cover SO(3)/O well enough
  // that one of them lies in the basin of the global maximum.
  static const std::array<Eigen::Quaterniond, 4> s = [] {
    std::array<Eigen::Quaterniond, 4> r;
    r[0] = Eigen::Quaterniond::Identity();
    for (int k = 0; k < 3; ++k) {
      r[k + 1] = Eigen::Quaterniond(Eigen::AngleAxisd(0.25 * 3.14159265358979323846, Eigen::Vector3d::Unit(k)));
    }
    return r;
  }();
  return s;
}

}  // namespace

ProjectedFrame project_to_frame(const SH9& q, const Eigen::Quaterniond* warm_start) {
  constexpr int kIterations = 40;
  // The cheap test for a warm start: the MBO loop's inputs (averages of nearby frames) are almost
  // always above it, so the seeds run only near singularities.
  constexpr double kGoodEnough = 0.9;
  // A maximum with qhat.v >= 0.99 is taken as the global one: |qhat - v|^2 <= 0.02, so a better frame b
  // has |v - b|^2 < 0.08, i.e. 3 - sum P^4 < 0.048 (smoothness identity): b is a small turn of v, in
  // v's basin (Projection.NearFrameInputsGiveTheGlobalMaximum checks it).
  constexpr double kCertain = 0.99;
  ProjectedFrame out;
  const double norm = q.norm();
  if (!(norm > 0) || !std::isfinite(norm)) {
    out.rotation = warm_start ? warm_start->normalized() : Eigen::Quaterniond::Identity();
    out.sh = sh_of_rotation(out.rotation.toRotationMatrix());
    return out;
  }
  const SH9 qhat = q / norm;
  std::array<Ascent, 5> found;
  int nfound = 0;
  if (warm_start) {
    found[nfound++] = ascend(qhat, *warm_start, kIterations);
    if (found[0].value >= kGoodEnough) nfound = -1;  // accepted as is
  }
  if (nfound >= 0) {
    for (const Eigen::Quaterniond& s : seeds()) {
      found[nfound] = ascend(qhat, s, kIterations, found.data(), nfound);
      if (found[nfound++].value >= kCertain) break;
    }
  }
  // First best wins on ties: deterministic.
  Ascent best = found[0];
  for (int i = 1; i < nfound; ++i) {
    if (found[i].value > best.value + 1e-12) best = found[i];
  }
  out.rotation = best.rotation;
  out.sh = sh_of_rotation(out.rotation.toRotationMatrix());
  return out;
}

Eigen::Matrix3d rotation_to_normal(const Eigen::Vector3d& normal) {
  // Rz(alpha) Ry(beta): its third column is (cos a sin b, sin a sin b, cos b) = n.
  const Eigen::Vector3d n = normal.normalized();
  const double alpha = std::atan2(n[1], n[0]);
  const double beta = std::atan2(std::hypot(n[0], n[1]), n[2]);
  Eigen::Matrix3d r =
      (Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(beta, Eigen::Vector3d::UnitY()))
          .toRotationMatrix();
  r.col(2) = n;  // exact by construction, not just to rounding of the trigonometry
  r.col(0) = (r.col(0) - n * n.dot(r.col(0))).normalized();
  r.col(1) = n.cross(r.col(0));
  return r;
}

ProjectedFrame project_to_normal_frame(const SH9& q, const Eigen::Vector3d& normal) {
  // Frames with an axis along n: D(R_n) Rz(theta) h0. In the normal's frame q' = D(R_n)^T q, and
  // q'.Rz(theta)h0 = sqrt(7/12) q'_4 + sqrt(5/12)(q'_0 sin 4theta + q'_8 cos 4theta).
  const Eigen::Matrix3d rn = rotation_to_normal(normal);
  const SH9 local = sh_rotate_inverse(rn, q);
  const double theta = 0.25 * std::atan2(local[0], local[8]);
  const Eigen::Matrix3d r = rn * Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  ProjectedFrame out;
  out.rotation = Eigen::Quaterniond(r).normalized();
  out.sh = sh_of_rotation(r);
  return out;
}

Eigen::Matrix3d closest_rotation(const Eigen::Matrix3d& axes, double* max_deviation) {
  // Polar decomposition A = U S V^T -> U V^T, with the last singular direction flipped if that is a
  // reflection (the closest proper rotation in Frobenius norm).
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(axes, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d u = svd.matrixU();
  if ((u * svd.matrixV().transpose()).determinant() < 0) u.col(2) = -u.col(2);
  const Eigen::Matrix3d r = u * svd.matrixV().transpose();
  if (max_deviation) {
    double dev = 0;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d a = axes.col(k);
      // A zero column has no direction: count it as perpendicular.
      const double angle =
          a.norm() > 0 ? std::atan2(a.cross(r.col(k)).norm(), a.dot(r.col(k))) : 0.5 * 3.14159265358979323846;
      dev = std::max(dev, angle);
    }
    *max_deviation = dev;
  }
  return r;
}

}  // namespace dualblock
