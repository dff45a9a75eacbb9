#pragma once
// Quality-guarded Laplacian smoothing of a HexMesh on its geometry.
#include <cstddef>

#include "dualblock/core/error.h"
#include "dualblock/core/log.h"
#include "dualblock/geometry/projection.h"
#include "dualblock/hex/hex_mesh.h"

namespace dualblock {

struct SmoothOptions {
  int passes = 5;  // sweeps over all nodes; stops early when a sweep moves nothing
  // Nodes closer than this fraction of their mean edge length to their target do not move.
  double min_move = 1e-9;
};

struct SmoothReport {
  int passes = 0;            // sweeps run
  std::size_t moves = 0;     // accepted moves over all sweeps
  std::size_t rejected = 0;  // candidate moves refused by the quality guard
  double min_scaled_jacobian_before = 0;  // Verdict's, over all hexes (degenerate ones excluded)
  double min_scaled_jacobian_after = 0;
};

// Moves each node towards the mean of its hex-edge neighbours: volume nodes freely, surface
// nodes towards their neighbours on the same surface (or its curves and vertices) and back onto
// that surface, curve nodes along their curve (re-projected); nodes on geometric vertices stay.
// A move (tried in full, then half way) is kept only if no incident hex ends with a scaled
// Jacobian below the one it had before smoothing, and the worst incident hex does not get worse:
// no hex is ever worse than it was.
// Deterministic: the nodes are coloured greedily in index order so that no two nodes of one
// colour share a hex, and the colours are swept in order (Gauss-Seidel between colours, parallel
// within one); the result does not depend on the thread count.
// Errors: passes < 0, point_on not matching points, a hex referring to a missing point.
// Cost per sweep: O(#hexes) verdict evaluations (x2 where the full move is refused) plus one
// projection per boundary node moved.
Expected<SmoothReport> smooth_hex_mesh(HexMesh& mesh, const BoundaryProjector& projector,
                                       const SmoothOptions& options = {}, const Callbacks& callbacks = {});

}  // namespace dualblock
