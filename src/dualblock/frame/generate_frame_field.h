#pragma once
// Frame field generation: boundary-aligned, smooth (docs/framefield.md, "Generation").
#include <vector>

#include "dualblock/core/error.h"
#include "dualblock/core/log.h"
#include "dualblock/frame/frame_field.h"
#include "dualblock/geometry/geometry_model.h"
#include "dualblock/mesh/tet_mesh.h"

namespace dualblock {

enum class EdgeWeights { uniform, cotan };

// How the constrained linear systems are solved (the same systems either way, see the .cpp):
// conjugate_gradient: Jacobi-preconditioned CG, matrix-free and parallel, O(#V) memory; the
//   initialisation takes O(mesh diameter in edges) iterations, an MBO step about ten.
// cholmod: Cholesky factorisations (CHOLMOD) of the assembled systems, two in all; exact, but the fill
//   grows quickly because normal vertices couple the 9 components: small meshes and reference runs.
enum class LinearSolver { conjugate_gradient, cholmod };

struct FrameFieldOptions {
  int max_iterations = 100;         // MBO iterations at most
  double tolerance = 1e-5;          // stop when |E_k - E_{k-1}| / E_{k-1} < tolerance
  double tau_factor = 16.0;  // MBO diffusion time tau = tau_factor * (mean edge length)^2 (docs/mambo.md: why 16)
  EdgeWeights weights = EdgeWeights::uniform;
  int threads = 0;                  // 0: TBB's default; results do not depend on it
  // Also stop after this many MBO iterations in a row without a new lowest energy (MBO may cycle);
  // <= 0: never.
  int patience = 10;
  LinearSolver solver = LinearSolver::conjugate_gradient;
  // CG: relative residual (preconditioned norm) at which a solve stops, and its iteration cap.
  double solver_tolerance = 1e-6;
  int solver_max_iterations = 10000;
};

struct FrameFieldMetrics {
  double energy = 0;               // sum over edges of w_ij |q_i - q_j|^2
  double energy_per_edge = 0;      // energy / #edges
  double alignment_deg_max = 0;    // boundary vertices: angle between the normal and the nearest axis
  double alignment_deg_mean = 0;
  int iterations = 0;              // MBO iterations run
  double seconds = 0;
  // Filled by generate_frame_field only: CG iterations of the initial solve and of all MBO solves
  // (0 with LinearSolver::cholmod), and the time of the initialisation (solve and projection).
  int init_solver_iterations = 0;
  int mbo_solver_iterations = 0;
  double init_seconds = 0;
};

struct FrameFieldResult {
  FrameField field;
  FrameFieldMetrics metrics;
  std::vector<double> energy_history;  // energy after initialisation, then after each iteration
};

// Per boundary vertex constraint used by generation (exposed for tests). Per adjacent surface, the
// normal is the area-weighted mean of the vertex's boundary faces on it.
// - normal: surface vertices, vertices of smooth and seam curves, geometric vertices that are no
//   corner and on no sharp curve (and boundary vertices classified in the volume): the area-weighted
//   mean normal of all the vertex's boundary faces.
// - locked, sharp curves (and non-corner geometric vertices on one): from the two most orthogonal
//   surface normals n1, n2: the closest rotation to [n1, n2, n1 x n2] (symmetric in n1, n2) when the
//   normals are at least 45 deg apart as lines; else (knife edge) axes along their bisector and the
//   tangent; below 3 deg apart, a `normal` constraint along the bisector.
// - locked, corners: the closest rotation to the three most orthogonal surface normals (largest
//   |det|), or the two-normal rule when every triple is nearly coplanar (|det| < 0.2).
// Interior vertices are free. Cost: O(#V + #BF).
struct BoundaryConstraint {
  enum class Kind : std::uint8_t { free, normal, locked } kind = Kind::free;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();       // for `normal`
  Eigen::Quaterniond locked = Eigen::Quaterniond::Identity();  // for `locked`
};
std::vector<BoundaryConstraint> boundary_constraints(const TetMesh& mesh, const GeometryModel& geometry);

// Initialisation by one sparse solve with the boundary constraint, projection, then MBO smoothing.
// Progress: callbacks.progress("frame", iteration / max_iterations); messages carry the energy.
// Cost: with conjugate_gradient (the default), O(#V) memory and O(#V) per CG iteration: O(mesh
// diameter in edges) iterations for the initial solve, about 17 per MBO iteration; with cholmod, one
// numeric factorisation of each of the two operators (9#V unknowns at most), then one triangular
// solve per MBO iteration.
// Plus O(#V) per MBO iteration for the projections.
Expected<FrameFieldResult> generate_frame_field(const TetMesh& mesh, const GeometryModel& geometry,
                                                const FrameFieldOptions& options = {}, const Callbacks& callbacks = {});

// Smoothness energy and boundary alignment of any field on the mesh.
FrameFieldMetrics measure_frame_field(const TetMesh& mesh, const GeometryModel& geometry, const FrameField& field,
                                      EdgeWeights weights = EdgeWeights::uniform);

// A field from per-vertex axes as read from a file (columns X, Y, Z), re-orthonormalised by the
// closest rotation; `max_deviation_deg` receives the largest correction. Error: a degenerate frame
// (names the vertex).
Expected<FrameField> frame_field_from_axes(const std::vector<std::array<Vec3, 3>>& axes, double* max_deviation_deg = nullptr);

}  // namespace dualblock
