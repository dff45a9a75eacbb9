#pragma once
// Frame math (docs/framefield.md): band-4 real spherical harmonics of the cubic quartic,
// their rotations, the 24-element cube group, matching, projection onto the frame set.
// A frame is a rotation R (axes = columns) up to the cube group; it is stored both as a unit
// quaternion and as the 9 SH coefficients q = D(R) h0 (index i = 0..8 for m = -4..4).
#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace dualblock {

using SH9 = Eigen::Matrix<double, 9, 1>;
using Mat9 = Eigen::Matrix<double, 9, 9>;

// Y_0..Y_8 at a unit vector.
SH9 sh_basis(const Eigen::Vector3d& unit);
// h0 = (0,0,0,0,sqrt(7/12),0,0,0,sqrt(5/12)): the identity frame.
SH9 sh_reference();
// D(rot_z(alpha)) c.
SH9 sh_rotate_z(const SH9& c, double alpha);
// D(rot_x(+pi/2)), the fixed orthogonal matrix of the closed form.
const Mat9& sh_x90();
// E_k c, k = 0 (x), 1 (y), 2 (z): d/dt D(rot_k(t)) c at t = 0.
SH9 sh_generator(int axis, const SH9& c);
// D(R) for any rotation (ZYZ Euler decomposition through X90).
Mat9 sh_rotation_matrix(const Eigen::Matrix3d& rotation);
// D(exp([omega]x)) c, exact (matrix exponential of sum omega_k E_k).
SH9 sh_rotate_exp(const Eigen::Vector3d& omega, const SH9& c);
// q = D(R) h0, from the quartic sum_i (r_i . x)^4 of the axes r_i (no trigonometry): about 50 ns.
SH9 sh_of_rotation(const Eigen::Matrix3d& rotation);
// D(R) c without forming the matrix (same ZYZ decomposition as sh_rotation_matrix).
SH9 sh_rotate(const Eigen::Matrix3d& rotation, const SH9& c);
// D(R)^T c = D(R^T) c.
SH9 sh_rotate_inverse(const Eigen::Matrix3d& rotation, const SH9& c);
// Frame axes from SH coefficients: eigenvectors of the Hessian of the quartic
// p(x) = c|x|^4 + sum_m q_m Y_m(x) (docs/framefield.md, step 4), as a proper rotation.
// Exact for q = D(R) h0 (up to the cube group); for other q an approximation: project_to_frame is the
// accurate projection. Cost: a few 3x3 eigen-decompositions.
Eigen::Matrix3d rotation_from_sh(const SH9& q);

// The 24 rotations mapping coordinate axes to coordinate axes, as unit quaternions (identity first).
const std::array<Eigen::Quaterniond, 24>& cube_group();

struct Match {
  Eigen::Quaterniond image;  // b * g for the g of the cube group closest to a
  double angle = 0;          // residual angle (radians) between a and image
};
// The image of b (up to the cube group) closest to a: O(1) quaternion formula.
Match closest_image(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);
// closest_image(a, b).image without the angle (an atan2 and a product: a tenth of a sheet trace).
Eigen::Quaterniond matched_image(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);
// Angle between two frames modulo the cube group (radians, in [0, ~62.8 deg]).
double frame_angle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

struct ProjectedFrame {
  Eigen::Quaterniond rotation;
  SH9 sh;  // D(rotation) h0
};
// Closest frame to an arbitrary 9-vector (maximises q.D(R)h0): Riemannian ascent from a few seeds
// (and from `warm_start` when given), then Newton polishing. With `warm_start`, the ascent starts
// there alone and the seeds run only when its maximum has q.D(R)h0 / |q| < 0.9; the result then stays
// near the warm start's group image. Without, the seeds stop at the first maximum with value >= 0.99
// (the global one). q = 0 gives the warm start (or the identity). Thread-safe, deterministic.
// Cost: O(1); about 1 us warm-started, 2 us cold near a frame, 8 us cold for an arbitrary vector.
ProjectedFrame project_to_frame(const SH9& q, const Eigen::Quaterniond* warm_start = nullptr);
// Closest frame with one axis along the unit normal n (exact, one free angle).
ProjectedFrame project_to_normal_frame(const SH9& q, const Eigen::Vector3d& normal);
// A rotation whose third axis is n (deterministic).
Eigen::Matrix3d rotation_to_normal(const Eigen::Vector3d& normal);

// The closest rotation to a 3x3 matrix whose columns are approximate axes (polar decomposition),
// and the largest angle (radians) between an input column and its corrected axis (a zero column
// counts as pi/2).
Eigen::Matrix3d closest_rotation(const Eigen::Matrix3d& axes, double* max_deviation = nullptr);

// Frame inside a tet from its 4 corner quaternions and barycentric weights: every corner is matched
// to corner 0 (deterministic reference) by its closest image, signs fixed, blended, normalised.
Eigen::Quaterniond interpolate_frames(const std::array<Eigen::Quaterniond, 4>& corners, const std::array<double, 4>& weights);
// On an edge: t in [0,1] from a to b.
Eigen::Quaterniond interpolate_frames(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double t);

}  // namespace dualblock
