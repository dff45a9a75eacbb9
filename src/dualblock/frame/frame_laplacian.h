#pragma once
// Internal to frame field generation (exposed for tests): the edge weights, vertex graph and lumped
// mass of a TetMesh, and the boundary-constrained linear systems on per-vertex 9-vectors
//
//   P^T (alpha M + beta L) P x = b,
//
// where P embeds the unknowns: a free vertex has 9 (its whole 9-vector), a normal vertex 2 (the span
// of its orthonormal basis B_v, 9 by 2: the frames with an axis along n are D(R_n)(sqrt(7/12)e4 + c0 e0
// + c8 e8), affine in (c0, c8)), a fixed vertex none. Vectors are stored embedded, one SH9 per vertex
// (a normal vertex holds B_v c, a fixed vertex 0), so dot products equal those of the reduced
// coordinates and both solvers work on the same numbers.
//
// Solvers: Jacobi-preconditioned conjugate gradients (matrix-free, parallel with TBB, deterministic:
// every reduction is summed per fixed chunk then serially), or a CHOLMOD Cholesky factorisation of the
// assembled reduced matrix (exact; its fill grows fast because normal vertices couple the 9 components,
// so it is meant for small meshes and as a reference).
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "dualblock/core/error.h"
#include "dualblock/frame/frame_math.h"
#include "dualblock/frame/generate_frame_field.h"
#include "dualblock/mesh/tet_mesh.h"

namespace dualblock::frame_detail {

// Per edge: uniform -> 1; cotan -> the cotan weight (-V grad(phi_i).grad(phi_j) summed over the edge's
// tets), floored at 1e-3 times the mean positive weight so that the Laplacian stays an SPD M-matrix
// with the boundary constraint on any mesh. Cost: O(#T).
std::vector<double> edge_weights(const TetMesh& mesh, EdgeWeights kind);

// Lumped mass: sum over a vertex's tets of volume / 4. #V. Cost: O(#T).
std::vector<double> lumped_mass(const TetMesh& mesh);

// Vertex -> (neighbour, weight) in CSR form, neighbours in the order of mesh.vertex_edges(v).
struct VertexGraph {
  std::vector<std::uint32_t> offsets;     // #V + 1
  std::vector<std::uint32_t> neighbours;  // 2 #E
  std::vector<double> weights;            // 2 #E
  std::size_t num_vertices() const { return offsets.empty() ? 0 : offsets.size() - 1; }
};
// `order` (new index -> mesh vertex, a permutation; empty: the mesh order) renumbers the graph.
VertexGraph vertex_graph(const TetMesh& mesh, const std::vector<double>& edge_weights,
                         const std::vector<std::uint32_t>& order = {});

// A Cuthill-McKee order (breadth-first from the lowest unvisited vertex, neighbours in edge order)
// of the mesh vertices, new index -> vertex: graph neighbours end up close in memory, which is what
// the matrix-free products need on large meshes (the mesh generator's numbering is not local).
// Depends on connectivity only. Cost: O(#V + #E).
std::vector<std::uint32_t> locality_order(const TetMesh& mesh);

enum class DofKind : std::uint8_t { free, normal, fixed };

struct ConstrainedSpace {
  std::vector<DofKind> kind;                  // #V
  std::vector<std::uint32_t> normal_index;    // #V: index into normal_basis for normal vertices
  std::vector<std::array<SH9, 2>> normal_basis;  // orthonormal columns B_v
  std::size_t num_vertices() const { return kind.size(); }
};

// Sum of a.dot(b) over vertices, deterministic for any thread count.
double dot(const std::vector<SH9>& a, const std::vector<SH9>& b);

// The operator alpha M + beta L restricted to a space (beta > 0, or alpha > 0 with beta >= 0).
class ConstrainedSystem {
 public:
  // The references must outlive the system.
  ConstrainedSystem(const VertexGraph& graph, const std::vector<double>& mass, const ConstrainedSpace& space,
                    LinearSolver solver);
  ~ConstrainedSystem();
  ConstrainedSystem(const ConstrainedSystem&) = delete;
  ConstrainedSystem& operator=(const ConstrainedSystem&) = delete;

  // Selects the operator. CHOLMOD: numeric factorisation (the ordering is computed once, on the first
  // call). Error: the matrix is not positive definite, or CHOLMOD fails.
  Status set_operator(double alpha, double beta);

  // y = P^T (alpha M + beta L) x for any per-vertex x (fixed rows of x are used as given: this is how
  // known values enter a right-hand side); y is 0 on fixed vertices, in span(B_v) on normal ones.
  void apply(const std::vector<SH9>& x, std::vector<SH9>& y) const;
  // The same with another (alpha, beta) than the selected operator's.
  void apply(const std::vector<SH9>& x, std::vector<SH9>& y, double alpha, double beta) const;

  struct SolveInfo {
    int iterations = 0;        // CG iterations (0 for CHOLMOD)
    double residual = 0;       // final relative residual (preconditioned norm for CG)
    bool converged = true;
  };
  // Solves for x in the space (x is the warm start on entry for CG, its fixed rows are zeroed), b in
  // the space (as returned by apply). CG stops when |r|_{D^-1} <= tolerance |b|_{D^-1}; a breakdown
  // (p.Ap <= 0: not positive definite) is an error.
  Expected<SolveInfo> solve(const std::vector<SH9>& b, std::vector<SH9>& x, double tolerance, int max_iterations) const;

 private:
  struct Cholmod;
  double apply_and_dot(const std::vector<SH9>& x, std::vector<SH9>& y, double alpha, double beta) const;
  const VertexGraph& graph_;
  const std::vector<double>& mass_;
  const ConstrainedSpace& space_;
  LinearSolver solver_;
  double alpha_ = 0, beta_ = 1;
  std::vector<double> weight_sum_;        // #V: sum of the vertex's edge weights
  std::vector<double> inverse_diagonal_;  // #V, 0 on fixed vertices
  std::unique_ptr<Cholmod> cholmod_;
};

}  // namespace dualblock::frame_detail
